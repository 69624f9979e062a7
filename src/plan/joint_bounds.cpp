// Interval helpers of the chain's rates (joint_bounds.hpp: the formulas and their derivation).
#include "joint_bounds.hpp"

namespace rotrax::joint_bounds {

using interval_detail::down;
using interval_detail::up;

Interval sqr(Interval a) noexcept {
  const double lo = contains_zero(a) ? 0.0 : std::min(a.lo * a.lo, a.hi * a.hi);
  const double hi = std::max(a.lo * a.lo, a.hi * a.hi);
  return {std::max(0.0, down(lo)), up(hi)};
}

Interval sqrt_of(Interval a) noexcept {
  return {std::max(0.0, down(std::sqrt(std::max(0.0, a.lo)))), up(std::sqrt(a.hi))};
}

Interval recip(Interval a) noexcept { return {down(1.0 / a.hi), up(1.0 / a.lo)}; }

std::array<Interval, 3> ball(const Eigen::Vector3d& v, double radius) noexcept {
  std::array<Interval, 3> b;
  for (std::size_t i = 0; i < 3; ++i) {
    const double x = v[static_cast<Eigen::Index>(i)];
    b[i] = {down(x - radius), up(x + radius)};
  }
  return b;
}

std::array<Interval, 3> clip_unit(std::array<Interval, 3> c) noexcept {
  for (Interval& v : c) v = {std::max(-1.0, v.lo), std::min(1.0, v.hi)};
  return c;
}

std::array<Interval, 3> cross(const std::array<Interval, 3>& a, const std::array<Interval, 3>& b) noexcept {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

Eigen::Vector3d last_axis(EulerConvention chain, const Eigen::Quaterniond& q) noexcept {
  return q.toRotationMatrix().col(static_cast<Eigen::Index>(chain.axes[2]));
}

double centered_mag(const Dual& box, const Dual& at, double r) noexcept {
  const Interval rr = point(r);
  const double lin = std::max(mag(at.v - at.d * rr), mag(at.v + at.d * rr));
  const double bound = up(lin + up(r * mag(box.d - at.d)));
  return std::min(mag(box.v), bound);
}

}  // namespace rotrax::joint_bounds
