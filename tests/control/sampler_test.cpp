// Sampler: the exact tick grid, unwrapped Euler angles, mount joints (pan-tilt, 3 axes, sign and
// offset, multi-turn), joint rates against finite differences, gimbal lock, joint-limit refusal.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../plan/reference_data.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

const EulerConvention kZYX{{Axis::Z, Axis::Y, Axis::X}, AxesFrame::Rotating};

Eigen::Quaterniond pan_tilt(double pan, double tilt) { return from_euler(Eigen::Vector3d(pan, tilt, 0.0), kZYX); }

Trajectory timed(Method m, const std::vector<Eigen::Quaterniond>& q, double dt = 1.0) {
  std::vector<double> t(q.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = dt * static_cast<double>(i);
  return Trajectory(m, q, t);
}

Mount pan_tilt_mount(double tilt_sign = 1.0, double tilt_offset = 0.0) {
  Mount m;
  m.joints.push_back({"pan", Axis::Z, -100.0, 100.0, 0.0, 1.0, 0.0});
  m.joints.push_back({"tilt", Axis::Y, -1.5, 1.5, 0.0, tilt_sign, tilt_offset});
  return m;
}

TEST(SamplerGrid, ticks_are_k_over_rate_and_the_last_lands_on_the_duration) {
  const auto q = test::reference_waypoints(0);
  for (double dt : {1.0, 1.0 / 3.0, 0.12345}) {
    const Trajectory tr = timed(Method::bezier, q, dt);
    const Sampler s(tr, SamplerOptions{1000.0, {}, {}});
    const std::size_t n = s.tick_count();
    ASSERT_GE(n, 2u);
    EXPECT_EQ(s.tick_time(n - 1), tr.duration());
    for (std::size_t k = 0; k + 1 < n; ++k) {
      ASSERT_EQ(s.tick_time(k), static_cast<double>(k) / 1000.0);
      ASSERT_LT(s.tick_time(k), tr.duration());
    }
    // The last tick is within one period of the one before it, and never a duplicate.
    EXPECT_GT(s.tick_time(n - 1), s.tick_time(n - 2));
    EXPECT_LE(s.tick_time(n - 1) - s.tick_time(n - 2), 1e-3 + 1e-15);
    // The final setpoint is the final waypoint.
    EXPECT_LT(test::sign_free_distance(s.tick(n - 1, nullptr).q, q.back()), 1e-15);
  }
  // Exactly divisible: 7 s at 1 kHz gives 7001 ticks, the last at 7000 / 1000.
  const Trajectory tr = timed(Method::bezier, q);
  const Sampler s(tr, SamplerOptions{1000.0, {}, {}});
  EXPECT_EQ(s.tick_count(), 7001u);
  EXPECT_EQ(s.tick_time(7000), 7.0);
}

TEST(SamplerGrid, bad_rate_is_refused) {
  const Trajectory tr = timed(Method::bezier, test::reference_waypoints(0));
  EXPECT_THROW(Sampler(tr, SamplerOptions{0.0, {}, {}}), std::invalid_argument);
  EXPECT_THROW(Sampler(tr, SamplerOptions{std::nan(""), {}, {}}), std::invalid_argument);
}

TEST(SamplerEuler, euler_angles_are_unwrapped_over_several_turns) {
  std::vector<Eigen::Quaterniond> q;
  for (int i = 0; i <= 9; ++i) q.push_back(pan_tilt(i * 2.0 * kPi / 3.0 * 0.999, 0.3));  // ~3 turns of yaw
  const Trajectory tr = timed(Method::bezier, q);
  const Sampler s(tr, SamplerOptions{200.0, kZYX, {}});
  Setpoint prev = s.tick(0, nullptr);
  for (std::size_t k = 1; k < s.tick_count(); ++k) {
    const Setpoint sp = s.tick(k, &prev);
    ASSERT_LT((sp.euler - prev.euler).norm(), 0.1) << k;
    ASSERT_GE(sp.q.dot(prev.q), 0.0) << k;
    prev = sp;
  }
  EXPECT_NEAR(prev.euler[0], 9 * 2.0 * kPi / 3.0 * 0.999, 1e-9);
  EXPECT_NEAR(prev.euler[1], 0.3, 1e-9);
}

TEST(SamplerJoints, pure_pan_tilt_path_gives_the_pan_and_tilt_angles_with_no_residual) {
  const std::vector<double> pans{0.0, 0.8, 2.0, 3.5, 5.0}, tilts{0.0, 0.4, -0.3, 0.9, 0.2};
  std::vector<Eigen::Quaterniond> q;
  for (std::size_t i = 0; i < pans.size(); ++i) q.push_back(pan_tilt(pans[i], tilts[i]));
  // slerp between pure pan-tilt orientations is not pure pan-tilt; a path with fixed tilt is.
  const Trajectory tr = timed(Method::bezier, q);
  const Sampler s(tr, SamplerOptions{100.0, kZYX, pan_tilt_mount(-1.0, 0.25)});
  Setpoint prev;
  for (std::size_t k = 0; k < s.tick_count(); ++k) {
    const Setpoint sp = s.tick(k, k == 0 ? nullptr : &prev);
    ASSERT_EQ(sp.joint_count, 2);
    // joint = sign * angle + offset; pan is continuous past pi (multi-turn).
    if (k > 0) {
      ASSERT_LT(std::abs(sp.joint_pos[0] - prev.joint_pos[0]), 0.2) << k;
    }
    const double t = sp.t;
    if (std::abs(t - std::round(t)) < 1e-12) {
      const auto i = static_cast<std::size_t>(std::round(t));
      EXPECT_NEAR(sp.joint_pos[0], pans[i], 1e-12) << i;
      EXPECT_NEAR(sp.joint_pos[1], -tilts[i] + 0.25, 1e-12) << i;
    }
    prev = sp;
  }
  // The constant-tilt path (two waypoints at equal tilt, pan only) leaves no residual.
  const Trajectory flat = timed(Method::slerp, {pan_tilt(0.0, 0.5), pan_tilt(0.0, -0.2)});
  const Sampler fs(flat, SamplerOptions{100.0, kZYX, pan_tilt_mount()});
  EXPECT_LT(survey(fs).max_residual, 1e-12);
}

TEST(SamplerJoints, two_axis_mount_reports_the_dropped_rotation) {
  // A pure roll about x cannot be followed by pan (z) and tilt (y).
  const Trajectory tr = timed(Method::slerp, {Eigen::Quaterniond::Identity(), from_rotvec(Eigen::Vector3d(0.3, 0, 0))});
  const Sampler s(tr, SamplerOptions{100.0, kZYX, pan_tilt_mount()});
  const SampleSurvey r = survey(s);
  EXPECT_NEAR(r.max_residual, 0.3, 1e-12);
  EXPECT_NEAR(r.t_max_residual, 1.0, 1e-12);
}

TEST(SamplerJoints, three_axis_joints_rebuild_the_orientation_and_rates_match_finite_differences) {
  Mount m;
  m.joints.push_back({"a", Axis::Z, -100.0, 100.0, 0.0, 1.0, 0.1});
  m.joints.push_back({"b", Axis::X, -100.0, 100.0, 0.0, -1.0, 0.0});
  m.joints.push_back({"c", Axis::Y, -100.0, 100.0, 0.0, 1.0, -0.2});
  const EulerConvention zxy{{Axis::Z, Axis::X, Axis::Y}, AxesFrame::Rotating};
  const auto q = test::reference_waypoints(0);
  const Trajectory tr = timed(Method::bezier, q);
  const double rate = 2000.0;
  const Sampler s(tr, SamplerOptions{rate, kZYX, m});
  Setpoint prev, prev2;
  for (std::size_t k = 0; k < s.tick_count(); ++k) {
    const Setpoint sp = s.tick(k, k == 0 ? nullptr : &prev);
    const Eigen::Vector3d angles(sp.joint_pos[0] - 0.1, -sp.joint_pos[1], sp.joint_pos[2] + 0.2);
    ASSERT_LT(test::sign_free_distance(from_euler(angles, zxy), sp.q), 1e-12) << k;
    // Central difference over two ticks against the analytic rate at the middle tick, inside a
    // segment (alpha jumps at knots, which a difference across them would see).
    if (k >= 2 && !sp.gimbal_lock && !prev.gimbal_lock && tr.segment_at(sp.t) == tr.segment_at(prev2.t)) {
      for (int i = 0; i < 3; ++i) {
        const double fd = (sp.joint_pos[i] - prev2.joint_pos[i]) * rate / 2.0;
        ASSERT_NEAR(prev.joint_vel[i], fd, 1e-5 * (1.0 + std::abs(fd))) << k << " joint " << i;
      }
    }
    prev2 = prev;
    prev = sp;
  }
}

TEST(SamplerGimbalLock, path_through_lock_is_flagged_and_finite) {
  // ZYX Euler with the pitch (middle) angle passing exactly through +pi/2.
  const Trajectory tr = timed(Method::slerp, {pan_tilt(0.2, 1.2), pan_tilt(0.2, kPi / 2.0), pan_tilt(0.2, 1.2)});
  Mount m;
  m.joints.push_back({"pan", Axis::Z, -100.0, 100.0, 5.0, 1.0, 0.0});
  m.joints.push_back({"tilt", Axis::Y, -100.0, 100.0, 5.0, 1.0, 0.0});
  m.joints.push_back({"roll", Axis::X, -100.0, 100.0, 5.0, 1.0, 0.0});
  const Sampler s(tr, SamplerOptions{1000.0, kZYX, m});
  Setpoint prev;
  std::size_t flagged = 0;
  for (std::size_t k = 0; k < s.tick_count(); ++k) {
    const Setpoint sp = s.tick(k, k == 0 ? nullptr : &prev);
    ASSERT_TRUE(sp.euler.allFinite() && sp.omega.allFinite()) << k;
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(std::isfinite(sp.joint_pos[i]) && std::isfinite(sp.joint_vel[i])) << k;
      if (sp.gimbal_lock) {
        ASSERT_LE(std::abs(sp.joint_vel[i]), 5.0) << k;
      }
    }
    flagged += sp.gimbal_lock ? 1 : 0;
    prev = sp;
  }
  EXPECT_GT(flagged, 0u);
  const SampleSurvey r = survey(s);
  EXPECT_EQ(r.gimbal_lock_ticks, flagged);
  EXPECT_NEAR(r.first_gimbal_lock_t, 1.0 - kGimbalLockMargin / 0.37, 2e-3);
  EXPECT_LT(r.euler_singularity, 1e-6);
}

TEST(SamplerJoints, plan_leaving_a_joint_limit_is_refused_naming_joint_time_and_value) {
  const Trajectory tr = timed(Method::slerp, {pan_tilt(0.0, 0.0), pan_tilt(0.0, 1.0)});
  Mount m = pan_tilt_mount();
  m.joints[1].max = 0.6;
  const Sampler s(tr, SamplerOptions{100.0, kZYX, m});
  try {
    validate_joints(s);
    FAIL() << "no error";
  } catch (const PlanError& e) {
    EXPECT_THAT(e.what(), HasSubstr("joint 'tilt'"));
    EXPECT_THAT(e.what(), HasSubstr("position 1 rad at t = 1 s is above max 0.6"));
  }
  m.joints[1].max = 1.5;
  m.joints[1].max_velocity = 0.5;  // the slerp turns at 1 rad/s
  const Sampler v(tr, SamplerOptions{100.0, kZYX, m});
  EXPECT_THROW(validate_joints(v), PlanError);
  m.joints[1].max_velocity = 1.5;
  const Sampler ok(tr, SamplerOptions{100.0, kZYX, m});
  EXPECT_NO_THROW(validate_joints(ok));
}

TEST(SamplerJoints, first_setpoint_is_shifted_by_whole_turns_into_the_limits) {
  Mount m = pan_tilt_mount();
  m.joints[0].min = 0.0;
  m.joints[0].max = 2.0 * kPi;
  const Trajectory tr = timed(Method::slerp, {pan_tilt(-0.5, 0.0), pan_tilt(-0.4, 0.0)});
  const Sampler s(tr, SamplerOptions{100.0, kZYX, m});
  EXPECT_NEAR(s.tick(0, nullptr).joint_pos[0], 2.0 * kPi - 0.5, 1e-12);
}

TEST(SamplerJoints, mount_with_repeated_axis_is_refused) {
  Mount m = pan_tilt_mount();
  m.joints[1].axis = Axis::Z;
  const Trajectory tr = timed(Method::slerp, {pan_tilt(0.0, 0.0), pan_tilt(0.1, 0.0)});
  EXPECT_THROW(Sampler(tr, SamplerOptions{100.0, kZYX, m}), std::invalid_argument);
}

}  // namespace
}  // namespace rotrax
