// Planning with method c2: the jerk limit (derived and given times, stretch, the error naming the
// segment), its refusal for bezier and slerp, and the other limits as for bezier. Checked by dense
// sampling (every 1/400 of a segment) independent of the planner's own (sampled, refined) peaks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "reference_data.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

using ::testing::HasSubstr;

struct Peaks {
  double w = 0.0, a = 0.0, j = 0.0;
};

Peaks dense(const Trajectory& tr) {
  Peaks p;
  for (std::size_t n = 0; n < tr.segment_count(); ++n) {
    for (int k = 0; k <= 400; ++k) {
      const State s = tr.segment_state(n, k / 400.0);
      p.w = std::max(p.w, s.omega.norm());
      p.a = std::max(p.a, s.alpha.norm());
      p.j = std::max(p.j, s.jerk.norm());
    }
  }
  return p;
}

PlanRequest request(const std::vector<Eigen::Quaterniond>& q, bool timed) {
  PlanRequest r;
  r.method = Method::c2;
  r.ends = Ends::rest;
  for (std::size_t i = 0; i < q.size(); ++i) {
    Waypoint w;
    w.q = q[i];
    if (timed) w.t = 0.5 * static_cast<double>(i);
    r.waypoints.push_back(w);
  }
  return r;
}

TEST(C2Plan, derived_durations_respect_velocity_acceleration_and_jerk_limits) {
  for (int seq = 0; seq < 3; ++seq) {
    for (Ends e : {Ends::rest, Ends::natural, Ends::scipy}) {
      auto r = request(test::reference_waypoints(seq), false);
      r.ends = e;
      r.limits.max_angular_velocity = 2.0;
      r.limits.max_angular_acceleration = 8.0;
      r.limits.max_angular_jerk = 30.0;
      const Trajectory tr = plan(r);
      const Peaks p = dense(tr);
      // c2's peaks are sampled and refined, not certified yet (peaks.hpp): a dense check agrees.
      EXPECT_LT(p.w, 2.0 * (1.0 + 1e-6)) << seq;
      EXPECT_LT(p.a, 8.0 * (1.0 + 1e-6)) << seq;
      EXPECT_LT(p.j, 30.0 * (1.0 + 1e-6)) << seq;
      // Not needlessly slow (per-segment stretching, no time warping for c2 yet: one case is at 0.49).
      EXPECT_GT(std::max({p.w / 2.0, p.a / 8.0, p.j / 30.0}), 0.3) << seq;
    }
  }
}

// A long walk needs more stretching rounds than c2 does (each rebuilds the global spline): after
// two, the rest is the exact uniform scaling (plan.cpp, stretch()). The limits still hold at every
// dense sample, the binding one comes within a few percent somewhere, and given times are never
// made faster.
TEST(C2Plan, long_walks_finish_with_the_uniform_scaling_and_keep_the_limits) {
  std::mt19937 rng(12);
  std::normal_distribution<double> d(0.0, 0.15);
  std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity()};
  while (q.size() < 1000) q.push_back(q.back() * from_rotvec(Eigen::Vector3d(d(rng), d(rng), d(rng))));
  for (const bool timed : {false, true}) {
    auto r = request(q, timed);
    if (timed) {
      for (std::size_t i = 0; i < q.size(); ++i) r.waypoints[i].t = 0.05 * static_cast<double>(i);
    }
    r.limits.max_angular_velocity = 2.0;
    r.limits.max_angular_acceleration = 8.0;
    r.limits.enforce = Limits::Enforce::stretch;
    const Trajectory tr = plan(r);
    const Peaks p = dense(tr);
    EXPECT_LT(p.w, 2.0 * (1.0 + 1e-9)) << timed;
    EXPECT_LT(p.a, 8.0 * (1.0 + 1e-9)) << timed;
    EXPECT_GT(std::max(p.w / 2.0, p.a / 8.0), 0.95) << timed;
    if (timed) {
      for (std::size_t n = 0; n < tr.segment_count(); ++n) {
        EXPECT_GE(tr.knot_times()[n + 1] - tr.knot_times()[n], 0.05 * (1.0 - 1e-12)) << n;
      }
    }
    std::printf("c2 walk of 1000, %s: %.1f s, peaks %.4f rad/s %.4f rad/s^2\n", timed ? "given times" : "derived",
                tr.duration(), p.w, p.a);
  }
}

// Given times far too short (2 ms apart) are stretched as tightly as times 50 ms apart: the
// model's per-segment rounds (plan.cpp, C2Model) once compounded from such a start into very uneven
// durations, 32-164 % longer on these walks (the session-9 review), every limit still certified but
// the binding one far from reached. Both plans keep the limits at every dense sample.
TEST(C2Plan, given_times_far_too_short_are_stretched_as_tightly_as_moderately_short_ones) {
  for (const double step : {0.5, 0.7}) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity()};
    while (q.size() < 300) {
      const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      q.push_back(q.back() * from_rotvec(step * (1.0 + 0.5 * u(rng)) * axis));
    }
    double duration[2] = {0.0, 0.0};
    for (int k = 0; k < 2; ++k) {
      auto r = request(q, true);
      const double dt = k == 0 ? 0.002 : 0.05;
      for (std::size_t i = 0; i < q.size(); ++i) r.waypoints[i].t = dt * static_cast<double>(i);
      r.limits.max_angular_velocity = 2.0;
      r.limits.max_angular_acceleration = 8.0;
      r.limits.enforce = Limits::Enforce::stretch;
      const Trajectory tr = plan(r);
      const Peaks p = dense(tr);
      EXPECT_LT(p.w, 2.0 * (1.0 + 1e-9)) << step << " " << dt;
      EXPECT_LT(p.a, 8.0 * (1.0 + 1e-9)) << step << " " << dt;
      duration[k] = tr.duration();
    }
    // Measured 154.01 / 154.01 s (0.5 rad) and 189.63 / 189.63 s (0.7 rad); 217 and 504 s before the fix.
    EXPECT_LT(duration[0], 1.02 * duration[1]) << step;
    std::printf("c2 walk of 300, %.1f rad steps, given 2 ms / 50 ms apart: %.2f / %.2f s\n", step, duration[0],
                duration[1]);
  }
}

// Given times that keep the limits are kept under enforce: stretch, also when they are as tight as
// a derived plan's own (the planner skips the check at the given times only when a chord is
// certainly too fast for the velocity limit, plan.cpp chord_too_fast); times with one chord 1 %
// too fast are stretched.
TEST(C2Plan, given_times_within_the_limits_are_kept_under_stretch_and_a_chord_too_fast_is_stretched) {
  for (const double step : {0.15, 0.3}) {
    std::mt19937 rng(5);
    std::normal_distribution<double> d(0.0, step);
    std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity()};
    while (q.size() < 200) q.push_back(q.back() * from_rotvec(Eigen::Vector3d(d(rng), d(rng), d(rng))));
    auto r = request(q, false);
    r.limits.max_angular_velocity = 2.0;
    r.limits.max_angular_acceleration = 8.0;
    r.limits.enforce = Limits::Enforce::stretch;
    const std::vector<double> derived = plan(r).knot_times();
    for (std::size_t i = 0; i < q.size(); ++i) r.waypoints[i].t = derived[i];
    EXPECT_EQ(plan(r).knot_times(), derived) << step;
    // Segment 7 turns by theta in theta / 2.02 s: faster than 2 rad/s on average.
    const double theta = angular_distance(q[7], q[8]), slack = derived[8] - derived[7] - theta / 2.02;
    for (std::size_t i = 8; i < q.size(); ++i) r.waypoints[i].t = derived[i] - slack;
    const Trajectory tr = plan(r);
    EXPECT_GT(tr.knot_times()[8] - tr.knot_times()[7], theta / 2.0) << step;
    EXPECT_LT(dense(tr).w, 2.0 * (1.0 + 1e-9)) << step;
  }
}

TEST(C2Plan, given_times_over_the_jerk_limit_are_refused_naming_the_segment_or_stretched) {
  auto r = request(test::reference_waypoints(1), true);
  r.limits.max_angular_jerk = 5.0;
  try {
    (void)plan(r);
    FAIL() << "expected a PlanError";
  } catch (const PlanError& e) {
    EXPECT_THAT(e.what(), HasSubstr("segment "));
    EXPECT_THAT(e.what(), HasSubstr("exceeds limits.max_angular_jerk = 5 rad/s^3"));
  }
  r.limits.enforce = Limits::Enforce::stretch;
  const Trajectory tr = plan(r);
  EXPECT_LT(dense(tr).j, 5.0 * (1.0 + 1e-6));
  EXPECT_LT(tr.at(0.0).omega.norm(), 1e-12);
  EXPECT_LT(tr.at(tr.duration()).alpha.norm(), 1e-12);
}

TEST(C2Plan, the_jerk_limit_is_refused_for_methods_with_unbounded_jerk) {
  for (Method m : {Method::bezier, Method::slerp}) {
    auto r = request(test::reference_waypoints(0), true);
    r.method = m;
    r.ends = Ends::lecture;
    r.limits.max_angular_jerk = 10.0;
    EXPECT_THROW((void)plan(r), PlanError);
    try {
      (void)plan(r);
    } catch (const PlanError& e) {
      EXPECT_THAT(e.what(), HasSubstr("limits.max_angular_jerk needs method: c2"));
    }
  }
}

}  // namespace
}  // namespace rotrax
