// What crosses the hardware seam, below both the control loop and the backends: the setpoint a
// backend streams, which of its parts it streams, and the time of a cyclic call. Nothing here
// depends on control/ (the loop and the sampler build setpoints; backends only read them).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <Eigen/Geometry>

namespace rotrax {

// Fixed upper bound on joints / axes so that setpoints and feedback are plain, allocation-free
// aggregates. A mount or backend with more axes is refused at configure time.
inline constexpr std::size_t kMaxAxes = 6;

// One sample of a trajectory at one control tick: what the loop hands to a backend.
struct Setpoint {
  double t = 0.0;                                         // [s] from the start of the plan
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // orientation, sign continuous
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();        // [rad/s] world frame
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();        // [rad/s^2] world frame
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();         // [rad/s^3] world frame (method c2; else 0)
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();        // [rad] configured convention, unwrapped
  Eigen::Vector3d euler_vel = Eigen::Vector3d::Zero();    // [rad/s] d(euler)/dt from omega (analytic)
  bool gimbal_lock = false;                  // Euler / joint rates clamped near a singularity at this sample
  std::uint8_t joint_count = 0;              // 0 without a mount
  std::array<double, kMaxAxes> joint_pos{};  // [rad] after sign and offset
  std::array<double, kMaxAxes> joint_vel{};  // [rad/s] feed-forward
};

namespace hal {

// What a backend streams to its device: positions with velocity feed-forward, per axis.
enum class CommandKind : std::uint8_t {
  joints,  // Setpoint::joint_pos with Setpoint::joint_vel
  euler,   // Setpoint::euler with Setpoint::euler_vel (three axes, the configured convention)
};
[[nodiscard]] constexpr std::string_view to_string(CommandKind k) noexcept {
  switch (k) {
    case CommandKind::joints: return "joints";
    case CommandKind::euler: return "euler";
  }
  return "unknown";
}

// The time of a cyclic call, passed in by the caller as ros2_control passes (time, period) to
// read()/write(): a backend that needs time takes it from here, never from a clock of its own,
// so a manual clock in a test drives it too.
struct CycleTime {
  std::int64_t now_ns = 0;     // [ns] the loop clock's monotonic time at the call
  std::int64_t period_ns = 0;  // [ns] the control period
};

}  // namespace hal
}  // namespace rotrax
