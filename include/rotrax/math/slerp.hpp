// Spherical linear interpolation on unit quaternions (Shoemake 1985, "Animating rotation with
// quaternion curves", SIGGRAPH '85), shortest path, defined for extrapolation.
#pragma once

#include <Eigen/Geometry>

namespace rotrax {

// slerp(a, b, u) = a (a^-1 b')^u with b' = +-b chosen so that a . b' >= 0 (shortest arc).
// Exact at u = 0 (returns a) and u = 1 (returns b'), unit norm, accurate for tiny angles
// (series branch) and near-antipodal inputs; any finite u is allowed (u = 2, -1/3 extrapolate).
[[nodiscard]] Eigen::Quaterniond slerp(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double u) noexcept;

}  // namespace rotrax
