// The bounds behind a speed change along the path (issue 14): a planned path's certified
// |omega|, |alpha|, |jerk| per segment and per window (SamplerSource::rate_bounds), and scale_bounds built on them,
// which must keep the limits at every instant of the change, also where a narrow peak of the path
// falls between any samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <cstdio>
#include "../math/test_support.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/plan/plan.hpp"
#include "rotrax/plan/trajectory.hpp"
#include "stop_support.hpp"

namespace rotrax {
namespace {

using test::random_plan;

TEST(SamplerSource, rate_bounds_enclose_every_instant_and_are_tight_per_segment) {
  test::Random rng;
  const std::size_t count = test::Random::count(48);
  double worst_excess = 0.0, worst_slack = 0.0, worst_warped = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Trajectory tr = random_plan(rng, static_cast<int>(i));
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    const std::vector<double>& knots = tr.knot_times();
    // Per segment: dense samples (every 1/256 of it, and at both ends) stay within the segment's
    // bound (and, unwarped, the bound is close to them: below).
    std::vector<RateBounds> seen(tr.segment_count());
    for (std::size_t n = 0; n < tr.segment_count(); ++n) {
      const RateBounds b = source.segment_bound(n);
      constexpr int kDense = 256;
      for (int k = 0; k <= kDense; ++k) {
        const State s = tr.segment_state(n, static_cast<double>(k) / kDense);
        seen[n].omega = std::max(seen[n].omega, s.omega.norm());
        seen[n].alpha = std::max(seen[n].alpha, s.alpha.norm());
        seen[n].jerk = std::max(seen[n].jerk, s.jerk.norm());
      }
      const double values[3][2] = {{seen[n].omega, b.omega}, {seen[n].alpha, b.alpha}, {seen[n].jerk, b.jerk}};
      for (int r = 0; r < 3; ++r) {
        if (r == 2 && tr.method() != Method::c2) {
          EXPECT_TRUE(std::isinf(b.jerk)) << "jerk of a bezier or slerp path is unbounded";
          continue;
        }
        const double v = values[r][0], bound = values[r][1];
        ASSERT_LE(v, bound * (1.0 + 1e-12) + 1e-12) << "plan " << i << " segment " << n << " rate " << r;
        if (bound > 1e-9) worst_excess = std::max(worst_excess, v / bound);
        // Not loose where it matters: an unwarped segment's bound (grid values, a Lipschitz
        // remainder, capped by a 5 % certificate where that is loose; sampler_source.cpp) stays
        // within 20 % of the densest samples (1000 random plans: at most 1.10). A time-warped segment's bound is only required to be
        // sound: such plans keep a limit saturated, which leaves a speed change no room anyway.
        if (v > 1e-6 && !tr.warped()) {
          EXPECT_LE(bound, v * 1.2 + 1e-9) << "plan " << i << " segment " << n << " rate " << r;
          worst_slack = std::max(worst_slack, bound / v);
        }
        if (v > 1e-6 && tr.warped()) worst_warped = std::max(worst_warped, bound / v);
      }
    }
    // A stretch's alpha and jerk bounds are the largest of the segments it meets (a knot belongs
    // to both of its segments), its |omega| bound at most theirs (tightened on its share of its
    // first and last segment) and never below a dense sampling of the stretch: random stretches,
    // and stretches starting or ending exactly on a knot.
    for (int k = 0; k < 24; ++k) {
      double t0 = rng.uniform(0.0, tr.duration()), t1 = rng.uniform(0.0, tr.duration());
      if (k >= 20) {
        const auto at = static_cast<std::size_t>(rng.uniform(0.0, static_cast<double>(knots.size()) - 1e-9));
        t0 = knots[at];
        t1 = k % 2 == 0 ? knots[at] : rng.uniform(knots[at], tr.duration());
      }
      if (t0 > t1) std::swap(t0, t1);
      RateBounds b;
      ASSERT_TRUE(source.rate_bounds(t0, t1, b));
      RateBounds expect;
      for (std::size_t n = 0; n < tr.segment_count(); ++n) {
        if (knots[n + 1] < t0 || knots[n] > t1) continue;
        const RateBounds& one = source.segment_bound(n);
        expect = {std::max(expect.omega, one.omega), std::max(expect.alpha, one.alpha),
                  std::max(expect.jerk, one.jerk)};
      }
      double seen_omega = 0.0, seen_alpha = 0.0;
      for (int j = 0; j <= 512; ++j) {
        const State st = tr.at(t0 + (t1 - t0) * j / 512.0);
        seen_omega = std::max(seen_omega, st.omega.norm());
        seen_alpha = std::max(seen_alpha, st.alpha.norm());
      }
      EXPECT_LE(seen_omega, b.omega * (1.0 + 1e-12) + 1e-12) << "plan " << i << " stretch " << t0 << " .. " << t1;
      EXPECT_LE(seen_alpha, b.alpha * (1.0 + 1e-12) + 1e-12) << "plan " << i << " stretch " << t0 << " .. " << t1;
      if (tr.method() != Method::c2) EXPECT_EQ(b.alpha, expect.alpha);  // alpha may jump inside their segments
      EXPECT_EQ(b.jerk, expect.jerk);
      EXPECT_LE(b.omega, expect.omega);  // and no segment it does not meet but its neighbours
      EXPECT_LE(b.alpha, expect.alpha);
    }
  }
  std::printf(
      "%zu plans: samples reach at most %.12f of the bound; the bound is at most %.4f x the largest sample "
      "(time-warped segments: %.4f x)\n",
      count, worst_excess, worst_slack, worst_warped);
}

// A short window (what a stop covers: milliseconds of plan time) is bounded by its own |omega|:
// at most its largest sampled |omega| plus half the window times its segment's |alpha| bound
// (sampler_source.cpp), and never below a dense sampling of it. Windows of 1e-6 .. 0.05 s, inside
// one segment and across a knot.
TEST(SamplerSource, a_short_window_is_bounded_by_its_own_speed) {
  test::Random rng;
  const std::size_t count = test::Random::count(48);
  double worst_gain = 0.0;
  std::size_t tightened = 0, windows = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const Trajectory tr = random_plan(rng, static_cast<int>(i));
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    for (int k = 0; k < 32; ++k) {
      const double len = std::pow(10.0, rng.uniform(-6.0, std::log10(0.05)));
      const double t0 = rng.uniform(0.0, std::max(0.0, tr.duration() - len)), t1 = std::min(tr.duration(), t0 + len);
      RateBounds b;
      ASSERT_TRUE(source.rate_bounds(t0, t1, b));
      double seen = 0.0;
      for (int j = 0; j <= 256; ++j) seen = std::max(seen, tr.at(t0 + (t1 - t0) * j / 256.0).omega.norm());
      ASSERT_LE(seen, b.omega * (1.0 + 1e-12) + 1e-12) << "plan " << i << " window " << t0 << " .. " << t1;
      const std::size_t lo = tr.segment_at(t0), hi = tr.segment_at(t1);
      double a_max = 0.0, w_max = 0.0;
      for (std::size_t n = lo > 0 ? lo - 1 : 0; n <= std::min(hi + 1, tr.segment_count() - 1); ++n) {
        a_max = std::max(a_max, source.segment_bound(n).alpha);
        w_max = std::max(w_max, source.segment_bound(n).omega);
      }
      if (hi > lo + 1 || !std::isfinite(a_max)) continue;  // interior segments keep their own bounds
      ++windows;
      // A jump of omega at a knot (slerp without an acceleration limit) is not in the samples of
      // one side: the bound may then keep the other side's speed.
      const double jump = tr.method() == Method::slerp && !tr.point_to_point() && hi != lo ? w_max : 0.0;
      EXPECT_LE(b.omega, std::max(jump, seen + 0.5 * a_max * (t1 - t0)) * (1.0 + 1e-9) + 1e-9)
          << "plan " << i << " window " << t0 << " .. " << t1;
      if (b.omega < w_max * (1.0 - 1e-6)) ++tightened;
      if (tr.method() == Method::c2) {
        double seen_alpha = 0.0, j_max = 0.0;
        for (int jj = 0; jj <= 256; ++jj)
          seen_alpha = std::max(seen_alpha, tr.at(t0 + (t1 - t0) * jj / 256.0).alpha.norm());
        for (std::size_t n = lo > 0 ? lo - 1 : 0; n <= std::min(hi + 1, tr.segment_count() - 1); ++n) {
          j_max = std::max(j_max, source.segment_bound(n).jerk);
        }
        ASSERT_LE(seen_alpha, b.alpha * (1.0 + 1e-12) + 1e-12) << "plan " << i << " window " << t0 << " .. " << t1;
        EXPECT_LE(b.alpha, (seen_alpha + 0.5 * j_max * (t1 - t0)) * (1.0 + 1e-9) + 1e-9)
            << "plan " << i << " window " << t0 << " .. " << t1;
      }
      if (jump == 0.0) worst_gain = std::max(worst_gain, b.omega / (seen + 0.5 * a_max * (t1 - t0) + 1e-300));
    }
  }
  std::printf(
      "%zu windows: %zu tightened below their segments' peak; bound at most %.9f x (largest sample + A L / 2)\n",
      windows, tightened, worst_gain);
  EXPECT_GT(tightened, windows / 4);
}

// A path with a narrow bump of alpha (a Gaussian of width sigma, consistent: omega is its integral)
// on a steady 1 rad/s sweep. Its exact peaks are known, so it can say so (certified) or not.
class BumpSource final : public SetpointSource {
 public:
  BumpSource(bool certified, double center) : certified_(certified), center_(center) {}
  static constexpr double kB = 0.25, kSigma = 5e-4;  // [rad/s^2], [s]
  [[nodiscard]] double duration() const noexcept override { return 10.0; }
  [[nodiscard]] Setpoint at(double t, const Setpoint*) const noexcept override {
    const double x = (t - center_) / kSigma, g = kB * std::exp(-x * x);
    Setpoint sp;
    sp.t = t;
    sp.omega = Eigen::Vector3d(kB * kSigma * 0.5 * std::sqrt(M_PI) * (1.0 + std::erf(x)), 0.0, 1.0);
    sp.alpha = Eigen::Vector3d(g, 0.0, 0.0);
    sp.jerk = Eigen::Vector3d(-2.0 * x / kSigma * g, 0.0, 0.0);
    return sp;
  }
  [[nodiscard]] bool rate_bounds(double, double, RateBounds& out) const noexcept override {
    if (!certified_) return false;
    const double wx = kB * kSigma * std::sqrt(M_PI);
    out = {std::sqrt(1.0 + wx * wx), kB, kB * std::sqrt(2.0) * std::exp(-0.5) / kSigma};
    return true;
  }

 private:
  bool certified_;
  double center_;
};

// The largest |alpha| of the commanded motion over a change from s = 1 to `to` at plan time tau0,
// evaluated every 10 us of loop time (far finer than the bump).
double peak_alpha_of_change(const SetpointSource& source, const ScaleBounds& b, double tau0, double to) {
  const ScaleProfile change(1.0, 0.0, to, b.d_max, b.j_max);
  double peak = 0.0;
  for (double t = 0.0; t <= change.duration() + 1e-3; t += 1e-5) {
    const ScaleProfile::Point p = change.at(t);
    const Setpoint sp = source.at(tau0 + p.integral, nullptr);
    peak = std::max(peak, (sp.alpha * (p.s * p.s) + sp.omega * p.ds).norm());
  }
  return peak;
}

TEST(ScaleBounds, a_narrow_peak_of_the_path_between_samples_is_within_the_certified_bounds) {
  constexpr double kA = 0.5, kRate = 1000.0, kTau0 = 0.2;
  // Where the bump sits: halfway between two of the 48 points a sampled stretch would look at.
  const BumpSource probe(false, 1e9);
  const ScaleBounds first = scale_bounds(probe, kTau0, 1.0, 0.0, 0.3, kA, 0.0, kRate);
  const double covered = ScaleProfile(1.0, 0.0, 0.3, first.d_max, first.j_max).covered();
  const double center = kTau0 + covered * 20.5 / 47.0;

  const BumpSource certified(true, center), sampled(false, center);
  const ScaleBounds bc = scale_bounds(certified, kTau0, 1.0, 0.0, 0.3, kA, 0.0, kRate);
  const ScaleBounds bs = scale_bounds(sampled, kTau0, 1.0, 0.0, 0.3, kA, 0.0, kRate);
  EXPECT_TRUE(bc.certified);
  EXPECT_FALSE(bs.certified);
  const double pc = peak_alpha_of_change(certified, bc, kTau0, 0.3);
  const double ps = peak_alpha_of_change(sampled, bs, kTau0, 0.3);
  std::printf("peak |alpha| during 1 -> 0.3 over a narrow bump: certified %.9f, sampled %.9f (limit %.3f)\n", pc, ps,
              kA);
  EXPECT_LE(pc, kA * (1.0 + 1e-9));
  // The same change planned from samples misses the bump: that is why sampling is not enough.
  EXPECT_GT(ps, kA);
}

// A change that starts with s' < 0 near s = 0 (a pause requested again while s still falls): s must
// not go below 0 (plan time would run back). It needs J >= s'^2 / (2 s); where that is above the
// jerk budget the change takes it and is not certified.
TEST(ScaleBounds, s_never_falls_below_zero_and_a_change_that_needs_more_jerk_is_not_certified) {
  constexpr double kA = 0.5, kJ = 1.0, kRate = 1000.0;
  const BumpSource path(true, 1e9);  // no bump near: |alpha_p| ~ 0
  for (const double ds : {-0.05, -0.1}) {
    const ScaleBounds b = scale_bounds(path, 1.0, 0.004, ds, 0.0, kA, kJ, kRate);
    const ScaleProfile change(0.004, ds, 0.0, b.d_max, b.j_max);
    EXPECT_GE(change.trough(), -1e-15) << ds;
    EXPECT_NEAR(change.at(change.duration()).s, 0.0, 1e-12);
    // s'^2 / (2 s): 0.3125 within the budget of 1, 1.25 beyond it.
    EXPECT_EQ(b.certified, ds * ds / (2.0 * 0.004) <= kJ) << ds;
  }
}

// A change whose s overshoots above 1 (a stop while s' > 0 still climbs) raises |omega| above the
// path's own: not certified where that passes the velocity limit.
TEST(ScaleBounds, an_overshoot_above_the_velocity_limit_is_not_certified) {
  constexpr double kA = 0.5, kJ = 1.0, kRate = 1000.0;
  // 3 rad about z in 3 s: |omega_p| = 1 rad/s, no alpha; s rises 0.3^2 / 2 = 0.045 above 0.99.
  const SamplerSource path(Sampler(
      Trajectory(Method::slerp,
                 {Eigen::Quaterniond::Identity(), Eigen::Quaterniond(Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitZ()))},
                 {0.0, 3.0}),
      SamplerOptions{kRate, EulerConvention{}, std::nullopt}));
  const ScaleBounds within = scale_bounds(path, 1.0, 0.99, 0.3, 0.0, kA, kJ, kRate, 2.0);
  EXPECT_TRUE(within.certified);
  const ScaleBounds beyond = scale_bounds(path, 1.0, 0.99, 0.3, 0.0, kA, kJ, kRate, 1.0);
  const ScaleProfile change(0.99, 0.3, 0.0, beyond.d_max, beyond.j_max);
  EXPECT_GT(change.peak(), 1.0);
  EXPECT_FALSE(beyond.certified);
}

}  // namespace
}  // namespace rotrax
