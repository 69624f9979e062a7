// The planner's input and entry point: orientation waypoints -> a timed quaternion spline.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "rotrax/control/mount.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

struct Waypoint {
  std::optional<double> t;                                // [s]; absent: derived from limits
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // unit; q and -q are the same waypoint
  std::string origin;                                     // "file:line" for messages, may be empty
};

struct Limits {
  double max_angular_velocity = 0.0;      // [rad/s]; 0 = no limit
  double max_angular_acceleration = 0.0;  // [rad/s^2]; 0 = no limit
  double max_angular_jerk = 0.0;          // [rad/s^3]; 0 = no limit; method c2 only (others: unbounded)
  enum class Enforce { error, stretch } enforce = Enforce::error;  // when times are given
};

struct PlanRequest {
  std::vector<Waypoint> waypoints;  // at least 2
  Method method = Method::bezier;
  Ends ends = Ends::lecture;  // bezier end control points or c2 end rates (trajectory.hpp); rest: at rest at both ends
  Limits limits;
  // The mount whose joints' max_velocity / max_acceleration the timing keeps (derived times or
  // enforce: stretch, every method: slowed where a joint needs it; see plan()). Absent: angular limits only.
  std::optional<Mount> mount;
};

// Thrown by plan() for an invalid request; the message names the waypoint or segment and value.
class PlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Validates once, times the segments (from the limits when times are absent; bezier by time
// warping inside segments, slerp and c2 by stretching segments until their certified peaks comply),
// builds the spline. With a mount whose joints have rate limits, the timing also keeps every
// joint's |velocity| and |acceleration| within them (certified, joint_timing.hpp: bezier's warp,
// point-to-point slerp's scaled segments, c2's uniform scaling) and refuses a path within
// kGimbalLockMargin of the chain's singularity. Throws PlanError.
[[nodiscard]] Trajectory plan(const PlanRequest& request);

}  // namespace rotrax
