// How an orientation becomes joint angles: a chain of rotating axes (an intrinsic Euler
// decomposition), with per-joint sign, offset and limits.
#pragma once

#include <string>
#include <vector>

#include "rotrax/math/euler.hpp"

namespace rotrax {

struct JointSpec {
  std::string name;
  Axis axis = Axis::Z;
  double min = -1e300;        // [rad] joint-space limits (after sign and offset)
  double max = 1e300;         // [rad]
  double max_velocity = 0.0;  // [rad/s]; 0 = no limit
  double sign = 1.0;          // +1 or -1: joint = sign * angle + offset
  double offset = 0.0;        // [rad]
  // [rad/s^2]; 0 = no limit. Last, so positional initializers of the fields above stay valid.
  // The timing of every method slows for it and max_velocity (plan.hpp; constant-speed slerp's
  // joint acceleration is unbounded at its waypoints, like its alpha).
  double max_acceleration = 0.0;
};

struct Mount {
  std::vector<JointSpec> joints;  // 2 (pan-tilt: the third angle is dropped) or 3
};

}  // namespace rotrax
