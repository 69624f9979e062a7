// Generator::bounds, the certified peaks over a window of the planned motion (issue 14: speed
// changes and stops along a followed path are planned on them): on random cases and random
// windows every dense sample of the returned State lies within the window's bounds, the bounds
// never exceed the whole plan's certificate, and they are exact where the motion is a rotation
// about a fixed axis (a cruise has no alpha and no jerk, whatever the plan does before and after).
// Count: ROTRAX_TEST_COUNT (default 3000 cases, 6 windows each), divided by
// ROTRAX_ONLINE_COUNT_DIVISOR (the ASan build sets 20). Seed: ROTRAX_TEST_SEED.
#include <algorithm>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "online_support.hpp"

namespace rotrax::test {
namespace {

using online::Generator;
using online::Result;

// The largest |omega|, |alpha|, |jerk| of `samples` + 1 evenly spaced states over [t0, t1].
Peaks window_samples(const Generator& g, double t0, double t1, int samples) {
  Peaks best;
  for (int k = 0; k <= samples; ++k) {
    const Peaks p = norms(g.at(samples > 0 ? t0 + (t1 - t0) * k / samples : t0));
    best.omega = std::max(best.omega, p.omega);
    best.alpha = std::max(best.alpha, p.alpha);
    best.jerk = std::max(best.jerk, p.jerk);
  }
  return best;
}

TEST(OnlineWindow, every_sample_of_a_window_is_within_its_bounds_and_they_are_within_the_certificate) {
  Random rng;
  const std::size_t count =
      Random::count(3000) / std::max<std::uint64_t>(1, env_or("ROTRAX_ONLINE_COUNT_DIVISOR", ROTRAX_ONLINE_DIVISOR));
  std::size_t windows = 0;
  std::vector<double> tightness;  // largest sample / bound of alpha, where the bound is not 0
  for (std::size_t n = 0; n < count; ++n) {
    const Case c = random_case(rng);
    Generator g(c.limits);
    const Result r = g.update(c.start, c.target);
    if (r == Result::uncertified || r == Result::invalid_input) continue;
    const double T = g.duration();
    const Generator::Certificate& cert = g.certificate();
    for (int w = 0; w < 6; ++w) {
      // Windows anywhere in [0, 1.2 T], from an instant to the whole plan; the instants 0 and T
      // (piece boundaries: with alpha_0 = 0 the fallback's brake starts at 0).
      double t0 = rng.uniform(0.0, 1.2 * T), t1 = rng.uniform(0.0, 1.2 * T);
      if (w == 0) t0 = 0.0, t1 = T;
      if (w == 1) t1 = t0;
      if (w == 2) t0 = t1 = 0.0;
      if (w == 3) t0 = t1 = T;
      if (t1 < t0) std::swap(t0, t1);
      const Generator::Certificate b = g.bounds(t0, t1);
      const Peaks s = window_samples(g, t0, t1, t1 > t0 ? 200 : 0);
      SCOPED_TRACE("case " + std::to_string(n) + " seed " + std::to_string(rng.seed()) + " window [" +
                   std::to_string(t0) + ", " + std::to_string(t1) + "] of " + std::to_string(T) + " s");
      ++windows;
      const double tol = 1 + 1e-9;
      // Rounding of the sampled state: 1e-12 of the limit (a cruise's jerk samples ~1e-15, bound 0).
      ASSERT_LE(s.omega, b.omega * tol + 1e-12 * c.limits.max_velocity);
      ASSERT_LE(s.alpha, b.alpha * tol + 1e-12 * c.limits.max_acceleration);
      ASSERT_LE(s.jerk, b.jerk * tol + 1e-12 * c.limits.max_jerk);
      if (t1 <= T) {
        // (At t1 = T the target's own rate joins: equal to the plan's end rate to rounding.)
        ASSERT_LE(b.omega, cert.omega * (1 + 1e-12));
        ASSERT_LE(b.alpha, cert.alpha);
        ASSERT_LE(b.jerk, cert.jerk);
      }
      if (b.alpha > 0.0 && t1 > t0) tightness.push_back(s.alpha / b.alpha);
    }
  }
  ASSERT_GT(windows, count);  // most cases are planned
  std::sort(tightness.begin(), tightness.end());
  if (!tightness.empty()) {
    std::printf("%zu windows; largest sampled |alpha| / its bound: median %.3f, p10 %.3f\n", windows,
                tightness[tightness.size() / 2], tightness[tightness.size() / 10]);
  }
}

// A long rest-to-rest move about one axis: accelerate, cruise at V, brake. Over a window inside
// the cruise the bounds are exactly (V, 0, 0), though the whole plan's certificate is (V, A, J).
TEST(OnlineWindow, a_cruise_window_of_a_rotation_about_a_fixed_axis_has_no_alpha_and_no_jerk) {
  const online::Limits l{1.0, 4.0, 40.0};
  Generator g(l);
  State start;
  start.q = Eigen::Quaterniond::Identity();
  ASSERT_EQ(g.update(start, {from_rotvec(Eigen::Vector3d(0.0, 0.0, 3.0)), Eigen::Vector3d::Zero()}), Result::ok);
  const double T = g.duration();  // 3 rad at 1 rad/s, about 0.35 s of ramps
  ASSERT_GT(T, 3.0);
  const Generator::Certificate whole = g.bounds(0.0, T);
  EXPECT_NEAR(whole.alpha, 4.0, 1e-9);
  EXPECT_NEAR(whole.jerk, 40.0, 1e-9);
  const Generator::Certificate cruise = g.bounds(1.0, 2.0);
  EXPECT_NEAR(cruise.omega, 1.0, 1e-12);
  EXPECT_EQ(cruise.alpha, 0.0);
  EXPECT_EQ(cruise.jerk, 0.0);
  // The brake at the end: alpha up to A again; after the end, rest.
  EXPECT_NEAR(g.bounds(T - 0.2, T).alpha, 4.0, 1e-9);
  const Generator::Certificate after = g.bounds(T + 1.0, T + 2.0);
  EXPECT_EQ(after.omega, 0.0);
  EXPECT_EQ(after.alpha, 0.0);
}

// The fallback from a start moving across the line to the target with alpha_0 = 0: no settle, the
// brake starts at 0. The instant window [0, 0] is the brake's start (it once matched no piece: 0).
TEST(OnlineWindow, the_instant_where_the_fallback_brake_starts_is_bounded) {
  const online::Limits l{1.0, 2.0, 10.0};
  int fallbacks = 0;
  for (int k = 0; k < 20; ++k) {
    Generator g(l);
    State start;
    start.q = Eigen::Quaterniond::Identity();
    start.omega = Eigen::Vector3d(0.0, 0.3 + 0.03 * k, 0.0);
    ASSERT_NE(g.update(start, {from_rotvec(Eigen::Vector3d(3.0, 0.0, 0.0)), Eigen::Vector3d::Zero()}),
              Result::uncertified);
    if (!g.certificate().stopped) continue;
    ++fallbacks;
    EXPECT_GE(g.bounds(0.0, 0.0).omega, g.at(0.0).omega.norm() * (1 - 1e-12)) << k;
    EXPECT_GE(g.bounds(0.0, 0.0).jerk, g.at(0.0).jerk.norm() * (1 - 1e-12)) << k;
  }
  EXPECT_GT(fallbacks, 0);  // the case this test is about was planned
}

// A moving target: past duration() the bounds are the target's own rate.
TEST(OnlineWindow, past_the_end_the_bounds_are_the_target_rate) {
  const online::Limits l{2.0, 4.0, 40.0};
  Generator g(l);
  State start;
  start.q = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d wT(0.3, -0.4, 0.0);
  ASSERT_EQ(g.update(start, {from_rotvec(Eigen::Vector3d(0.5, 0.2, 0.1)), wT}), Result::ok);
  const double T = g.duration();
  const Generator::Certificate after = g.bounds(T + 0.5, T + 3.0);
  EXPECT_NEAR(after.omega, wT.norm(), 1e-12);
  EXPECT_EQ(after.alpha, 0.0);
  EXPECT_EQ(after.jerk, 0.0);
}

}  // namespace
}  // namespace rotrax::test
