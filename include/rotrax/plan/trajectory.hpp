// A planned orientation trajectory: a timed quaternion spline with analytic derivatives.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

namespace rotrax {

// Orientation and its exact time derivatives at one instant.
struct State {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // [rad/s] world frame
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();  // [rad/s^2] world frame
};

class Trajectory;  // defined by the planner (plan/trajectory.hpp, completed in issue 3)

}  // namespace rotrax
