// Stops along a planned path (issue 14): how long they take against the minimal stopping time,
// and that every one keeps |alpha| and |jerk| within the limits at every instant, on the path:
// the braking in phases without a jerk limit (SamplerSource::brake_schedule) and, with one, the
// stop planned and certified with the directions of the path's own motion (SamplerSource::jerk_stop,
// c2) or the phased stop on norm bounds (phased_jerk_stop, SamplerSource::brake_box).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../math/test_support.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/plan/plan.hpp"
#include "rotrax/plan/trajectory.hpp"
#include "stop_support.hpp"

namespace rotrax {
namespace {

using test::random_plan;
using test::sample_stop;
using test::StopPeaks;

// A stop along a curved planned path, from a reduced speed s, on certified bounds: how long it
// takes against the minimal 1-D stop of the commanded |omega| for the limits (time_scale.hpp).
// The README's demo (its waypoints, bezier stretched within w = 2, a = 12, no jerk limit), and
// the same waypoints as c2 with a jerk limit, stopped at every 10 ms of plan time.
TEST(ScaleBounds, a_stop_along_a_curved_planned_path_from_a_reduced_speed_is_near_minimal) {
  const double deg = M_PI / 180.0;
  const double angles[6][2] = {{0, 0}, {45, -15}, {45, 25}, {-45, 25}, {-45, -15}, {0, 0}};
  const double times[6] = {0.0, 1.0, 2.0, 3.2, 4.2, 5.2};
  for (const Method method : {Method::bezier, Method::c2}) {
    PlanRequest r;
    r.method = method;
    r.ends = Ends::rest;
    for (int k = 0; k < 6; ++k) {
      Waypoint w;
      w.t = times[k];
      w.q = Eigen::AngleAxisd(angles[k][0] * deg, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(angles[k][1] * deg, Eigen::Vector3d::UnitY());
      r.waypoints.push_back(w);
    }
    r.limits.max_angular_velocity = 2.0;
    r.limits.max_angular_acceleration = 12.0;
    r.limits.max_angular_jerk = method == Method::c2 ? 200.0 : 0.0;
    r.limits.enforce = Limits::Enforce::stretch;
    const Trajectory tr = plan(r);
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    const double a = r.limits.max_angular_acceleration, j = r.limits.max_angular_jerk;
    // Instants sampled per stop (fewer under ASan, where this test would otherwise take ~10 s).
    const int kDense = static_cast<int>(test::sanitized(400, 60));
    // Stops every 10 ms of plan time (every 40 ms under ASan: c2's stops plan and prove their
    // s'' per stop, SamplerSource::jerk_stop, 7 x the norm bounds' work; the figures below hold on
    // either grid, measured: c2 at 1 median 1.0165 p90 1.0571 worst 1.0967 on the 40 ms one).
    const double kStep = 0.01 * static_cast<double>(test::sanitized(1, 4));
    for (const double s : {0.3, 0.5, 1.0}) {
      std::vector<double> ratio;
      int uncertified = 0, sampled = 0;
      for (double tau = 0.01; tau < tr.duration() - 0.01; tau += kStep) {
        const State here = tr.at(tau);
        const double v = here.omega.norm() * s;
        if (v < 1e-3) continue;
        // The minimal from the commanded |omega| and its rate of change (as the loop reports it).
        const double a0 = here.omega.dot(here.alpha) * s * s / here.omega.norm();
        const ScaleBounds b = scale_bounds(source, tau, s, 0.0, 0.0, a, j, 1000.0, 2.0);
        const ScaleProfile stop = profile_of(b, s, 0.0, 0.0);
        const double t = stop.duration();
        if (!b.certified) ++uncertified;
        // Every certified stop, sampled densely: within the limits at every instant, on the path
        // (plan time never runs back, s never below 0) and at rest at its end.
        if (b.certified) {
          const StopPeaks peaks = sample_stop(tr, tau, stop, kDense, b.brake);
          ASSERT_LE(peaks.alpha, a * (1.0 + 1e-9)) << "tau " << tau << " s " << s;
          if (j > 0.0) {
            ASSERT_LE(peaks.jerk, j * (1.0 + 1e-9)) << "tau " << tau << " s " << s;
          }
          ASSERT_TRUE(peaks.on_path) << "tau " << tau << " s " << s;
          ++sampled;
        }
        ratio.push_back(t / minimal_stop_time(v, a0, a, j));
        // No stop within the limits is faster than the 1-D one: |d|omega|/dt| <= |alpha| <= a.
        EXPECT_GE(ratio.back(), 1.0 - 1e-9) << "tau " << tau << " s " << s;
      }
      // Without a jerk limit the time-optimal stop along the path itself is greedy: at each instant
      // the most negative s' with |alpha_p s^2 + omega_p s'| <= a (braking only loosens the
      // constraint as s falls), integrated here in steps of 1e-5 s every 50 ms of plan time at
      // full speed. It is never faster than the 1-D lower bound, and the certified stop never faster
      // than it.
      if (method == Method::bezier && s == 1.0) {
        std::vector<double> ours_to_optimum, optimum_to_1d;
        for (double tau0 = 0.05; tau0 < tr.duration() - 0.05; tau0 += 0.05) {
          double tau = tau0, sc = s, t = 0.0;
          constexpr double kDt = 1e-5;
          while (sc > 0.0 && t < 5.0) {
            const State st = tr.at(tau);
            const double w2 = st.omega.squaredNorm(), wa = sc * sc * st.alpha.dot(st.omega);
            const double c = st.alpha.squaredNorm() * sc * sc * sc * sc - a * a;
            const double x = (-wa - std::sqrt(std::max(0.0, wa * wa - w2 * c))) / w2;
            tau += sc * kDt + 0.5 * x * kDt * kDt;
            sc += x * kDt;
            t += kDt;
          }
          const double one_d = minimal_stop_time(tr.at(tau0).omega.norm() * s, a, j);
          const ScaleBounds b = scale_bounds(source, tau0, s, 0.0, 0.0, a, j, 1000.0, 2.0);
          const double ours = profile_of(b, s, 0.0, 0.0).duration();
          EXPECT_GE(t, one_d - 2.0 * kDt) << "tau0 " << tau0;
          EXPECT_GE(ours, t - 2.0 * kDt) << "tau0 " << tau0;
          EXPECT_LE(t, one_d * 1.02) << "tau0 " << tau0;  // measured: within 1.0086 x
          ours_to_optimum.push_back(ours / t);
          optimum_to_1d.push_back(t / one_d);
        }
        std::sort(ours_to_optimum.begin(), ours_to_optimum.end());
        std::sort(optimum_to_1d.begin(), optimum_to_1d.end());
        std::printf(
            "bezier s = 1.0: the optimal stop along the path is %.4f x the 1-D bound at worst (median %.4f); "
            "the certified stop %.3f x that optimum in the median, %.3f at worst\n",
            optimum_to_1d.back(), optimum_to_1d[optimum_to_1d.size() / 2], ours_to_optimum[ours_to_optimum.size() / 2],
            ours_to_optimum.back());
        // Measured: the certified stop 1.025 x the optimum in the median, 1.040 at worst.
        EXPECT_LE(ours_to_optimum[ours_to_optimum.size() / 2], 1.04);
        EXPECT_LE(ours_to_optimum.back(), 1.06);
      }
      std::sort(ratio.begin(), ratio.end());
      std::printf(
          "%s s = %.1f: %zu stops, %d not certified (%d sampled densely), ratio median %.4f p90 %.4f worst %.4f\n",
          method == Method::c2 ? "c2" : "bezier", s, ratio.size(), uncertified, sampled, ratio[ratio.size() / 2],
          ratio[ratio.size() * 9 / 10], ratio.back());
      // Below full speed the path leaves room: every stop certified. At full speed this plan
      // uses (nearly) all of a limit in places (stretched to its limits): no claim there for
      // bezier's norm bounds; c2's stops (SamplerSource::jerk_stop) are all certified there too.
      if (s < 1.0 || method == Method::c2) EXPECT_EQ(uncertified, 0) << "s " << s;
      // The README's demo (no jerk limit: the brake runs in phases whose s' grows as s falls, each
      // certified with the direction of the path's alpha, SamplerSource::brake_schedule) and c2
      // with a jerk limit (s'' planned from the path's own motion and certified with the
      // directions of its omega, alpha and jerk, SamplerSource::jerk_stop) stop within 1.1 x
      // everywhere along the path from every speed.
      EXPECT_LE(ratio.back(), 1.1) << "s " << s;
      EXPECT_LE(ratio[ratio.size() / 2], 1.1);
      // The figures the README quotes, as regression bounds (measured: bezier at 0.3 median 1.0020
      // worst 1.0124, at 0.5 median 1.0038 worst 1.0357, at 1 median 1.0259 p90 1.0351 worst
      // 1.0593; c2 at 0.3 median 1.0017 worst 1.0092, at 0.5 median 1.0040 worst 1.0194, at 1
      // median 1.0126 p90 1.0497 worst 1.0871 (session 9's planner: 1.0019 / 1.0103, 1.0044 /
      // 1.0226, 1.0172 / 1.0593 / 1.0987); with the norm bounds alone, before jerk_stop, c2
      // at 0.3 median 1.0336 worst 1.2832, at 1 median 1.2158 p90 1.5162 worst 4.88).
      if (method == Method::bezier && s == 0.3) EXPECT_LE(ratio.back(), 1.025);
      if (method == Method::bezier && s == 0.5) EXPECT_LE(ratio.back(), 1.05);
      if (method == Method::bezier && s == 1.0) {
        EXPECT_LE(ratio[ratio.size() / 2], 1.04);
        EXPECT_LE(ratio[ratio.size() * 9 / 10], 1.05);
        EXPECT_LE(ratio.back(), 1.08);
      }
      if (method == Method::c2 && s == 0.3) {
        EXPECT_LE(ratio[ratio.size() / 2], 1.005);
        EXPECT_LE(ratio.back(), 1.015);
      }
      if (method == Method::c2 && s == 0.5) {
        EXPECT_LE(ratio[ratio.size() / 2], 1.01);
        EXPECT_LE(ratio.back(), 1.03);
      }
      if (method == Method::c2 && s == 1.0) {
        EXPECT_LE(ratio[ratio.size() / 2], 1.025);
        EXPECT_LE(ratio[ratio.size() * 9 / 10], 1.07);
      }
    }
  }
}

// Stops along c2 paths of short segments (0.1 to 0.13 s, 40 waypoints at a constant nominal
// speed about axes that turn from one to the next, stretched within w = 2, a = 12 and a jerk
// limit): jerk_stop takes the path over a window sized by the stop's own need (not by the slower
// norm-bound stop, whose window spans more segments than it holds), so every stop is certified
// and near minimal; each one sampled densely is within the limits, on the path and at rest at its
// end. Measured (ratio to the 1-D minimal, which ignores the jerk across omega_p that no s'' can
// change: on these paths it caps the braking): 0.105 s segments (J = 400) median 1.0342 p90
// 1.0873 worst 1.1527; 0.128 s (J = 200) median 1.1074 p90 1.3244 worst 2.2433; 0.129 s at 1.5
// rad/s (J = 200) median 1.2305 p90 1.6692 worst 3.2387. Before this session's planner (the
// boundary across omega_p, the room along each piece, the stretch, the proof per piece of plan
// time): 1.0374 / 1.0968 / 1.1584, 1.1191 / 1.3458 / 4.95, and on the third 20 of 156 stops fell
// back to the norm-bound stop (median 1.2427, p90 15.77, worst 17.2). The bounds hold on the ASan
// grid too (every 52 ms, measured: 1.0374 / 1.0865 / 1.1062, 1.1180 / 1.3675 / 1.8813, 1.2489 /
// 1.8185 / 3.1804).
TEST(ScaleBounds, a_stop_along_a_c2_path_of_short_segments_is_certified_and_near_minimal) {
  struct Case {
    double dt, speed, jerk, median, p90, worst;  // waypoint spacing [s], nominal speed [rad/s], J, bounds
  };
  // The third: the reviewer's path of session 9 (0.129 s segments), where the path's own jerk
  // across omega_p is 80-180 of J = 200 and its alpha across omega_p 6-11 of A = 12.
  for (const Case& c : {Case{0.1, 0.8, 400.0, 1.06, 1.1, 1.2}, Case{0.12, 1.0, 200.0, 1.13, 1.4, 3.0},
                        Case{0.1, 1.5, 200.0, 1.28, 1.9, 4.0}}) {
    PlanRequest r;
    r.method = Method::c2;
    r.ends = Ends::rest;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    for (int k = 0; k < 40; ++k) {
      Waypoint w;
      w.t = k * c.dt;
      w.q = q;
      r.waypoints.push_back(w);
      const Eigen::Vector3d axis(1.0, 0.6 * std::sin(k), 0.4 * std::cos(2 * k));
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(c.speed * c.dt, axis.normalized()));
    }
    r.limits.max_angular_velocity = 2.0;
    r.limits.max_angular_acceleration = 12.0;
    r.limits.max_angular_jerk = c.jerk;
    r.limits.enforce = Limits::Enforce::stretch;
    const Trajectory tr = plan(r);
    const double segment = tr.duration() / 39.0;
    ASSERT_GE(segment, 0.1);
    ASSERT_LE(segment, 0.131);
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    std::vector<double> ratio;
    const double step = 0.013 * static_cast<double>(test::sanitized(1, 4));
    for (double tau = 0.3 * tr.duration(); tau < 0.7 * tr.duration(); tau += step) {
      const State here = tr.at(tau);
      const double v = here.omega.norm();
      if (v < 1e-3) continue;
      const ScaleBounds b = scale_bounds(source, tau, 1.0, 0.0, 0.0, 12.0, c.jerk, 1000.0, 2.0);
      ASSERT_TRUE(b.certified) << "segments " << segment << " tau " << tau;
      const ScaleProfile stop = profile_of(b, 1.0, 0.0, 0.0);
      const StopPeaks peaks = sample_stop(tr, tau, stop, static_cast<int>(test::sanitized(200, 40)), b.brake);
      ASSERT_LE(peaks.alpha, 12.0 * (1.0 + 1e-9)) << "tau " << tau;
      ASSERT_LE(peaks.jerk, c.jerk * (1.0 + 1e-9)) << "tau " << tau;
      ASSERT_TRUE(peaks.on_path) << "tau " << tau;
      ratio.push_back(stop.duration() / minimal_stop_time(v, here.omega.dot(here.alpha) / v, 12.0, c.jerk));
    }
    std::sort(ratio.begin(), ratio.end());
    std::printf("c2, segments %.3f s, J %.0f: %zu stops, all certified, ratio median %.4f p90 %.4f worst %.4f\n",
                segment, c.jerk, ratio.size(), ratio[ratio.size() / 2], ratio[ratio.size() * 9 / 10], ratio.back());
    EXPECT_GE(ratio.front(), 1.0 - 1e-9);
    // Regression bounds (with the old window and at most 4 segments: median 1.0409 p90 3.58 on the
    // first, median 3.81 on the second; all certified by the slower norm-bound stop).
    EXPECT_LE(ratio[ratio.size() / 2], c.median);
    EXPECT_LE(ratio[ratio.size() * 9 / 10], c.p90);
    EXPECT_LE(ratio.back(), c.worst);
  }
}

// A stop braked by SamplerSource::brake_schedule (no jerk limit, from rest in s') keeps |alpha|
// within the limit at every instant: random plans (bezier time-warped by derived times, bezier and
// c2 on given times), random instants and speeds, the stop's profile sampled at 4001 instants of
// loop time (and its plan time) and at both sides of each phase end, alpha = alpha_p s^2 +
// omega_p s' checked there against the limit, plan time never running back.
TEST(ScaleBounds, a_stop_braked_with_the_paths_direction_stays_within_the_limit_at_every_instant) {
  test::Random rng;
  const std::size_t count = test::Random::count(60);
  std::size_t braked = 0, stops = 0, grown = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Trajectory tr = random_plan(rng, static_cast<int>(i));
    if (tr.method() == Method::slerp) continue;
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    RateBounds whole;
    ASSERT_TRUE(source.rate_bounds(0.0, tr.duration(), whole));
    for (int k = 0; k < 6; ++k) {
      const double tau0 = rng.uniform(0.0, tr.duration()), s0 = rng.uniform(0.05, 1.0);
      // A limit above the path's own alpha at that speed (else no stop is certified).
      const double a = std::max(whole.alpha * s0 * s0, 1e-3) * rng.uniform(1.05, 3.0);
      const ScaleBounds b = scale_bounds(source, tau0, s0, 0.0, 0.0, a, 0.0, 1000.0);
      if (!b.certified) continue;
      ++stops;
      // Braked harder than the norm bounds allow: the direction was used.
      RateBounds p;
      const ScaleProfile profile = profile_of(b, s0, 0.0, 0.0);
      ASSERT_TRUE(source.rate_bounds(tau0, std::min(tr.duration(), tau0 + profile.covered()), p));
      if (p.alpha * s0 * s0 + p.omega * b.d_max > a * (1.0 + 1e-9)) ++braked;
      if (b.brake.phases > 0 && b.brake.rate[b.brake.phases - 1] > b.brake.rate[0] * 1.01) ++grown;
      // 4001 instants of loop time and both sides of each phase end, before the plan's end (the
      // loop holds the end after it).
      const StopPeaks peaks = sample_stop(tr, tau0, profile, 4000, b.brake);
      ASSERT_LE(peaks.alpha, a * (1.0 + 1e-9)) << "plan " << i << " tau0 " << tau0 << " s0 " << s0;
      ASSERT_TRUE(peaks.on_path) << "plan " << i << " tau0 " << tau0 << " s0 " << s0;
      worst = std::max(worst, peaks.alpha / a);
    }
  }
  std::printf(
      "%zu certified stops, %zu braked beyond the norm bounds, %zu harder at the end than at the start; |alpha| "
      "reaches %.12f of the limit\n",
      stops, braked, grown, worst);
  EXPECT_GT(braked, stops / 4);
  EXPECT_GT(grown, stops / 4);
}

// A stop with a jerk limit in phases (SamplerSource::jerk_stop, or phased_jerk_stop with |alpha|
// bounded by the source's brake_box, whichever ends first) keeps |alpha| and |jerk| within their
// limits at every instant: random c2 plans (given
// and derived times), random instants, speeds and limits above the path's own at that speed, the
// stop sampled at 4001 instants of loop time, alpha and jerk by the chain rule, on the path.
TEST(ScaleBounds, a_stop_with_a_jerk_limit_in_phases_stays_within_the_limits_at_every_instant) {
  test::Random rng;
  const std::size_t count = test::Random::count(test::sanitized(60, 15));  // ASan: a quarter
  std::size_t stops = 0, phased = 0, boxed = 0;
  double worst_a = 0.0, worst_j = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Trajectory tr = random_plan(rng, static_cast<int>(3 * i + 2));  // c2
    ASSERT_EQ(tr.method(), Method::c2);
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    RateBounds whole;
    ASSERT_TRUE(source.rate_bounds(0.0, tr.duration(), whole));
    for (int k = 0; k < 6; ++k) {
      const double tau0 = rng.uniform(0.0, tr.duration()), s0 = rng.uniform(0.05, 1.0);
      const double a = std::max(whole.alpha * s0 * s0, 1e-3) * rng.uniform(1.05, 3.0);
      // Half of them with a generous jerk limit, where |alpha| (brake_box) limits the stop.
      const double j =
          std::max(whole.jerk * s0 * s0 * s0, 1e-3) * (k % 2 == 0 ? rng.uniform(1.05, 3.0) : rng.uniform(10.0, 100.0));
      const ScaleBounds b = scale_bounds(source, tau0, s0, 0.0, 0.0, a, j, 1000.0);
      if (!b.certified) continue;
      ++stops;
      if (b.pieces.count > 0) ++phased;
      // Braked harder than the norm bound on |alpha| allows: brake_box used the direction.
      RateBounds p;
      const ScaleProfile profile = profile_of(b, s0, 0.0, 0.0);
      ASSERT_TRUE(source.rate_bounds(tau0, std::min(tr.duration(), tau0 + profile.covered()), p));
      if (b.pieces.count > 0 && p.alpha * s0 * s0 + p.omega * b.d_max > a * (1.0 + 1e-9)) ++boxed;
      const StopPeaks peaks = sample_stop(tr, tau0, profile, 4000, BrakeSchedule{});
      ASSERT_LE(peaks.alpha, a * (1.0 + 1e-9)) << "plan " << i << " tau0 " << tau0 << " s0 " << s0;
      ASSERT_LE(peaks.jerk, j * (1.0 + 1e-9)) << "plan " << i << " tau0 " << tau0 << " s0 " << s0;
      ASSERT_TRUE(peaks.on_path) << "plan " << i << " tau0 " << tau0 << " s0 " << s0;
      worst_a = std::max(worst_a, peaks.alpha / a);
      worst_j = std::max(worst_j, peaks.jerk / j);
    }
  }
  std::printf(
      "%zu certified stops with a jerk limit, %zu in phases, %zu of them braked beyond the norm bound on |alpha|; "
      "|alpha| reaches %.12f, |jerk| %.12f of the limit\n",
      stops, phased, boxed, worst_a, worst_j);
  EXPECT_GT(phased, stops / 2);
  EXPECT_GT(boxed, phased / 10);  // measured: 46 of 291
}

// A rotation about one axis speeding up (c > 0) or slowing down at a constant rate:
// omega_p = (w0 + c t) z, alpha_p = c z, exact bounds. A stop's jerk 3 alpha_p s s' + omega_p s''
// then meets its norm bound while s'' ramps down (c > 0: both terms point along -z) or back up
// (c < 0), so a phase planned with too little room shows. With
// `steady`, |omega_p| stays w0 (alpha_p is then not its derivative: the bounds' proof never uses
// that, only the bounds), so the bound is met (up to the fall of s while s'' ramps) instead of within c T / w0.
class RampSource final : public SetpointSource {
 public:
  RampSource(double w0, double c, bool steady) : w0_(w0), c_(c), steady_(steady) {}
  [[nodiscard]] double duration() const noexcept override { return 10.0; }
  [[nodiscard]] Setpoint at(double t, const Setpoint*) const noexcept override {
    Setpoint sp;
    sp.t = t;
    sp.omega = Eigen::Vector3d(0.0, 0.0, steady_ ? w0_ : w0_ + c_ * t);
    sp.alpha = Eigen::Vector3d(0.0, 0.0, c_);
    sp.jerk.setZero();
    return sp;
  }
  [[nodiscard]] bool rate_bounds(double t0, double t1, RateBounds& out) const noexcept override {
    out = {steady_ ? w0_ : std::max(std::abs(w0_ + c_ * t0), std::abs(w0_ + c_ * t1)), std::abs(c_), 0.0};
    return true;
  }

 private:
  double w0_, c_;
  bool steady_;
};

TEST(ScaleBounds, a_jerk_limited_stop_in_phases_keeps_the_limits_where_its_norm_bounds_are_tight) {
  struct Case {
    double c, a, j;
  };
  // The cross term's share of the jerk room from small to large; speeding up (the terms add while
  // s'' ramps down) and slowing down (they add while s'' ramps back up, at the stop's end).
  const Case cases[] = {{1.0, 40.0, 400.0}, {10.0, 40.0, 400.0}, {0.2, 10.0, 100.0},
                        {3.0, 12.0, 200.0}, {-1.0, 40.0, 400.0}, {-3.0, 12.0, 200.0}};
  int stops = 0;
  double worst_a = 0.0, worst_j = 0.0;
  for (const bool steady : {false, true}) {
    for (const Case& k : cases) {
      const RampSource path(1.0, k.c, steady);
      for (const double s0 : {0.3, 0.6, 1.0}) {
        for (const double tau0 : {0.0, 0.5}) {
          const ScaleBounds b = scale_bounds(path, tau0, s0, 0.0, 0.0, k.a, k.j, 1000.0);
          ASSERT_TRUE(b.certified) << k.c << " " << s0;
          ASSERT_GT(b.pieces.count, 0) << k.c << " " << s0;
          const ScaleProfile stop = profile_of(b, s0, 0.0, 0.0);
          double peak_a = 0.0, peak_j = 0.0;
          for (int q = 0; q <= 20000; ++q) {
            const ScaleProfile::Point pt = stop.at(stop.duration() * q / 20000.0);
            const Setpoint sp = path.at(tau0 + pt.integral, nullptr);
            peak_a = std::max(peak_a, (sp.alpha * (pt.s * pt.s) + sp.omega * pt.ds).norm());
            peak_j = std::max(peak_j, (sp.alpha * (3.0 * pt.s * pt.ds) + sp.omega * pt.dds).norm());
          }
          ASSERT_LE(peak_a, k.a * (1.0 + 1e-9)) << k.c << " " << s0;
          ASSERT_LE(peak_j, k.j * (1.0 + 1e-9)) << k.c << " " << s0;
          worst_a = std::max(worst_a, peak_a / k.a);
          worst_j = std::max(worst_j, peak_j / k.j);
          ++stops;
        }
      }
    }
  }
  std::printf("%d stops on sweeps speeding up and slowing down: |alpha| reaches %.6f, |jerk| %.6f of the limit\n",
              stops, worst_a, worst_j);
  EXPECT_GT(worst_j, 0.9999);  // the bound is met (steady; measured 0.99998): a phase with too little room exceeds it
}

// Stops at the plan's ends (at its start, just before its end and at it), with and without a jerk
// limit: planned (no phase past the plan's end is read), and, where certified, within the limits.
TEST(ScaleBounds, a_stop_at_the_ends_of_the_plan_is_planned_and_within_the_limits) {
  test::Random rng;
  int certified = 0;
  for (int i = 0; i < 18; ++i) {
    const Trajectory tr = random_plan(rng, i);
    if (tr.method() == Method::slerp) continue;
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    RateBounds whole;
    ASSERT_TRUE(source.rate_bounds(0.0, tr.duration(), whole));
    const double a = std::max(whole.alpha, 1e-3) * 1.5, j = tr.method() == Method::c2 ? whole.jerk * 1.5 : 0.0;
    for (const double tau0 : {0.0, tr.duration() - 1e-9, tr.duration()}) {
      const ScaleBounds b = scale_bounds(source, tau0, 1.0, 0.0, 0.0, a, j, 1000.0);
      const ScaleProfile stop = profile_of(b, 1.0, 0.0, 0.0);
      ASSERT_TRUE(std::isfinite(stop.duration())) << "plan " << i << " tau0 " << tau0;
      // At the plan's end no phased braking is planned (nothing of the path is left to brake
      // along), and a certified stop from s = 1 takes time: never an instantaneous drop of s.
      if (tau0 == tr.duration()) EXPECT_EQ(b.brake.phases, 0) << "plan " << i;
      EXPECT_TRUE(!b.certified || stop.duration() > 0.0) << "plan " << i << " tau0 " << tau0;
      if (!b.certified) continue;
      ++certified;
      const StopPeaks peaks = sample_stop(tr, tau0, stop, 400, b.brake);
      EXPECT_LE(peaks.alpha, a * (1.0 + 1e-9)) << "plan " << i << " tau0 " << tau0;
      if (j > 0.0) EXPECT_LE(peaks.jerk, j * (1.0 + 1e-9)) << "plan " << i << " tau0 " << tau0;
      EXPECT_TRUE(peaks.on_path) << "plan " << i << " tau0 " << tau0;
    }
  }
  EXPECT_GT(certified, 12);
}

// A stop close to the end of a plan that ends at rest, with a jerk limit: where the plan itself
// comes to rest sooner than a stop along it would, the stop follows the plan to its end (one
// piece of s'' = 0; TimeScale then holds the end), certified by the path's own bounds at that
// speed; within the limits at every sampled instant and on the path. Random c2 plans at rest at
// their ends, limits 1.05 x the path's own, stops over their last 10 %: every stop ends no later
// than the plan's rest, 12 of the 60 by following it (the others brake sooner).
TEST(ScaleBounds, a_stop_near_the_end_of_a_plan_at_rest_follows_the_plan_where_it_rests_sooner) {
  test::Random rng;
  int stops = 0, followed = 0;
  for (int i = 2; i < 2 + 6 * 10; i += 6) {  // c2, ends at rest (random_plan)
    const Trajectory tr = random_plan(rng, i);
    ASSERT_EQ(tr.method(), Method::c2);
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    RateBounds whole;
    ASSERT_TRUE(source.rate_bounds(0.0, tr.duration(), whole));
    const double a = std::max(whole.alpha, 1e-3) * 1.05, j = std::max(whole.jerk, 1e-3) * 1.05;
    for (const double f : {0.001, 0.003, 0.01, 0.03, 0.1, 0.02}) {
      const double tau0 = tr.duration() * (1.0 - f), s0 = f == 0.02 ? 0.5 : 1.0;
      if (tr.at(tau0).omega.norm() < 1e-6) continue;
      const ScaleBounds b = scale_bounds(source, tau0, s0, 0.0, 0.0, a, j, 1000.0);
      ASSERT_TRUE(b.certified) << "plan " << i << " f " << f;
      ++stops;
      const ScaleProfile stop = profile_of(b, s0, 0.0, 0.0);
      const StopPeaks peaks = sample_stop(tr, tau0, stop, 400, b.brake);
      EXPECT_LE(peaks.alpha, a * (1.0 + 1e-9)) << "plan " << i << " f " << f;
      EXPECT_LE(peaks.jerk, j * (1.0 + 1e-9)) << "plan " << i << " f " << f;
      EXPECT_TRUE(peaks.on_path) << "plan " << i << " f " << f;
      const double rest = (tr.duration() - tau0) / s0;
      if (b.pieces.count == 1 && b.pieces.dds[0] == 0.0) {
        ++followed;
        EXPECT_LE(stop.duration(), rest * (1.0 + 1e-7) + 2e-9) << "plan " << i << " f " << f;
        EXPECT_GE(tau0 + stop.covered(), tr.duration()) << "plan " << i << " f " << f;
      }
      // Never slower than following the plan (where that is within the limits: here it is, the
      // limits are 1.05 x the path's own).
      EXPECT_LE(stop.duration(), rest * (1.0 + 1e-7) + 2e-9) << "plan " << i << " f " << f;
    }
  }
  std::printf("%d stops near a plan's end at rest, %d follow the plan\n", stops, followed);
  EXPECT_GE(followed, 8);  // measured: 12 of 60
}

// A braking in phases (BrakeSchedule) as a profile: s continuous and falling to rest, s' = -rate
// in each phase, the plan time covered (s_k^2 - s_(k+1)^2) / (2 rate) per phase, in
// (s_k - s_(k+1)) / rate of loop time; a schedule that does not end at rest is none (s = 0 at once).
TEST(ScaleProfile, a_braking_in_phases_is_continuous_in_s_and_covers_the_plan_time_of_its_phases) {
  BrakeSchedule b;
  b.phases = 3;
  const double s[4] = {0.8, 0.6, 0.3, 0.0}, rate[3] = {2.0, 3.0, 5.0};
  std::copy(s, s + 4, b.s);
  std::copy(rate, rate + 3, b.rate);
  const ScaleProfile p(b);
  double t = 0.0, covered = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double h = (s[k] - s[k + 1]) / rate[k];
    const ScaleProfile::Point mid = p.at(t + 0.5 * h);
    EXPECT_NEAR(mid.ds, -rate[k], 1e-15) << k;
    EXPECT_NEAR(mid.s, 0.5 * (s[k] + s[k + 1]), 1e-15) << k;
    EXPECT_NEAR(mid.integral, covered + (s[k] * s[k] - mid.s * mid.s) / (2.0 * rate[k]), 1e-15) << k;
    EXPECT_NEAR(p.at(std::nextafter(t + h, 0.0)).s, s[k + 1], 1e-12) << k;
    t += h;
    covered += (s[k] * s[k] - s[k + 1] * s[k + 1]) / (2.0 * rate[k]);
    if (k < 2) EXPECT_NEAR(p.at(t).s, s[k + 1], 1e-15) << k;
  }
  EXPECT_NEAR(p.duration(), t, 1e-15);
  EXPECT_NEAR(p.covered(), covered, 1e-15);
  EXPECT_EQ(p.at(t).s, 0.0);
  EXPECT_EQ(p.at(t).ds, 0.0);
  EXPECT_GE(p.trough(), 0.0);
  EXPECT_EQ(p.peak(), 0.8);
  b.s[3] = 0.1;  // not at rest at its end
  EXPECT_EQ(ScaleProfile(b).duration(), 0.0);
  EXPECT_EQ(ScaleProfile(b).at(0.0).s, 0.0);
}

}  // namespace
}  // namespace rotrax
