// The Bezier with equal segment durations equals the reference construction (tests/data/README.md:
// Shoemake control points, De Casteljau of six shortest-path slerps), control points included.
#include <gtest/gtest.h>

#include "reference_data.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

using test::data_path;
using test::read_csv;
using test::reference_waypoints;
using test::sign_free_distance;

Trajectory unit_time_bezier(int seq) {
  const auto q = reference_waypoints(seq);
  std::vector<double> t(q.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(i);
  return Trajectory(Method::bezier, q, t);
}

TEST(BezierReference, control_points_equal_the_reference_construction) {
  const auto table = read_csv(data_path("spline_bezier_controls.csv"));
  std::size_t checked = 0;
  for (int seq = 0; seq < 3; ++seq) {
    const Trajectory tr = unit_time_bezier(seq);
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      if (static_cast<int>(table.number(r, "seq")) != seq) continue;
      const auto n = static_cast<std::size_t>(table.number(r, "n"));
      if (!table.empty_field(r, "a_qw")) {
        EXPECT_LT(sign_free_distance(tr.control_a(n), table.quaternion(r, "a_q")), 1e-13) << seq << " a_" << n;
        ++checked;
      }
      if (!table.empty_field(r, "b_qw")) {
        // b_n is the incoming control of segment n-1.
        EXPECT_LT(sign_free_distance(tr.control_b(n - 1), table.quaternion(r, "b_q")), 1e-13) << seq << " b_" << n;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 3u * 14u);
}

TEST(BezierReference, curve_equals_the_reference_samples) {
  const auto table = read_csv(data_path("spline_bezier.csv"));
  const Trajectory tr[3] = {unit_time_bezier(0), unit_time_bezier(1), unit_time_bezier(2)};
  double worst_segment = 0.0, worst_time = 0.0, worst_state = 0.0;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto seq = static_cast<std::size_t>(table.number(r, "seq"));
    const auto n = static_cast<std::size_t>(table.number(r, "segment"));
    const double u = table.number(r, "u");
    const double t = table.number(r, "t");
    const Eigen::Quaterniond ref = table.quaternion(r, "q");
    worst_segment = std::max(worst_segment, sign_free_distance(tr[seq].segment_orientation(n, u), ref));
    worst_time = std::max(worst_time, sign_free_distance(tr[seq].orientation(t), ref));
    worst_state = std::max(worst_state, sign_free_distance(tr[seq].at(t).q, ref));
  }
  EXPECT_LT(worst_segment, 1e-12);
  EXPECT_LT(worst_time, 1e-12);
  EXPECT_LT(worst_state, 1e-12);
}

TEST(BezierReference, curve_passes_through_every_waypoint) {
  for (int seq = 0; seq < 3; ++seq) {
    const auto q = reference_waypoints(seq);
    const Trajectory tr = unit_time_bezier(seq);
    for (std::size_t i = 0; i < q.size(); ++i) {
      EXPECT_LT(sign_free_distance(tr.at(static_cast<double>(i)).q, q[i]), 1e-15) << seq << " " << i;
    }
  }
}

TEST(BezierReference, equal_durations_of_any_length_give_the_same_curve_in_u) {
  // The tangent scaling depends on ratios of neighbouring durations only: 0.25 s segments give
  // the reference construction too (same control points, same curve at u).
  const auto table = read_csv(data_path("spline_bezier.csv"));
  const auto q = reference_waypoints(1);
  std::vector<double> t(q.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.25 * static_cast<double>(i);
  const Trajectory tr(Method::bezier, q, t);
  const Trajectory unit = unit_time_bezier(1);
  for (std::size_t n = 0; n < tr.segment_count(); ++n) {
    EXPECT_EQ(tr.control_a(n).coeffs(), unit.control_a(n).coeffs());
    EXPECT_EQ(tr.control_b(n).coeffs(), unit.control_b(n).coeffs());
  }
  double worst = 0.0;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    if (table.number(r, "seq") != 1.0) continue;
    worst = std::max(worst, sign_free_distance(tr.orientation(0.25 * table.number(r, "t")), table.quaternion(r, "q")));
  }
  EXPECT_LT(worst, 1e-12);
}

}  // namespace
}  // namespace rotrax
