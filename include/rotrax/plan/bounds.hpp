// The documented bounds on every count, duration, rate and speed that reaches check, plan or run
// (README, "Bounds"). Each is checked before anything starts, and the error names the key and the
// bound. They are chosen well above what a real gimbal or pan-tilt head needs, so that no valid job
// meets them, and low enough that the work they allow is finite and small:
//   - the control rate: drives close their own servo loops at 1-16 kHz; a setpoint stream above
//     10 kHz (a 100 us period) is below the wake-up jitter of a Linux thread;
//   - the plan: at most one day long and 1e8 ticks (a day at 1 kHz is 8.64e7), so that check's
//     survey of every tick is bounded (about a minute at 1e8) and every cycle count fits an int64;
//   - a segment: at least 1 ms (shorter than one period at 1 kHz cannot be followed);
//   - angular and joint velocity: 100 rad/s (955 rpm; fast pan-tilt heads reach 10 rad/s);
//   - stop deceleration >= 0.1 rad/s^2: the longest decelerating stop from 100 rad/s is 1000 s,
//     from a realistic 5 rad/s it is 50 s; hold and goal times are bounded so a stop ends.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace rotrax::bounds {

inline constexpr double kMinRateHz = 1.0;  // trajectory.rate_hz, plan --rate [Hz]
inline constexpr double kMaxRateHz = 10'000.0;
inline constexpr double kMaxDuration = 86'400.0;        // plan duration and |waypoint t| [s]
inline constexpr double kMaxTicks = 1e8;                // duration x rate
inline constexpr double kMinSegment = 1e-3;             // [s] between consecutive waypoints
inline constexpr double kMaxAngularVelocity = 100.0;    // [rad/s] the plan's peak, and limits.max_angular_velocity
inline constexpr double kMaxAngularAcceleration = 1e5;  // [rad/s^2] limits.max_angular_acceleration
inline constexpr double kMinLimitVelocity = 1e-3;       // [rad/s] limits.max_angular_velocity when set
inline constexpr double kMinLimitAcceleration = 1e-3;   // [rad/s^2] limits.max_angular_acceleration when set
inline constexpr double kMaxJointVelocity = 100.0;      // [rad/s] a joint's commanded velocity
inline constexpr double kMinStopDeceleration = 0.1;     // [rad/s^2] controller.stop.deceleration
inline constexpr double kMaxStopDeceleration = 1e5;
inline constexpr double kMaxHoldTime = 60.0;   // [s] controller.stop.hold_time
inline constexpr double kMaxGoalTime = 600.0;  // [s] controller.goal_time
inline constexpr double kMinSpeed = 1e-3;      // run --speed
inline constexpr double kMaxSpeed = 10.0;
inline constexpr double kMaxTimeout = 60.0;  // [s] any backend timeout

// x as an integer count when it is finite, >= 0 and <= max; nullopt otherwise. Every
// float-to-integer conversion of a count goes through this (a cast of an out-of-range double is
// undefined behaviour, and GCC's UBSan does not check it).
[[nodiscard]] inline std::optional<std::uint64_t> to_count(double x, double max) noexcept {
  if (!(x >= 0.0) || !(x <= max) || !(max < 1.8e19)) return std::nullopt;
  return static_cast<std::uint64_t>(x);
}

}  // namespace rotrax::bounds
