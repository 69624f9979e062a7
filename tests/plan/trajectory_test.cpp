// Trajectory: analytic omega/alpha against finite differences, continuity at waypoints, signs,
// holds, tiny segments, unequal durations, end rules.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "reference_data.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/math/slerp.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

using test::reference_waypoints;
using test::sign_free_distance;

std::vector<double> unit_times(std::size_t n) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i);
  return t;
}

// Random but fixed durations in [0.3, 2.5] s (seed 7).
std::vector<double> uneven_times(std::size_t n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(0.3, 2.5);
  std::vector<double> t(n);
  for (std::size_t i = 1; i < n; ++i) t[i] = t[i - 1] + d(rng);
  return t;
}

// omega = 2 dq/dt q^* by a central difference of the orientation (step h [s]).
Eigen::Vector3d fd_omega(const Trajectory& tr, double t, double h) {
  const Eigen::Quaterniond a = tr.orientation(t - h), b = tr.orientation(t + h), q = tr.orientation(t);
  Eigen::Quaterniond bb = b;
  if (a.dot(b) < 0.0) bb.coeffs() = -b.coeffs();
  Eigen::Quaterniond qq = q;
  if (a.dot(q) < 0.0) qq.coeffs() = -q.coeffs();
  const Eigen::Quaterniond dq((bb.coeffs() - a.coeffs()) / (2.0 * h));
  return 2.0 * (dq * qq.conjugate()).vec();
}

class TrajectoryDerivatives : public ::testing::TestWithParam<std::tuple<int, Method, bool>> {};

TEST_P(TrajectoryDerivatives, omega_and_alpha_match_finite_differences) {
  const auto [seq, method, uneven] = GetParam();
  const auto q = reference_waypoints(seq);
  const Trajectory tr(method, q, uneven ? uneven_times(q.size()) : unit_times(q.size()));
  const double h = 1e-5;
  double worst_w = 0.0, worst_a = 0.0, scale_w = 0.0, scale_a = 0.0;
  for (std::size_t n = 0; n < tr.segment_count(); ++n) {
    const double t0 = tr.knot_times()[n], t1 = tr.knot_times()[n + 1];
    for (int k = 1; k < 16; ++k) {
      const double t = t0 + (t1 - t0) * k / 16.0;
      const State s = tr.at(t);
      worst_w = std::max(worst_w, (s.omega - fd_omega(tr, t, h)).norm());
      const Eigen::Vector3d fd_alpha = (tr.at(t + h).omega - tr.at(t - h).omega) / (2.0 * h);
      worst_a = std::max(worst_a, (s.alpha - fd_alpha).norm());
      scale_w = std::max(scale_w, s.omega.norm());
      scale_a = std::max(scale_a, s.alpha.norm());
      EXPECT_LT(sign_free_distance(s.q, tr.orientation(t)), 1e-14);
      // Body frame: R^T times the world-frame vectors.
      const State b = tr.at(t, Frame::body);
      const Eigen::Matrix3d rt = s.q.toRotationMatrix().transpose();
      EXPECT_LT((b.omega - rt * s.omega).norm(), 1e-12 * (1.0 + scale_w));
      EXPECT_LT((b.alpha - rt * s.alpha).norm(), 1e-12 * (1.0 + scale_a));
    }
  }
  // Central differences: error ~ h^2 |third derivative| ~ 1e-10 here.
  EXPECT_LT(worst_w, 1e-7 * (1.0 + scale_w));
  EXPECT_LT(worst_a, 1e-6 * (1.0 + scale_a));
  if (method == Method::bezier) {
    EXPECT_GT(scale_a, 0.1);
  }
}

INSTANTIATE_TEST_SUITE_P(ReferenceSequences, TrajectoryDerivatives,
                         ::testing::Combine(::testing::Values(0, 1, 2),
                                            ::testing::Values(Method::bezier, Method::slerp), ::testing::Bool()));

// Largest relative jump of omega at interior knots: left limit (end of the incoming segment)
// against the value at the knot (start of the outgoing one).
double omega_jump(const Trajectory& tr) {
  double worst = 0.0;
  for (std::size_t n = 1; n < tr.segment_count(); ++n) {
    const double t = tr.knot_times()[n];
    const Eigen::Vector3d left = tr.at(std::nextafter(t, 0.0)).omega;
    const Eigen::Vector3d right = tr.at(t).omega;
    worst = std::max(worst, (left - right).norm() / std::max(1e-300, right.norm()));
  }
  return worst;
}

TEST(TrajectoryContinuity, bezier_angular_velocity_is_continuous_at_waypoints) {
  for (int seq = 0; seq < 3; ++seq) {
    const auto q = reference_waypoints(seq);
    EXPECT_LT(omega_jump(Trajectory(Method::bezier, q, unit_times(q.size()))), 1e-9) << seq;
  }
}

TEST(TrajectoryContinuity, bezier_angular_velocity_is_continuous_with_unequal_durations) {
  for (int seq = 0; seq < 3; ++seq) {
    const auto q = reference_waypoints(seq);
    EXPECT_LT(omega_jump(Trajectory(Method::bezier, q, uneven_times(q.size()))), 1e-9) << seq;
  }
}

TEST(TrajectoryContinuity, slerp_angular_velocity_jumps_at_waypoints) {
  for (int seq = 0; seq < 3; ++seq) {
    const auto q = reference_waypoints(seq);
    EXPECT_GT(omega_jump(Trajectory(Method::slerp, q, unit_times(q.size()))), 0.1) << seq;
  }
}

TEST(TrajectoryContinuity, orientation_is_continuous_and_sign_continuous_at_waypoints) {
  for (Method m : {Method::bezier, Method::slerp}) {
    const auto q = reference_waypoints(1);
    const Trajectory tr(m, q, uneven_times(q.size()));
    for (std::size_t n = 1; n < tr.segment_count(); ++n) {
      const double t = tr.knot_times()[n];
      const Eigen::Quaterniond left = tr.at(std::nextafter(t, 0.0)).q, right = tr.at(t).q;
      EXPECT_LT((left.coeffs() - right.coeffs()).norm(), 1e-12);
      EXPECT_LT(sign_free_distance(right, q[n]), 1e-15);
    }
  }
}

TEST(TrajectoryEnds, rest_ends_start_and_stop_at_rest) {
  for (int seq = 0; seq < 3; ++seq) {
    for (bool uneven : {false, true}) {
      const auto q = reference_waypoints(seq);
      const auto t = uneven ? uneven_times(q.size()) : unit_times(q.size());
      const Trajectory tr(Method::bezier, q, t, Ends::rest);
      EXPECT_LT(tr.at(0.0).omega.norm(), 1e-15) << seq;
      EXPECT_LT(tr.at(tr.duration()).omega.norm(), 1e-15) << seq;
      // Velocity builds up from rest: a little after the start it is small but not zero.
      EXPECT_GT(tr.at(1e-3).omega.norm(), 0.0) << seq;
      EXPECT_LT(omega_jump(tr), 1e-9) << seq;
    }
  }
}

TEST(TrajectoryEnds, rest_ends_change_only_the_end_control_points) {
  const auto q = reference_waypoints(1);
  const auto t = uneven_times(q.size());
  const Trajectory lecture(Method::bezier, q, t), rest(Method::bezier, q, t, Ends::rest);
  EXPECT_EQ(lecture.ends(), Ends::lecture);
  EXPECT_EQ(rest.ends(), Ends::rest);
  const std::size_t last = rest.segment_count() - 1;
  EXPECT_EQ(rest.control_a(0).coeffs(), rest.waypoints()[0].coeffs());
  EXPECT_EQ(rest.control_b(last).coeffs(), rest.waypoints()[last + 1].coeffs());
  EXPECT_GT(angular_distance(lecture.control_a(0), rest.control_a(0)), 1e-3);
  for (std::size_t n = 0; n <= last; ++n) {
    if (n > 0) {
      EXPECT_EQ(lecture.control_a(n).coeffs(), rest.control_a(n).coeffs()) << n;
    }
    if (n < last) {
      EXPECT_EQ(lecture.control_b(n).coeffs(), rest.control_b(n).coeffs()) << n;
    }
  }
}

TEST(TrajectoryEnds, rest_ends_omega_and_alpha_match_finite_differences) {
  const auto q = reference_waypoints(2);
  const Trajectory tr(Method::bezier, q, uneven_times(q.size()), Ends::rest);
  const double h = 1e-5;
  double worst_w = 0.0, worst_a = 0.0, scale_w = 0.0, scale_a = 0.0;
  for (double t = 1e-3; t < tr.duration(); t += 0.037) {
    const State s = tr.at(t);
    worst_w = std::max(worst_w, (s.omega - fd_omega(tr, t, h)).norm());
    worst_a = std::max(worst_a, (s.alpha - (tr.at(t + h).omega - tr.at(t - h).omega) / (2.0 * h)).norm());
    scale_w = std::max(scale_w, s.omega.norm());
    scale_a = std::max(scale_a, s.alpha.norm());
  }
  EXPECT_LT(worst_w, 1e-7 * (1.0 + scale_w));
  EXPECT_LT(worst_a, 1e-6 * (1.0 + scale_a));
}

TEST(TrajectoryEnds, two_waypoints_with_rest_ends_follow_the_arc_with_smoothstep_timing) {
  const Eigen::Quaterniond a = from_rotvec(Eigen::Vector3d(0.1, 0.2, 0.3));
  const Eigen::Quaterniond b = from_rotvec(Eigen::Vector3d(-0.5, 0.4, 1.0));
  const Trajectory tr(Method::bezier, {a, b}, {0.0, 2.0}, Ends::rest);
  const double theta = angular_distance(a, b);
  for (double t = 0.0; t <= 2.0; t += 0.1) {
    // De Casteljau of q0, q0, q1, q1 stays on the arc at the Bezier weight of (0, 0, 1, 1).
    const double u = t / 2.0, s = u * u * (3.0 - 2.0 * u);
    EXPECT_LT(sign_free_distance(tr.at(t).q, slerp(a, b, s)), 1e-14) << t;
    // |omega| = theta ds/dt = theta 6 u (1 - u) / 2 s.
    EXPECT_NEAR(tr.at(t).omega.norm(), theta * 3.0 * u * (1.0 - u), 1e-13) << t;
  }
}

TEST(TrajectoryWaypoints, waypoint_signs_do_not_change_the_curve) {
  const auto q = reference_waypoints(0);
  auto flipped = q;
  for (std::size_t i = 0; i < flipped.size(); i += 2) flipped[i].coeffs() = -flipped[i].coeffs();
  for (Method m : {Method::bezier, Method::slerp}) {
    const Trajectory a(m, q, unit_times(q.size())), b(m, flipped, unit_times(q.size()));
    for (double t = 0.0; t <= a.duration(); t += 0.05) {
      const State sa = a.at(t), sb = b.at(t);
      EXPECT_LT(sign_free_distance(sa.q, sb.q), 1e-15) << t;
      EXPECT_LT((sa.omega - sb.omega).norm(), 1e-13) << t;
      EXPECT_LT((sa.alpha - sb.alpha).norm(), 1e-12) << t;
    }
  }
}

TEST(TrajectoryWaypoints, repeated_waypoint_holds_the_orientation) {
  auto q = reference_waypoints(0);
  q.insert(q.begin() + 3, q[3]);  // waypoints 3 and 4 equal: segment 3 is a hold
  const Trajectory tr(Method::bezier, q, unit_times(q.size()));
  for (double u = 0.0; u < 1.0; u += 0.125) {
    const State s = tr.at(3.0 + u);
    EXPECT_LT(sign_free_distance(s.q, q[3]), 1e-15) << u;
    EXPECT_LT(s.omega.norm(), 1e-15) << u;
    EXPECT_LT(s.alpha.norm(), 1e-15) << u;
  }
  // Velocity stays continuous into and out of the hold (zero at both of its ends).
  EXPECT_LT(tr.at(std::nextafter(3.0, 0.0)).omega.norm(), 1e-12);
  EXPECT_LT(tr.at(4.0).omega.norm(), 1e-12);
  for (double t = 0.0; t <= tr.duration(); t += 0.01) {
    const State s = tr.at(t);
    EXPECT_TRUE(s.omega.allFinite() && s.alpha.allFinite() && s.q.coeffs().allFinite()) << t;
  }
}

TEST(TrajectoryWaypoints, tiny_segments_are_smooth_and_finite) {
  // Three waypoints 1e-9 rad apart about varying axes, then a normal step.
  const Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond q1 = from_rotvec(Eigen::Vector3d(1e-9, 0.0, 0.0));
  const Eigen::Quaterniond q2 = q1 * from_rotvec(Eigen::Vector3d(0.0, 1e-9, 0.0));
  const Eigen::Quaterniond q3 = q2 * from_rotvec(Eigen::Vector3d(0.0, 0.0, 1e-9));
  const std::vector<Eigen::Quaterniond> q{q0, q1, q2, q3};
  const Trajectory tr(Method::bezier, q, unit_times(4));
  for (double t = 0.0; t <= 3.0; t += 0.01) {
    const State s = tr.at(t);
    ASSERT_TRUE(s.omega.allFinite() && s.alpha.allFinite() && s.q.coeffs().allFinite()) << t;
    EXPECT_NEAR(s.q.norm(), 1.0, 1e-15);
    EXPECT_LT(s.omega.norm(), 1e-8);
    EXPECT_LT(s.alpha.norm(), 1e-7);
  }
  // At this scale the curve is the Euclidean cubic: omega from the difference of orientations.
  for (double t : {0.25, 1.5, 2.75}) {
    const Eigen::Vector3d w = tr.at(t).omega;
    const double h = 1e-3;
    const Eigen::Vector3d fd = to_rotvec(tr.orientation(t + h) * tr.orientation(t - h).conjugate()) / (2.0 * h);
    EXPECT_LT((w - fd).norm(), 1e-6 * w.norm() + 1e-20) << t;
  }
  for (std::size_t i = 0; i < 4; ++i) EXPECT_LT(angular_distance(tr.at(static_cast<double>(i)).q, q[i]), 1e-15);
}

TEST(TrajectoryWaypoints, small_segments_around_the_series_switch_match_finite_differences) {
  // Relative rotations of the De Casteljau slerps around 1e-4 rad, where the jet slerp changes
  // from the closed form to its series: omega and alpha stay consistent with the orientation.
  for (double step : {3e-5, 8e-5, 1e-4, 1.3e-4, 3e-4}) {
    std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity()};
    const Eigen::Vector3d axes[4] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}};
    for (const auto& ax : axes) q.push_back(q.back() * from_rotvec(step * ax.normalized()));
    const Trajectory tr(Method::bezier, q, unit_times(q.size()));
    double worst_w = 0.0, worst_a = 0.0, scale_w = 0.0, scale_a = 0.0;
    for (double t = 0.05; t < tr.duration(); t += 0.1) {
      const State s = tr.at(t);
      const double h = 1e-3;
      const Eigen::Vector3d fd = to_rotvec(tr.orientation(t + h) * tr.orientation(t - h).conjugate()) / (2.0 * h);
      worst_w = std::max(worst_w, (s.omega - fd).norm());
      worst_a = std::max(worst_a, (s.alpha - (tr.at(t + h).omega - tr.at(t - h).omega) / (2.0 * h)).norm());
      scale_w = std::max(scale_w, s.omega.norm());
      scale_a = std::max(scale_a, s.alpha.norm());
    }
    EXPECT_LT(worst_w, 1e-5 * scale_w) << step;
    EXPECT_LT(worst_a, 1e-4 * scale_a) << step;
  }
}

TEST(TrajectoryTime, times_clamp_to_the_ends_and_shift_to_zero) {
  const auto q = reference_waypoints(0);
  auto t = unit_times(q.size());
  for (double& x : t) x += 5.0;  // starts at 5 s: the trajectory starts at 0
  const Trajectory tr(Method::bezier, q, t);
  EXPECT_EQ(tr.knot_times().front(), 0.0);
  EXPECT_EQ(tr.duration(), 7.0);
  EXPECT_LT(sign_free_distance(tr.at(-1.0).q, q.front()), 1e-15);
  EXPECT_LT(sign_free_distance(tr.at(100.0).q, q.back()), 1e-15);
  EXPECT_EQ(tr.at(100.0).omega.norm(), 0.0);
  EXPECT_LT(sign_free_distance(tr.at(std::nan("")).q, q.front()), 1e-15);
  EXPECT_EQ(tr.segment_at(0.0), 0u);
  EXPECT_EQ(tr.segment_at(1.0), 1u);
  EXPECT_EQ(tr.segment_at(7.0), 6u);
}

TEST(TrajectoryWaypoints, two_waypoints_give_the_slerp_path) {
  const Eigen::Quaterniond a = from_rotvec(Eigen::Vector3d(0.1, 0.2, 0.3));
  const Eigen::Quaterniond b = from_rotvec(Eigen::Vector3d(-0.5, 0.4, 1.0));
  const Trajectory bz(Method::bezier, {a, b}, {0.0, 2.0}), sl(Method::slerp, {a, b}, {0.0, 2.0});
  for (double t = 0.0; t <= 2.0; t += 0.1) {
    EXPECT_LT(sign_free_distance(bz.at(t).q, sl.at(t).q), 1e-14) << t;
    EXPECT_LT((bz.at(t).omega - sl.at(t).omega).norm(), 1e-13) << t;
  }
}

TEST(TrajectoryTime, inconsistent_inputs_are_refused) {
  const Eigen::Quaterniond a = Eigen::Quaterniond::Identity(), b = from_rotvec(Eigen::Vector3d(0.1, 0, 0));
  EXPECT_THROW(Trajectory(Method::bezier, {a}, {0.0}), std::invalid_argument);
  EXPECT_THROW(Trajectory(Method::bezier, {a, b}, {0.0}), std::invalid_argument);
  EXPECT_THROW(Trajectory(Method::bezier, {a, b}, {1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(Trajectory(Method::slerp, {a, b}, {0.0, std::nan("")}), std::invalid_argument);
}

// scale_times keeps every segment at least k times as long, whatever the rounding of k t: short
// segments late in a long plan (t / h up to 1e12), c2 and bezier, k from just above 1.
TEST(TrajectoryScale, every_segment_is_at_least_k_times_as_long_after_scaling) {
  std::mt19937_64 gen(20261217);  // a fixed seed: 40 plans
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * u01(gen); };
  for (const Method method : {Method::c2, Method::bezier}) {
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<Eigen::Quaterniond> q;
      std::vector<double> t;
      double time = uniform(1e3, 1e5);
      Eigen::Quaterniond at = Eigen::Quaterniond::Identity();
      for (int n = 0; n < 12; ++n) {
        q.push_back(at);
        t.push_back(time);
        const double h = std::pow(10.0, uniform(-7.0, 0.0));
        at = at * Eigen::Quaterniond(Eigen::AngleAxisd(
                      0.01 * h, Eigen::Vector3d(uniform(-1.0, 1.0), uniform(-1.0, 1.0), 1.0).normalized()));
        time += h;
      }
      Trajectory tr(method, q, t);
      const std::vector<double> before = tr.knot_times();
      const double k = 1.0 + std::pow(10.0, uniform(-12.0, -1.0));
      tr.scale_times(k);
      const std::vector<double>& after = tr.knot_times();
      for (std::size_t n = 0; n + 1 < after.size(); ++n) {
        ASSERT_GE(after[n + 1] - after[n], k * (before[n + 1] - before[n])) << "segment " << n << " k " << k;
        // and no longer than that by more than a few ulps of the times (their spacing there)
        ASSERT_LE(after[n + 1] - after[n], k * (before[n + 1] - before[n]) * (1.0 + 1e-9) +
                                               8.0 * std::numeric_limits<double>::epsilon() * after[n + 1])
            << "segment " << n;
      }
    }
  }
}

}  // namespace
}  // namespace rotrax