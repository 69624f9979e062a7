// An interval enclosure of a c2 segment's jerk and of its u-derivative (src/plan/peaks.cpp, the
// same fourth-order interval jets its certified jerk peak uses): for every u in [u0, u1] of
// segment n, jerk(u) [rad/s^3] lies in v and d jerk/du [rad/s^3 per unit of u] in dv (world frame;
// d jerk/dt = dv / h, h the segment's duration). ok = false: no enclosure (the box is too wide or
// a value is not finite). For the certified stops along a c2 path (sampler_jerk_stop.cpp).
#pragma once

#include <cstddef>

#include "rotrax/plan/peaks.hpp"

namespace rotrax {

class Trajectory;

// tr.method() == Method::c2, n < tr.segment_count(), 0 <= u0 <= u1 <= 1.
[[nodiscard]] NormEnclosure enclose_c2_jerk(const Trajectory& tr, std::size_t n, double u0, double u1) noexcept;

}  // namespace rotrax
