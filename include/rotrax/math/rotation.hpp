// Conversions between unit quaternions (Hamilton, Eigen::Quaterniond), rotation matrices,
// axis-angle, rotation vectors, and the quaternion log/exp maps.
//
// Conventions (shared with scipy.spatial.transform.Rotation, see tests/data/README.md):
//   - Quaternions are Hamilton, unit norm; text order is w,x,y,z (owned by src/app/text_io.hpp).
//   - A matrix acts on column vectors, v' = R v.
//   - log(q) = (theta/2) n for q = (cos(theta/2), sin(theta/2) n); exp is its inverse.
//   - rotvec = theta n = 2 log(q) on the shortest arc (theta in [0, pi]).
#pragma once

#include <cmath>

#include <Eigen/Geometry>

namespace rotrax {

// sin(x) / x, finite for every x (1 at 0): the one sinc of the tree (exp, slerp weights, the
// spline's derivatives). Below |x| = 1e-4 the Taylor series 1 - x^2/6 + x^4/120 (the next term,
// x^6/5040 < 2e-28, is below double precision); above it the quotient has no cancellation (sin is
// correctly rounded to ~1 ulp). Inline: the sampler calls it per tick.
[[nodiscard]] inline double sinc(double x) noexcept {
  if (std::abs(x) < 1e-4) {
    const double x2 = x * x;
    return 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0);
  }
  return std::sin(x) / x;
}

struct AxisAngle {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // unit
  double angle = 0.0;                               // [rad]
};

// Quaternion -> matrix (q need not be normalized; it is normalized first).
[[nodiscard]] Eigen::Matrix3d to_matrix(const Eigen::Quaterniond& q) noexcept;
// Matrix -> quaternion, robust for every rotation (Shepperd: all four branches of the trace test).
// The result is canonical (w >= 0).
[[nodiscard]] Eigen::Quaterniond from_matrix(const Eigen::Matrix3d& r) noexcept;
// Largest deviation of R from a proper rotation: max(|R^T R - I|_max, |det R - 1|).
[[nodiscard]] double rotation_matrix_error(const Eigen::Matrix3d& r) noexcept;

[[nodiscard]] Eigen::Quaterniond from_rotvec(const Eigen::Vector3d& v) noexcept;
[[nodiscard]] Eigen::Vector3d to_rotvec(const Eigen::Quaterniond& q) noexcept;
[[nodiscard]] Eigen::Quaterniond from_axis_angle(const AxisAngle& aa) noexcept;
[[nodiscard]] AxisAngle to_axis_angle(const Eigen::Quaterniond& q) noexcept;

// Quaternion logarithm / exponential of unit quaternions, as pure-vector parts. log keeps the
// sign of q (|log q| in [0, pi], above pi/2 for w < 0), so exp(log(q)) = q.
[[nodiscard]] Eigen::Vector3d log(const Eigen::Quaterniond& q) noexcept;
[[nodiscard]] Eigen::Quaterniond exp(const Eigen::Vector3d& v) noexcept;

// Canonical sign: w > 0, or for w == 0 the first non-zero of x, y, z positive.
[[nodiscard]] Eigen::Quaterniond canonical(const Eigen::Quaterniond& q) noexcept;
// Rotation angle between two orientations, in [0, pi], accurate for tiny and near-pi angles.
[[nodiscard]] double angular_distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) noexcept;

}  // namespace rotrax
