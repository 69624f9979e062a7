// The aimed brake of the generator's fallback (src/online/stop.hpp, aim_brake; white box): the
// brake cruises on about its own axis to the point of its great circle nearest the chart plan's
// goal and brakes there, when that and the rest-to-rest after it are faster. Checked: on the circle
// ahead it ends at the goal itself; anywhere, when it is used it ends at rest at the point of the
// circle nearest the goal (against a scan of the circle), its peaks are within the limits and
// those it reports, and the fallback with it is faster than without. Count: ROTRAX_TEST_COUNT
// (default 2000), seed: ROTRAX_TEST_SEED.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "online_support.hpp"
#include "profile.hpp"
#include "stop.hpp"

namespace rotrax::test {
namespace {

using online::detail::aim_brake;
using online::detail::plan_stop;
using online::detail::rest_to_rest_time;
using online::detail::sample;
using online::detail::Stop;
using online::detail::StopPeaks;

// The brake's largest |v|, |a|, |j| from dense samples of its profile.
Peaks brake_samples(const Stop& s) {
  Peaks p;
  const double T = s.brake.duration();
  for (int k = 0; k <= 2000; ++k) {
    const online::detail::Sample x = sample(s.brake, T * k / 2000.0);
    p.omega = std::max(p.omega, std::abs(x.v));
    p.alpha = std::max(p.alpha, std::abs(x.a));
    p.jerk = std::max(p.jerk, std::abs(x.j));
  }
  return p;
}

Eigen::Quaterniond brake_end(const Stop& s) { return from_rotvec(s.brake.p[s.brake.n] * s.n) * s.qs; }

TEST(OnlineAim, a_goal_on_the_circle_ahead_is_reached_by_the_brake_itself) {
  Random rng;
  for (std::size_t n = 0; n < Random::count(2000); ++n) {
    const online::Limits l = random_limits(rng);
    const Eigen::Quaterniond q0 = rng.rotation();
    const Eigen::Vector3d axis = in_ball(rng, 1.0).normalized();
    Stop s;
    StopPeaks peaks;
    // At V about a fixed axis (no settle): the plain brake ends after the angle d_b.
    ASSERT_TRUE(
        plan_stop(q0, l.max_velocity * axis, Eigen::Vector3d::Zero(), l.max_acceleration, l.max_jerk, s, peaks));
    const double d_b = s.brake.p[s.brake.n], extra = rng.uniform(1e-3, 3.1);  // (ahead: < pi)
    const Eigen::Quaterniond goal = from_rotvec((d_b + extra) * axis) * q0;
    const double before = s.duration;
    SCOPED_TRACE("case " + std::to_string(n) + " seed " + std::to_string(rng.seed()));
    // A cruise at V over `extra` is faster than any rest-to-rest over it (that takes extra / V and more).
    ASSERT_TRUE(aim_brake(s, goal, l.max_velocity, l.max_acceleration, l.max_jerk, peaks));
    EXPECT_LE(angular_distance(brake_end(s), goal), 1e-12 * (1.0 + d_b + extra));
    EXPECT_NEAR(s.duration, before + extra / l.max_velocity, 1e-9 * s.duration);
    EXPECT_EQ(s.brake.v[s.brake.n], 0.0);
    const Peaks p = brake_samples(s);
    EXPECT_LE(p.omega, l.max_velocity * (1 + 1e-12));
    EXPECT_LE(p.alpha, l.max_acceleration * (1 + 1e-12));
    EXPECT_LE(p.jerk, l.max_jerk * (1 + 1e-12));
  }
}

TEST(OnlineAim, an_aimed_brake_ends_at_rest_nearest_the_goal_within_the_limits_and_is_faster) {
  Random rng;
  std::size_t used = 0;
  const std::size_t count = Random::count(2000);
  for (std::size_t n = 0; n < count; ++n) {
    const Case c = random_case(rng);
    const online::Limits& l = c.limits;
    const double V = l.max_velocity, A = l.max_acceleration, J = l.max_jerk;
    Stop s;
    StopPeaks peaks;
    if (!plan_stop(c.start.q, c.start.omega, c.start.alpha, A, J, s, peaks)) continue;
    if (peaks.omega > V) continue;  // (a start outside the limits is not aimed)
    const Stop plain = s;
    const double plain_total = s.duration + rest_to_rest_time(angular_distance(brake_end(s), c.target.q), V, A, J);
    SCOPED_TRACE("case " + std::to_string(n) + " seed " + std::to_string(rng.seed()));
    if (!aim_brake(s, c.target.q, V, A, J, peaks)) continue;
    ++used;
    const double gap = angular_distance(brake_end(s), c.target.q);
    // Faster overall (with the rest-to-rest that follows), and the settle is untouched.
    EXPECT_LE(s.duration + rest_to_rest_time(gap, V, A, J), plain_total * (1 + 1e-12));
    EXPECT_EQ(s.tau, plain.tau);
    EXPECT_EQ(s.qs.coeffs(), plain.qs.coeffs());
    // At rest, at the point of the circle Exp(phi n) q_s nearest the goal (a scan of the circle).
    EXPECT_EQ(s.brake.v[s.brake.n], 0.0);
    double nearest = INFINITY;
    for (int k = 0; k < 20000; ++k) {
      const double phi = 2.0 * std::numbers::pi * k / 20000.0;
      nearest = std::min(nearest, angular_distance(from_rotvec(phi * s.n) * s.qs, c.target.q));
    }
    EXPECT_LE(gap, nearest + 1e-9);
    EXPECT_GE(gap, nearest - 1e-3);  // (the scan's own spacing, 3e-4 rad)
    const Peaks p = brake_samples(s);
    EXPECT_LE(p.omega, V * (1 + 1e-12));
    EXPECT_LE(p.alpha, A * (1 + 1e-12));
    EXPECT_LE(p.jerk, J * (1 + 1e-12));
    EXPECT_LE(p.omega, peaks.omega * (1 + 1e-12));
    EXPECT_LE(p.alpha, peaks.alpha * (1 + 1e-12));
  }
  std::printf("%zu of %zu stops aimed\n", used, count);
  EXPECT_GT(used, count / 40);  // measured 7 % (seeds 1 to 5: see the note)
}

}  // namespace
}  // namespace rotrax::test
