// The `online:` section of a job: what a target stream (`rotrax run --targets`) may do.
#pragma once

#include <cstdint>
#include <string_view>

namespace rotrax::stream {

// A target whose joints would leave the mount's position limits.
enum class OutOfLimits : std::uint8_t {
  refuse,  // counted as refused and not followed (the default)
  clamp,   // each joint clamped into its limits, the orientation rebuilt from them, counted as clamped
};
[[nodiscard]] constexpr std::string_view to_string(OutOfLimits o) noexcept {
  return o == OutOfLimits::refuse ? "refuse" : "clamp";
}

struct OnlineConfig {
  double max_angular_velocity = 0.0;      // [rad/s] of the motion toward targets; > 0
  double max_angular_acceleration = 0.0;  // [rad/s^2]; > 0
  double max_angular_jerk = 0.0;          // [rad/s^3]; > 0
  bool follow = true;                     // follow orientation targets (false: the stream only changes
                                          // the plan's speed and stops it; targets are refused)
  bool allow_plan = false;                // may a `plan,FILE` line load a waypoint plan
  OutOfLimits out_of_limits = OutOfLimits::refuse;
};

}  // namespace rotrax::stream
