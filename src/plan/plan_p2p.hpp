// Point-to-point slerp timing (slerp with limits.max_angular_acceleration, issue 12 item 3; the
// joints' limits of item 4): the planner's part for it. Private to src/plan.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "joint_timing.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {

// Derived durations (given == nullptr) are the least ones; given ones are kept when the arc fits
// (or stretched to the least under enforce: stretch), else a PlanError naming the segment. With
// joint rate limits (derived, or enforce: stretch), segments are scaled in time for them (plan_p2p.cpp).
[[nodiscard]] Trajectory plan_p2p(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>* given,
                                  const std::vector<Waypoint>& wp, const Limits& l,
                                  const std::optional<JointRateLimits>& joints);

}  // namespace rotrax
