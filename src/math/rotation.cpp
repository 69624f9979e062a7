// Quaternion <-> matrix / rotation vector / axis-angle and the quaternion log/exp maps
// (Shepperd 1978, "Quaternion from rotation matrix", J. Guidance & Control 1(3), for the matrix
// branch choice). Invariant: every returned quaternion has unit norm; nothing here returns NaN
// for finite input.
#include "rotrax/math/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rotrax {

Eigen::Matrix3d to_matrix(const Eigen::Quaterniond& q) noexcept { return q.normalized().toRotationMatrix(); }

Eigen::Quaterniond from_matrix(const Eigen::Matrix3d& r) noexcept {
  // With q = (w, x, y, z) and R the matrix of q:
  //   4w^2 = 1 + tr R,  4x^2 = 1 + r00 - r11 - r22,  4y^2 = 1 - r00 + r11 - r22,
  //   4z^2 = 1 - r00 - r11 + r22,
  //   4wx = r21 - r12, 4wy = r02 - r20, 4wz = r10 - r01, 4xy = r01 + r10, 4xz = r02 + r20,
  //   4yz = r12 + r21.
  // Shepperd: take the square root of the largest of the four diagonal sums (it is >= 1, so
  // the root is >= 1/2 and the divisions below are well conditioned), the other three
  // components from the off-diagonal sums. This covers every rotation, including pi rotations
  // where tr R = -1 and w = 0.
  const double t = r.trace();
  const double d0 = r(0, 0);
  const double d1 = r(1, 1);
  const double d2 = r(2, 2);
  const double s[4] = {1.0 + t, 1.0 + d0 - d1 - d2, 1.0 - d0 + d1 - d2, 1.0 - d0 - d1 + d2};
  const int k = static_cast<int>(std::max_element(s, s + 4) - s);
  const double h = 0.5 * std::sqrt(s[k]);  // the chosen component, >= 1/2 for a rotation
  const double f = 0.25 / h;
  Eigen::Quaterniond q;
  switch (k) {
    case 0: q = Eigen::Quaterniond(h, (r(2, 1) - r(1, 2)) * f, (r(0, 2) - r(2, 0)) * f, (r(1, 0) - r(0, 1)) * f); break;
    case 1: q = Eigen::Quaterniond((r(2, 1) - r(1, 2)) * f, h, (r(0, 1) + r(1, 0)) * f, (r(0, 2) + r(2, 0)) * f); break;
    case 2: q = Eigen::Quaterniond((r(0, 2) - r(2, 0)) * f, (r(0, 1) + r(1, 0)) * f, h, (r(1, 2) + r(2, 1)) * f); break;
    default:
      q = Eigen::Quaterniond((r(1, 0) - r(0, 1)) * f, (r(0, 2) + r(2, 0)) * f, (r(1, 2) + r(2, 1)) * f, h);
      break;
  }
  // A matrix that is only nearly orthogonal gives a nearly unit q: project onto the sphere.
  return canonical(q.normalized());
}

double rotation_matrix_error(const Eigen::Matrix3d& r) noexcept {
  const double orth = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return std::max(orth, std::abs(r.determinant() - 1.0));
}

Eigen::Vector3d log(const Eigen::Quaterniond& q) noexcept {
  // q / |q| = (cos(theta/2), sin(theta/2) n) with theta/2 = atan2(|v|, w) in [0, pi]: atan2 keeps
  // full accuracy at both ends (asin/acos do not). The sign of q is kept, so exp(log(q)) = q.
  const Eigen::Vector3d v = q.vec();
  double r = v.norm();
  if (r < 1e-150) {
    r = std::hypot(v.x(), v.y(), v.z());  // the squares above underflow for |v| < ~1e-154
  }
  const double half = std::atan2(r, q.w());  // [rad]
  if (r == 0.0) {
    // q = +|q|: the zero vector. q = -|q|: half angle pi about any axis; x is chosen.
    return q.w() >= 0.0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(std::numbers::pi, 0.0, 0.0);
  }
  // half / r has no cancellation for any r > 0 (for w > 0 and r -> 0 it tends to 1 / w).
  return v * (half / r);
}

Eigen::Quaterniond exp(const Eigen::Vector3d& v) noexcept {
  const double a = v.norm();  // half angle [rad]
  const Eigen::Vector3d u = v * sinc(a);
  return Eigen::Quaterniond(std::cos(a), u.x(), u.y(), u.z());
}

Eigen::Quaterniond from_rotvec(const Eigen::Vector3d& v) noexcept { return exp(0.5 * v); }

Eigen::Vector3d to_rotvec(const Eigen::Quaterniond& q) noexcept {
  // Shortest arc: log of the representative with w >= 0, so theta in [0, pi].
  return 2.0 * log(q.w() < 0.0 ? Eigen::Quaterniond(-q.coeffs()) : q);
}

Eigen::Quaterniond from_axis_angle(const AxisAngle& aa) noexcept {
  const double n = aa.axis.norm();
  if (n == 0.0) {
    return Eigen::Quaterniond::Identity();  // no axis: no rotation
  }
  return exp((0.5 * aa.angle / n) * aa.axis);
}

AxisAngle to_axis_angle(const Eigen::Quaterniond& q) noexcept {
  const Eigen::Vector3d v = to_rotvec(q);
  const double angle = v.norm();  // [rad], in [0, pi]
  AxisAngle out;
  if (angle > 0.0) {
    out.axis = v / angle;
    out.angle = angle;
  }
  return out;
}

Eigen::Quaterniond canonical(const Eigen::Quaterniond& q) noexcept {
  double lead = q.w();
  if (lead == 0.0) {
    lead = q.x() != 0.0 ? q.x() : (q.y() != 0.0 ? q.y() : q.z());
  }
  return lead < 0.0 ? Eigen::Quaterniond(-q.coeffs()) : q;
}

double angular_distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) noexcept {
  // d = a^* b = (cos(theta/2), sin(theta/2) n) |a||b|; theta = 2 atan2(|vec d|, |w d|) is in
  // [0, pi] (shortest arc) and is accurate near 0 and near pi, unlike 2 acos(|a . b|).
  const Eigen::Quaterniond d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

}  // namespace rotrax
