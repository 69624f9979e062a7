// Fixed-rate sampling of a trajectory into setpoints: t_k = k / rate_hz (no accumulated drift),
// the last tick lands exactly on the trajectory's duration. Euler angles are unwrapped against
// the previous setpoint; joints come from the mount.
#pragma once

#include <cstddef>
#include <optional>

#include "rotrax/control/mount.hpp"
#include "rotrax/control/setpoint.hpp"
#include "rotrax/math/euler.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {

struct SamplerOptions {
  double rate_hz = 1000.0;     // [Hz]
  EulerConvention euler{};     // convention of Setpoint::euler
  std::optional<Mount> mount;  // joints in Setpoint::joint_pos / joint_vel
};

// Contract used by the control loop (completed by the planner, issue 3):
//   Sampler(const Trajectory& trajectory, SamplerOptions options);   // keeps a reference
//   std::size_t tick_count() const noexcept;      // ticks 0 .. tick_count()-1
//   double tick_time(std::size_t k) const noexcept;  // k / rate_hz, the last one == duration
//   Setpoint at(double t, const Setpoint* previous) const noexcept;  // previous: continuity
class Sampler;

}  // namespace rotrax
