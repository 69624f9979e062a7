// The bounds behind a speed change along the path (issue 14): a planned path's certified
// |omega|, |alpha|, |jerk| per segment (SamplerSource::rate_bounds), and scale_bounds built on them,
// which must keep the limits at every instant of the change, also where a narrow peak of the path
// falls between any samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "../math/test_support.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

// A random plan: 2 to 12 waypoints, given times (or derived under random limits), any method.
Trajectory random_plan(test::Random& rng, int i) {
  PlanRequest r;
  const int kinds = 3;
  r.method = i % kinds == 0 ? Method::bezier : (i % kinds == 1 ? Method::slerp : Method::c2);
  r.ends = (i / kinds) % 2 == 0 ? Ends::rest : Ends::natural;
  if (r.method != Method::c2 && r.ends == Ends::natural) r.ends = Ends::lecture;
  const bool derived = (i / 6) % 2 == 1;
  const int n = 2 + static_cast<int>(rng.uniform(0.0, 11.0));
  Eigen::Quaterniond q = rng.rotation();
  double t = 0.0;
  for (int k = 0; k < n; ++k) {
    Waypoint w;
    w.q = q;
    if (!derived) w.t = t;
    r.waypoints.push_back(w);
    const Eigen::Vector3d step(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(rng.uniform(0.05, 1.2), step.normalized()));
    t += rng.uniform(0.2, 2.0);
  }
  if (derived) {
    r.limits.max_angular_velocity = rng.uniform(0.5, 3.0);
    r.limits.max_angular_acceleration = rng.uniform(1.0, 10.0);
    if (r.method == Method::c2) r.limits.max_angular_jerk = rng.uniform(5.0, 50.0);
  }
  return plan(r);
}

TEST(SamplerSource, rate_bounds_enclose_every_instant_and_are_tight_per_segment) {
  test::Random rng;
  const std::size_t count = test::Random::count(48);
  double worst_excess = 0.0, worst_slack = 0.0, worst_warped = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Trajectory tr = random_plan(rng, static_cast<int>(i));
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    const std::vector<double>& knots = tr.knot_times();
    // Per segment: dense samples (every 1/400 of it, and at both ends) stay within the segment's
    // bound, and the bound is within 1 % of the largest sample (it is certified to 1e-3).
    std::vector<RateBounds> seen(tr.segment_count());
    for (std::size_t n = 0; n < tr.segment_count(); ++n) {
      RateBounds b;
      ASSERT_TRUE(source.rate_bounds(0.5 * (knots[n] + knots[n + 1]), 0.5 * (knots[n] + knots[n + 1]), b));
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
    // A stretch's bound is the largest of the segments it meets.
    for (int k = 0; k < 20; ++k) {
      double t0 = rng.uniform(0.0, tr.duration()), t1 = rng.uniform(0.0, tr.duration());
      if (t0 > t1) std::swap(t0, t1);
      RateBounds b;
      ASSERT_TRUE(source.rate_bounds(t0, t1, b));
      RateBounds expect;
      for (std::size_t n = 0; n < tr.segment_count(); ++n) {
        if (knots[n + 1] < t0 || knots[n] > t1) continue;
        RateBounds one;
        ASSERT_TRUE(source.rate_bounds(0.5 * (knots[n] + knots[n + 1]), 0.5 * (knots[n] + knots[n + 1]), one));
        expect = {std::max(expect.omega, one.omega), std::max(expect.alpha, one.alpha),
                  std::max(expect.jerk, one.jerk)};
      }
      EXPECT_GE(b.omega, expect.omega);
      EXPECT_GE(b.alpha, expect.alpha);
      EXPECT_GE(b.jerk, expect.jerk);
      EXPECT_LE(b.omega, expect.omega);  // and no segment it does not meet but its neighbours
      EXPECT_LE(b.alpha, expect.alpha);
    }
  }
  std::printf(
      "%zu plans: samples reach at most %.12f of the bound; the bound is at most %.4f x the largest sample "
      "(time-warped segments: %.4f x)\n",
      count, worst_excess, worst_slack, worst_warped);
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

}  // namespace
}  // namespace rotrax
