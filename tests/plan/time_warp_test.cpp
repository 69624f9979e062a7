// Time warping (rotrax/plan/time_warp.hpp, issue 12 item 2): bezier plans under limits are warped
// inside segments. On one great circle the duration is within 2 % of the bang-bang lower bound
// and a limit is saturated most of the time; omega is continuous through the warp; stretching given
// times never runs faster than given; the certified peaks of a warped segment cover its curve.
// Seeded (ROTRAX_TEST_SEED); the number of random cases from ROTRAX_TEST_COUNT.
#include <cmath>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/peaks.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {
namespace {

constexpr double kW = 2.0, kA = 8.0;

PlanRequest request(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>* t) {
  PlanRequest r;
  for (std::size_t i = 0; i < q.size(); ++i) {
    Waypoint w;
    w.q = q[i];
    if (t) w.t = (*t)[i];
    r.waypoints.push_back(w);
  }
  r.method = Method::bezier;
  r.ends = Ends::rest;
  r.limits.max_angular_velocity = kW;
  r.limits.max_angular_acceleration = kA;
  r.limits.enforce = Limits::Enforce::stretch;
  return r;
}

std::vector<Eigen::Quaterniond> walk(test::Random& rnd, std::size_t n, double step) {
  std::vector<Eigen::Quaterniond> q{rnd.rotation()};
  while (q.size() < n) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1)).normalized();
    q.push_back(q.back() * from_rotvec(axis * rnd.uniform(0.3, 1.0) * step));
  }
  return q;
}

// The rest-to-rest bang-bang time over the total geodesic length (a lower bound, DESIGN.md).
double lower_bound(const std::vector<Eigen::Quaterniond>& q) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < q.size(); ++i) length += angular_distance(q[i], q[i + 1]);
  return length >= kW * kW / kA ? length / kW + kW / kA : 2.0 * std::sqrt(length / kA);
}

TEST(TimeWarp, one_great_circle_is_within_2_percent_of_the_lower_bound_and_saturates) {
  test::Random rnd;
  const Eigen::Vector3d axis = rnd.rotation() * Eigen::Vector3d::UnitX();
  const Eigen::Quaterniond start = rnd.rotation();
  std::vector<Eigen::Quaterniond> q;
  double angle = 0.0;
  for (int i = 0; i < 60; ++i) {
    q.push_back(start * from_rotvec(axis * angle));
    angle += rnd.uniform(0.05, 0.4);  // uneven spacing, no turns
  }
  const Trajectory tr = plan(request(q, nullptr));
  ASSERT_TRUE(tr.warped());
  const double bound = lower_bound(q);
  EXPECT_LE(tr.duration(), 1.02 * bound) << "seed " << rnd.seed();
  EXPECT_GE(tr.duration(), bound);
  std::size_t ticks = 0, near = 0;
  for (double t = 0.0; t < tr.duration(); t += 1e-3, ++ticks) {
    const State s = tr.at(t);
    ASSERT_LE(s.omega.norm(), kW * (1 + 1e-9)) << t;
    ASSERT_LE(s.alpha.norm(), kA * (1 + 1e-9)) << t;
    near += std::max(s.omega.norm() / kW, s.alpha.norm() / kA) >= 0.9 ? 1 : 0;
  }
  EXPECT_GE(static_cast<double>(near), 0.9 * static_cast<double>(ticks)) << "seed " << rnd.seed();
  EXPECT_LT(tr.at(0.0).omega.norm(), 1e-15);
  EXPECT_LT(tr.at(tr.duration()).omega.norm(), 1e-15);
}

TEST(TimeWarp, omega_is_continuous_at_every_grid_point_and_knot) {
  test::Random rnd;
  const std::size_t cases = rnd.count(20);
  for (std::size_t c = 0; c < cases; ++c) {
    const Trajectory tr = plan(request(walk(rnd, 2 + c % 12, 0.6), nullptr));
    ASSERT_TRUE(tr.warped());
    const auto& grid = tr.time_map().t;
    for (std::size_t i = 1; i + 1 < grid.size(); ++i) {
      const double e = 1e-9 * tr.duration();
      const State l = tr.at(grid[i] - e), r = tr.at(grid[i] + e);
      // alpha is bounded by kA, so omega moves at most kA * 2e across the point.
      ASSERT_LE((l.omega - r.omega).norm(), 2.0 * kA * 2.0 * e + 1e-12)
          << "seed " << rnd.seed() << " case " << c << " point " << i;
    }
  }
}

TEST(TimeWarp, stretching_given_times_never_runs_a_segment_faster) {
  test::Random rnd;
  const std::size_t cases = rnd.count(20);
  for (std::size_t c = 0; c < cases; ++c) {
    const auto q = walk(rnd, 3 + c % 10, 0.8);
    std::vector<double> t{0.0};
    while (t.size() < q.size()) t.push_back(t.back() + rnd.uniform(0.05, 1.0));
    const Trajectory tr = plan(request(q, &t));
    if (!tr.warped()) continue;  // within the limits as given: kept as is (plan_test)
    for (std::size_t n = 0; n + 1 < t.size(); ++n) {
      EXPECT_GE(tr.knot_times()[n + 1] - tr.knot_times()[n], (t[n + 1] - t[n]) * (1 - 1e-12)) << c << " " << n;
    }
  }
}

TEST(TimeWarp, certified_peaks_of_a_warped_segment_cover_its_curve) {
  test::Random rnd;
  const Trajectory tr = plan(request(walk(rnd, 8, 0.6), nullptr));
  ASSERT_TRUE(tr.warped());
  for (std::size_t n = 0; n < tr.segment_count(); ++n) {
    double w = 0.0, a = 0.0;
    for (int k = 0; k <= 4000; ++k) {
      const State s = tr.segment_state(n, k / 4000.0);
      w = std::max(w, s.omega.norm());
      a = std::max(a, s.alpha.norm());
    }
    const PeakResult pw = certified_peak(tr, n, Rate::omega), pa = certified_peak(tr, n, Rate::alpha);
    EXPECT_GE(pw.upper, w) << n;
    EXPECT_GE(pa.upper, a) << n;
    EXPECT_LE(pw.upper, kW * (1 + 1e-9)) << n;
    EXPECT_LE(pa.upper, kA * (1 + 1e-9)) << n;
    EXPECT_LE(pw.lower, pw.upper);
    EXPECT_GE(pw.lower, 0.999 * w) << n;  // the branch and bound finds the maximum, too
  }
}

}  // namespace
}  // namespace rotrax
