// The online generator's hand-off, its derivatives against finite differences, its time against
// the closed-form 1-D optimum, and the singular and edge cases of issue 14.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <gtest/gtest.h>

#include "online_support.hpp"

namespace rotrax::test {
namespace {

using online::Generator;
using online::Limits;
using online::Result;
using online::Target;

State rest(const Eigen::Quaterniond& q) {
  State s;
  s.q = q;
  return s;
}

// The end of the planned motion itself (just before duration()).
State end_of(const Generator& g) { return g.at(g.duration() > 0.0 ? std::nextafter(g.duration(), 0.0) : 0.0); }

void expect_within_limits(const Generator& g, const Limits& l) {
  const Peaks p = sampled_peaks(g, 2000);
  EXPECT_LE(p.omega, l.max_velocity * (1 + 1e-9));
  EXPECT_LE(p.alpha, l.max_acceleration * (1 + 1e-9));
  EXPECT_LE(p.jerk, l.max_jerk * (1 + 1e-9));
}

TEST(OnlineGenerator, constructor_rejects_limits_that_are_not_positive_and_finite) {
  EXPECT_THROW(Generator({0.0, 1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(Generator({1.0, -1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(Generator({1.0, 1.0, INFINITY}), std::invalid_argument);
  EXPECT_NO_THROW(Generator({1.0, 1.0, 1.0}));
}

TEST(OnlineGenerator, hand_off_reproduces_the_state_planned_from) {
  Random rng;
  const std::size_t count = Random::count(20000);
  std::size_t checked = 0;
  double dq = 0.0, dw = 0.0, da = 0.0;
  for (std::size_t n = 0; n < count; ++n) {
    const Case c = random_case(rng);
    Generator g(c.limits);
    const Result r = g.update(c.start, c.target);
    if (r == Result::uncertified) continue;
    ++checked;
    const State s = g.at(0.0);
    dq = std::max(dq, angular_distance(s.q, c.start.q));
    dw = std::max(dw, (s.omega - c.start.omega).norm());
    da = std::max(da, (s.alpha - c.start.alpha).norm());
    ASSERT_LE(angular_distance(s.q, c.start.q), 1e-12) << n;
    ASSERT_LE((s.omega - c.start.omega).norm(), 1e-9) << n;
    ASSERT_LE((s.alpha - c.start.alpha).norm(), 1e-6) << n;
  }
  std::printf("hand-off over %zu plans: |dq| %.3g rad, |domega| %.3g rad/s, |dalpha| %.3g rad/s^2\n", checked, dq, dw,
              da);
  EXPECT_GT(checked, count / 10);
}

TEST(OnlineGenerator, omega_alpha_and_jerk_agree_with_finite_differences_of_the_returned_state) {
  Random rng;
  std::size_t checked = 0;
  for (std::size_t n = 0; n < 3000 && checked < 200; ++n) {
    const Case c = random_case(rng);
    Generator g(c.limits);
    if (g.update(c.start, c.target) == Result::uncertified || g.duration() <= 0.0) continue;
    ++checked;
    const double T = g.duration();
    const double h = 1e-6 * T;
    for (int k = 1; k < 20; ++k) {
      const double t = T * k / 20.0;
      const State m = g.at(t - h), s = g.at(t), p = g.at(t + h);
      // q' = omega q / 2 (world omega): omega ~ rotvec(q(t+h) q(t-h)^-1) / (2h).
      const Eigen::Vector3d w_fd = to_rotvec(p.q * m.q.conjugate()) / (2.0 * h);
      const Eigen::Vector3d a_fd = (p.omega - m.omega) / (2.0 * h);
      const Eigen::Vector3d j_fd = (p.alpha - m.alpha) / (2.0 * h);
      const Limits& l = c.limits;
      ASSERT_LE((w_fd - s.omega).norm(), 1e-6 * l.max_velocity + 1e-9) << n << " t " << t;
      ASSERT_LE((a_fd - s.alpha).norm(), 1e-5 * l.max_acceleration + 1e-9) << n << " t " << t;
      // jerk may switch at t: the central difference is the mean of the two sides.
      ASSERT_LE((j_fd - 0.5 * (p.jerk + m.jerk)).norm(), 1e-4 * l.max_jerk + 1e-9) << n << " t " << t;
    }
  }
  EXPECT_GE(checked, 100U);
}

TEST(OnlineGenerator, rest_to_rest_on_a_great_circle_takes_the_one_dimensional_optimum) {
  Random rng;
  const std::size_t count = Random::count(5000);
  double worst = 0.0;
  for (std::size_t n = 0; n < count; ++n) {
    const Limits l = random_limits(rng);
    const Eigen::Quaterniond q0 = rng.rotation();
    const double angle = n % 10 == 0 ? 3.14159265358979 : rng.uniform(1e-6, 3.1);
    const Eigen::Vector3d axis = in_ball(rng, 1.0).normalized();
    Generator g(l);
    ASSERT_EQ(g.update(rest(q0), {q0 * from_rotvec(angle * axis), Eigen::Vector3d::Zero()}), Result::ok) << n;
    const double optimum = double_s_time(angle, l.max_velocity, l.max_acceleration, l.max_jerk);
    const double ratio = g.duration() / optimum;
    worst = std::max(worst, ratio);
    ASSERT_LE(ratio, 1.10) << n;
    ASSERT_GE(ratio, 1.0 - 1e-9) << n;  // nothing beats the 1-D optimum (a check of the check)
    // The general reference (online_support.hpp) from rest is this double S too.
    ASSERT_NEAR(fastest_1d(angle, 0.0, 0.0, 0.0, l.max_velocity, l.max_acceleration, l.max_jerk), optimum,
                1e-9 * optimum)
        << n;
  }
  std::printf("rest to rest on a great circle: worst duration / 1-D optimum %.12f over %zu cases\n", worst, count);
}

TEST(OnlineGenerator, general_time_is_reported_against_a_lower_bound) {
  // Lower bound: issue 14's reference (geodesic_reference in online_support.hpp, the 1-D optimum
  // along the geodesic from the start's along-components), and the least time to brake |omega_0|
  // to 0 (|d|omega|/dt| <= |alpha|, jerk-limited), the larger of the two.
  Random rng;
  std::vector<double> ratios;
  for (std::size_t n = 0; n < 5000; ++n) {
    const Case c = random_case(rng);
    Generator g(c.limits);
    if (g.update(c.start, c.target) != Result::ok) continue;
    const double A = c.limits.max_acceleration, J = c.limits.max_jerk;
    const double w0 = c.start.omega.norm();
    const double brake = w0 >= A * A / J ? w0 / A + A / J : 2.0 * std::sqrt(w0 / J);
    const double bound = std::max(geodesic_reference(c.start, c.target.q, c.target.omega, c.limits), brake);
    if (bound > 0.0) ratios.push_back(g.duration() / bound);
  }
  ASSERT_FALSE(ratios.empty());
  std::sort(ratios.begin(), ratios.end());
  std::printf("general (ok plans %zu): duration / lower bound median %.3f p90 %.3f worst %.3f\n", ratios.size(),
              ratios[ratios.size() / 2], ratios[ratios.size() * 9 / 10], ratios.back());
  EXPECT_LT(ratios[ratios.size() / 2], 10.0);
}

TEST(OnlineGenerator, target_equal_to_the_current_state_is_reached_at_once) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.3, -0.5, 0.1, 0.8).normalized();
  Generator g({1.0, 2.0, 10.0});
  ASSERT_EQ(g.update(rest(q), {q, Eigen::Vector3d::Zero()}), Result::ok);
  EXPECT_EQ(g.duration(), 0.0);
  EXPECT_LE(angular_distance(g.at(0.0).q, q), 1e-15);
  EXPECT_LE(angular_distance(g.at(5.0).q, q), 1e-15);
  EXPECT_TRUE(g.at(5.0).omega.isZero(0.0));
}

TEST(OnlineGenerator, antipodal_tiny_and_sign_flipped_targets) {
  const Limits l{1.5, 3.0, 20.0};
  const Eigen::Quaterniond q0 = Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized();
  for (const double angle : {3.14159265358979323846, 1e-12, 1e-6, 0.5}) {
    for (const double sign : {1.0, -1.0}) {
      Eigen::Quaterniond qT = q0 * from_rotvec(angle * Eigen::Vector3d(0.0, 0.6, 0.8));
      qT.coeffs() *= sign;  // -q is the same rotation
      Generator g(l);
      ASSERT_EQ(g.update(rest(q0), {qT, Eigen::Vector3d::Zero()}), Result::ok) << angle;
      EXPECT_LE(angular_distance(end_of(g).q, qT), 1e-9) << angle;
      // The quaternions hold the angle to ~1e-16 rad absolute: 1e-4 relative at 1e-12, and the time
      // goes as angle^(1/3) there.
      const double rel = angle < 1e-9 ? 1e-4 : 1e-9;
      EXPECT_NEAR(g.duration(), double_s_time(angle, l.max_velocity, l.max_acceleration, l.max_jerk),
                  rel * g.duration() + 1e-12)
          << angle;
      expect_within_limits(g, l);
    }
  }
}

TEST(OnlineGenerator, start_at_the_velocity_limit_pointing_away_brakes_and_comes_back) {
  const Limits l{2.0, 4.0, 40.0};
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d n(0.0, 0.0, 1.0);
  State s = rest(q0);
  s.omega = -l.max_velocity * n;  // the target is at +0.8 rad about n
  Generator g(l);
  ASSERT_EQ(g.update(s, {from_rotvec(0.8 * n), Eigen::Vector3d::Zero()}), Result::ok);
  EXPECT_LE(angular_distance(end_of(g).q, from_rotvec(0.8 * n)), 1e-9);
  expect_within_limits(g, l);
  // Lower bound: braking 2 rad/s at A = 4 (jerk 40) alone takes 0.6 s, then 0.8 rad plus the
  // braking distance remain.
  EXPECT_GT(g.duration(), 0.6);
}

TEST(OnlineGenerator, target_with_omega_is_met_with_that_omega_and_followed_after) {
  const Limits l{2.0, 4.0, 40.0};
  const Eigen::Vector3d n = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  const Eigen::Vector3d omega_T = 1.0 * n;  // a subject sweeping along the great circle
  const Eigen::Quaterniond qT = from_rotvec(0.7 * n);
  Generator g(l);
  ASSERT_EQ(g.update(rest(Eigen::Quaterniond::Identity()), {qT, omega_T}), Result::ok);
  const State e = end_of(g);
  EXPECT_LE(angular_distance(e.q, qT), 1e-9);
  EXPECT_LE((e.omega - omega_T).norm(), 1e-9);
  EXPECT_LE(e.alpha.norm(), 1e-9);
  expect_within_limits(g, l);
  // After duration() it moves with the target: q_T rotated by omega_T dt.
  const State later = g.at(g.duration() + 0.25);
  EXPECT_LE(angular_distance(later.q, from_rotvec(0.25 * omega_T) * qT), 1e-12);
  EXPECT_LE((later.omega - omega_T).norm(), 1e-12);
}

TEST(OnlineGenerator, replanning_every_cycle_along_a_moving_target_keeps_moving) {
  // 1 kHz replanning towards a target sweeping at 0.8 rad/s with its omega: once caught up the
  // motion never stops between targets.
  const Limits l{2.0, 4.0, 40.0};
  const Eigen::Vector3d n(0.0, 0.0, 1.0);
  Generator g(l);
  State s = rest(Eigen::Quaterniond::Identity());
  double least = INFINITY;
  for (int k = 0; k < 3000; ++k) {
    const double t = 1e-3 * k;
    const Target target{from_rotvec((0.3 + 0.8 * t) * n), 0.8 * n};
    ASSERT_EQ(g.update(s, target), Result::ok) << k;
    s = g.at(1e-3);
    if (t > 1.5) least = std::min(least, s.omega.norm());
  }
  EXPECT_GT(least, 0.79);
}

TEST(OnlineGenerator, non_finite_input_keeps_the_previous_trajectory) {
  Generator g({1.0, 2.0, 10.0});
  ASSERT_EQ(g.update(rest(Eigen::Quaterniond::Identity()), {from_rotvec(Eigen::Vector3d(0.5, 0, 0)), {}}), Result::ok);
  const double T = g.duration();
  State bad = rest(Eigen::Quaterniond::Identity());
  bad.omega.x() = NAN;
  EXPECT_EQ(g.update(bad, {Eigen::Quaterniond::Identity(), {}}), Result::invalid_input);
  Target t{Eigen::Quaterniond(INFINITY, 0, 0, 0), {}};
  EXPECT_EQ(g.update(rest(Eigen::Quaterniond::Identity()), t), Result::invalid_input);
  EXPECT_EQ(g.update(rest(Eigen::Quaterniond(0, 0, 0, 0)), {}), Result::invalid_input);
  EXPECT_EQ(g.duration(), T);
  EXPECT_LE(angular_distance(end_of(g).q, from_rotvec(Eigen::Vector3d(0.5, 0, 0))), 1e-9);
}

TEST(OnlineGenerator, start_outside_the_limits_is_recovering_within_alpha_and_jerk) {
  const Limits l{1.0, 2.0, 10.0};
  State s = rest(Eigen::Quaterniond::Identity());
  s.omega = Eigen::Vector3d(0.0, 0.0, 1.5);  // above V, along the line to the target
  Generator g(l);
  ASSERT_EQ(g.update(s, {from_rotvec(Eigen::Vector3d(0, 0, 1.0)), {}}), Result::recovering);
  const Peaks p = sampled_peaks(g, 2000);
  EXPECT_LE(p.alpha, l.max_acceleration * (1 + 1e-9));
  EXPECT_LE(p.jerk, l.max_jerk * (1 + 1e-9));
  EXPECT_LE(angular_distance(end_of(g).q, from_rotvec(Eigen::Vector3d(0, 0, 1.0))), 1e-9);
}

TEST(OnlineGenerator, target_omega_above_the_limit_is_clamped_and_said) {
  const Limits l{1.0, 2.0, 10.0};
  Generator g(l);
  const Eigen::Vector3d n(1.0, 0.0, 0.0);
  ASSERT_EQ(g.update(rest(Eigen::Quaterniond::Identity()), {from_rotvec(0.5 * n), 3.0 * n}), Result::target_clamped);
  EXPECT_NEAR(end_of(g).omega.norm(), 1.0, 1e-9);
}

}  // namespace
}  // namespace rotrax::test
