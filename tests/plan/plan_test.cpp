// plan(): validation messages and timing under limits.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "reference_data.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

using ::testing::HasSubstr;

constexpr double kTol = 1.0 + 1e-9;  // issue 12: the strict bound (was a 1 % allowance)

PlanRequest request(const std::vector<Eigen::Quaterniond>& q, bool timed) {
  PlanRequest r;
  for (std::size_t i = 0; i < q.size(); ++i) {
    Waypoint w;
    w.q = q[i];
    if (timed) w.t = static_cast<double>(i);
    w.origin = "job.yaml:" + std::to_string(10 + i) + ":7";
    r.waypoints.push_back(w);
  }
  return r;
}

std::string plan_error(const PlanRequest& r) {
  try {
    (void)plan(r);
  } catch (const PlanError& e) {
    return e.what();
  }
  return "no error";
}

// Peaks of |omega| and |alpha| over a dense grid (1e4 samples per segment).
std::pair<double, double> dense_peaks(const Trajectory& tr) {
  double w = 0.0, a = 0.0;
  const std::size_t n = 10000 * tr.segment_count();
  for (std::size_t k = 0; k <= n; ++k) {
    const State s = tr.at(tr.duration() * static_cast<double>(k) / static_cast<double>(n));
    w = std::max(w, s.omega.norm());
    a = std::max(a, s.alpha.norm());
  }
  return {w, a};
}

TEST(PlanValidation, fewer_than_two_waypoints_are_refused) {
  EXPECT_THAT(plan_error(request({Eigen::Quaterniond::Identity()}, true)), HasSubstr("at least 2 waypoints"));
}

TEST(PlanValidation, zero_and_nan_quaternions_are_refused_naming_the_waypoint) {
  auto r = request(test::reference_waypoints(0), true);
  r.waypoints[2].q = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_THAT(plan_error(r), HasSubstr("job.yaml:12:7: waypoint 2"));
  r.waypoints[2].q = Eigen::Quaterniond(std::nan(""), 0, 0, 0);
  EXPECT_THAT(plan_error(r), HasSubstr("non-zero quaternion"));
}

TEST(PlanValidation, times_must_increase_strictly) {
  auto r = request(test::reference_waypoints(0), true);
  r.waypoints[3].t = 2.0;
  EXPECT_THAT(plan_error(r), HasSubstr("job.yaml:13:7: waypoint 3: times must be strictly increasing"));
}

TEST(PlanValidation, mixed_times_are_refused) {
  auto r = request(test::reference_waypoints(0), true);
  r.waypoints[3].t.reset();
  EXPECT_THAT(plan_error(r), HasSubstr("either every waypoint has a time or none"));
}

TEST(PlanValidation, consecutive_waypoints_180_degrees_apart_are_refused) {
  const Eigen::Quaterniond a = from_rotvec(Eigen::Vector3d(0.2, 0.1, 0.0));
  const Eigen::Quaterniond b = a * from_rotvec(Eigen::Vector3d(0.0, 0.0, std::numbers::pi));
  const auto msg = plan_error(request({Eigen::Quaterniond::Identity(), a, b}, true));
  EXPECT_THAT(msg, HasSubstr("job.yaml:12:7: waypoints 1 and 2 are 180 degrees apart"));
  EXPECT_THAT(msg, HasSubstr("ambiguous"));
  // Just short of 180 degrees is a valid (if fast) path.
  const Eigen::Quaterniond c = a * from_rotvec(Eigen::Vector3d(0.0, 0.0, std::numbers::pi - 1e-6));
  EXPECT_NO_THROW((void)plan(request({Eigen::Quaterniond::Identity(), a, c}, true)));
}

TEST(PlanValidation, no_times_and_no_limits_is_refused) {
  EXPECT_THAT(plan_error(request(test::reference_waypoints(0), false)), HasSubstr("no limits to derive them"));
}

TEST(PlanTiming, derived_durations_respect_the_limits) {
  for (Method m : {Method::bezier, Method::slerp}) {
    for (int seq = 0; seq < 3; ++seq) {
      auto r = request(test::reference_waypoints(seq), false);
      r.method = m;
      r.limits.max_angular_velocity = 2.0;
      r.limits.max_angular_acceleration = 8.0;
      const Trajectory tr = plan(r);
      const auto [w, a] = dense_peaks(tr);
      // The planner certifies its peaks: every limit holds at every instant to limit * (1 + 1e-9).
      EXPECT_LT(w, 2.0 * kTol) << seq;
      EXPECT_GT(w, 2.0 * 0.5) << seq;  // not needlessly slow
      if (m == Method::bezier) {
        EXPECT_LT(a, 8.0 * kTol) << seq;
      }
    }
  }
}

TEST(PlanTiming, derived_durations_with_rest_ends_respect_the_limits_and_rest_at_the_ends) {
  for (int seq = 0; seq < 3; ++seq) {
    auto r = request(test::reference_waypoints(seq), false);
    r.ends = Ends::rest;
    r.limits.max_angular_velocity = 2.0;
    r.limits.max_angular_acceleration = 8.0;
    const Trajectory tr = plan(r);
    EXPECT_EQ(tr.ends(), Ends::rest);
    const auto [w, a] = dense_peaks(tr);
    EXPECT_LT(w, 2.0 * kTol) << seq;
    EXPECT_GT(w, 2.0 * 0.5) << seq;
    EXPECT_LT(a, 8.0 * kTol) << seq;
    EXPECT_LT(tr.at(0.0).omega.norm(), 1e-15) << seq;
    EXPECT_LT(tr.at(tr.duration()).omega.norm(), 1e-15) << seq;
  }
}

TEST(PlanTiming, stretch_keeps_rest_ends) {
  auto r = request(test::reference_waypoints(1), true);
  r.ends = Ends::rest;
  r.limits.max_angular_velocity = 1.0;
  r.limits.max_angular_acceleration = 3.0;
  r.limits.enforce = Limits::Enforce::stretch;
  const Trajectory tr = plan(r);
  EXPECT_EQ(tr.ends(), Ends::rest);
  const auto [w, a] = dense_peaks(tr);
  EXPECT_LT(w, 1.0 * kTol);
  EXPECT_LT(a, 3.0 * kTol);
  EXPECT_LT(tr.at(0.0).omega.norm(), 1e-15);
  EXPECT_LT(tr.at(tr.duration()).omega.norm(), 1e-15);
}

TEST(PlanTiming, given_times_that_break_a_limit_name_the_segment_and_peak) {
  auto r = request(test::reference_waypoints(1), true);
  r.limits.max_angular_velocity = 1.0;
  const auto msg = plan_error(r);
  EXPECT_THAT(msg, HasSubstr("segment "));
  EXPECT_THAT(msg, HasSubstr("peak angular velocity"));
  EXPECT_THAT(msg, HasSubstr("limits.enforce: stretch"));
}

TEST(PlanTiming, stretch_slows_given_times_until_the_limits_hold) {
  auto r = request(test::reference_waypoints(1), true);
  r.limits.max_angular_velocity = 1.0;
  r.limits.max_angular_acceleration = 3.0;
  r.limits.enforce = Limits::Enforce::stretch;
  const Trajectory tr = plan(r);
  EXPECT_GT(tr.duration(), 7.0);
  const auto [w, a] = dense_peaks(tr);
  EXPECT_LT(w, 1.0 * kTol);
  EXPECT_LT(a, 3.0 * kTol);
}

TEST(PlanTiming, given_times_within_the_limits_are_kept) {
  auto r = request(test::reference_waypoints(0), true);
  r.limits.max_angular_velocity = 100.0;
  const Trajectory tr = plan(r);
  for (std::size_t i = 0; i < tr.knot_times().size(); ++i) EXPECT_EQ(tr.knot_times()[i], static_cast<double>(i));
}

TEST(PlanTiming, point_to_point_slerp_rests_at_every_waypoint_with_exact_trapezoid_peaks) {
  const auto q = test::reference_waypoints(1);
  auto r = request(q, false);
  r.method = Method::slerp;
  r.limits.max_angular_velocity = 2.0;
  r.limits.max_angular_acceleration = 8.0;
  const Trajectory tr = plan(r);
  ASSERT_TRUE(tr.point_to_point());
  double expected = 0.0;
  for (std::size_t n = 0; n + 1 < q.size(); ++n) {
    const double theta = angular_distance(q[n], q[n + 1]);
    expected += theta >= 0.5 ? theta / 2.0 + 0.25 : 2.0 * std::sqrt(theta / 8.0);  // w^2/a = 0.5 rad
    EXPECT_LT(tr.at(tr.knot_times()[n]).omega.norm(), 1e-12) << n;                 // at rest at every waypoint
  }
  EXPECT_NEAR(tr.duration(), expected, 1e-9 * expected);
  const auto [w, a] = dense_peaks(tr);
  EXPECT_LT(w, 2.0 * kTol);
  EXPECT_LT(a, 8.0 * kTol);
  EXPECT_GT(a, 8.0 * (1.0 - 1e-9));  // the acceleration limit is used (time-optimal ramps)
  // The path is still the great arc between waypoints.
  const Trajectory plain(Method::slerp, tr.waypoints(), tr.knot_times());
  for (std::size_t n = 0; n + 1 < q.size(); ++n) {
    const double mid = 0.5 * (tr.knot_times()[n] + tr.knot_times()[n + 1]);
    EXPECT_LT(angular_distance(tr.orientation(mid), plain.orientation(mid)), 1e-12) << n;  // symmetric profile
  }
}

TEST(PlanTiming, point_to_point_slerp_given_times_too_short_name_the_segment) {
  auto r = request(test::reference_waypoints(1), true);
  r.method = Method::slerp;
  r.limits.max_angular_acceleration = 0.1;
  const auto msg = plan_error(r);
  EXPECT_THAT(msg, HasSubstr("segment "));
  EXPECT_THAT(msg, HasSubstr("certified peak angular acceleration"));
  r.limits.enforce = Limits::Enforce::stretch;
  const Trajectory tr = plan(r);
  const auto [w, a] = dense_peaks(tr);
  EXPECT_LT(a, 0.1 * kTol);
}

// A long point-to-point plan keeps every segment's least duration through the running sum of the
// times (rounding once refused segment 7920 of 10 000), with derived times and with given times
// far from 0 that are stretched.
TEST(PlanTiming, a_long_point_to_point_plan_keeps_every_segment_through_the_sum_of_times) {
  for (const bool given : {false, true}) {
    PlanRequest r;
    r.method = Method::slerp;
    r.limits.max_angular_velocity = 2.0;
    r.limits.max_angular_acceleration = 8.0;
    r.limits.enforce = Limits::Enforce::stretch;
    constexpr int kN = 10001;
    for (int i = 0; i < kN; ++i) {
      Waypoint w;
      w.q = from_rotvec(Eigen::Vector3d(0.0, 0.0, 0.013 * (i % 2)));
      if (given) w.t = 1000.0 + 2e-3 * i;  // far too short: stretched to the least
      r.waypoints.push_back(w);
    }
    Trajectory tr =
        Trajectory(Method::slerp, {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()}, {0.0, 1.0});
    ASSERT_NO_THROW(tr = plan(r)) << (given ? "given" : "derived");
    ASSERT_EQ(tr.segment_count(), static_cast<std::size_t>(kN - 1));
    const double least = 2.0 * std::sqrt(0.013 / 8.0);  // the triangle: 0.013 < w^2 / a
    for (std::size_t n = 0; n < tr.segment_count(); ++n) {
      ASSERT_GE(tr.knot_times()[n + 1] - tr.knot_times()[n], least) << n;
    }
  }
}

TEST(PlanTiming, hold_without_times_is_refused) {
  auto q = test::reference_waypoints(0);
  q.insert(q.begin() + 2, q[2]);
  auto r = request(q, false);
  r.limits.max_angular_velocity = 1.0;
  EXPECT_THAT(plan_error(r), HasSubstr("a hold"));
}

}  // namespace
}  // namespace rotrax
