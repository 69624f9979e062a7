// An interval enclosure of a c2 segment's jerk and of its u-derivative (src/plan/peaks.cpp, the
// same fourth-order interval jets its certified jerk peak uses): for every u in [u0, u1] of
// segment n, jerk(u) [rad/s^3] lies in v and d jerk/du [rad/s^3 per unit of u] in dv (world frame;
// d jerk/dt = dv / h, h the segment's duration). ok = false: no enclosure (the box is too wide or
// a value is not finite). For the certified stops along a c2 path (sampler_jerk_stop.cpp).
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Geometry>

#include "rotrax/plan/peaks.hpp"

namespace rotrax {

class Trajectory;

// tr.method() == Method::c2, n < tr.segment_count(), 0 <= u0 <= u1 <= 1.
[[nodiscard]] NormEnclosure enclose_c2_jerk(const Trajectory& tr, std::size_t n, double u0, double u1) noexcept;

// One axis of a chart motion on a stretch without a switch of its jerk: x(t) = p + v d + a d^2 / 2
// + j d^3 / 6 + drift t, d = t - t0 (the online generator's profiles, src/online/profile.hpp).
struct CubicAxis {
  double t0 = 0.0, p = 0.0, v = 0.0, a = 0.0, j = 0.0, drift = 0.0;
};

// The same enclosures for the chart motion q(t) = q0 Exp(M x(t)) [rad] (M orthonormal, x the three
// axes) for every t in [t0, t1] (t0 <= t1): jerk in v and d jerk/dt in dv (world frame, per second;
// the variable is t itself, h = 1). ok = false: no enclosure (|M x| / 2 beyond the exp series'
// range, or a value not finite). For the certified stops along a followed target stream
// (stream::TargetFollower::jerk_stop).
[[nodiscard]] NormEnclosure enclose_chart_jerk(const Eigen::Quaterniond& q0, const Eigen::Matrix3d& M,
                                               const std::array<CubicAxis, 3>& x, double t0, double t1) noexcept;

}  // namespace rotrax
