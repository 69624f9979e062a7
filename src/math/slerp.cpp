// Shortest-path slerp (Shoemake 1985), written as a (a^* b')^u through the log/exp map so that
// the relative half angle comes from atan2 (accurate for tiny and near-antipodal inputs).
#include "rotrax/math/slerp.hpp"

#include <cmath>

namespace rotrax {

Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double u) noexcept {
  // Shortest arc: b' = -b when a . b < 0 (q and -q are the same rotation).
  const Eigen::Quaterniond bs = a.dot(b) < 0.0 ? Eigen::Quaterniond(-b.coeffs()) : b;
  if (u == 0.0) {
    return a;
  }
  if (u == 1.0) {
    return bs;
  }
  // d = a^* b' = (cos phi, sin phi n), phi in [0, pi/2] since a . b' = d.w >= 0.
  const Eigen::Quaterniond d = a.conjugate() * bs;
  const double r = d.vec().norm();
  const double phi = std::atan2(r, d.w());  // relative half angle [rad]
  if (r == 0.0) {
    return a;  // a and b' coincide: every u gives a
  }
  // d^u = (cos(u phi), sin(u phi) / r * vec d): sin(u phi) and r are both accurate to ~1 ulp
  // relative, so the quotient loses nothing even for phi ~ 1e-10 [rad]. Any finite u works.
  const double k = std::sin(u * phi) / r;
  const Eigen::Quaterniond du(std::cos(u * phi), k * d.x(), k * d.y(), k * d.z());
  return (a * du).normalized();
}

}  // namespace rotrax
