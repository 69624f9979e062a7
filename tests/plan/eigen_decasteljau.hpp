// The plain baseline for the spline benchmark: De Casteljau of one Bezier segment written with six
// Eigen::Quaterniond::slerp calls (Eigen's slerp takes the shortest arc too).
#pragma once

#include <Eigen/Geometry>

#include "rotrax/plan/trajectory.hpp"

namespace rotrax::test {

inline Eigen::Quaterniond eigen_decasteljau(const Eigen::Quaterniond& p0, const Eigen::Quaterniond& p1,
                                            const Eigen::Quaterniond& p2, const Eigen::Quaterniond& p3, double u) {
  const Eigen::Quaterniond r0 = p0.slerp(u, p1), r1 = p1.slerp(u, p2), r2 = p2.slerp(u, p3);
  const Eigen::Quaterniond s0 = r0.slerp(u, r1), s1 = r1.slerp(u, r2);
  return s0.slerp(u, s1);
}

// The trajectory's orientation at t [s] through the baseline (same control points and segment lookup).
inline Eigen::Quaterniond eigen_orientation(const Trajectory& tr, double t) {
  const std::size_t n = tr.segment_at(t);
  const double t0 = tr.knot_times()[n], t1 = tr.knot_times()[n + 1];
  return eigen_decasteljau(tr.waypoints()[n], tr.control_a(n), tr.control_b(n), tr.waypoints()[n + 1],
                           (t - t0) / (t1 - t0));
}

}  // namespace rotrax::test
