// How one run of the control loop ended, with its statistics: filled by ControlLoop::run().
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rotrax/control/realtime.hpp"
#include "rotrax/control/stats.hpp"
#include "rotrax/hal/command.hpp"
#include "rotrax/hal/status.hpp"

namespace rotrax {

enum class Outcome : std::uint8_t {
  completed,    // the plan ran to its end and settled within the goal tolerance
  aborted,      // a fault stopped the motion (see StopReason)
  interrupted,  // SIGINT / SIGTERM
  refused,      // never moved: activation failed, no feedback, or the start is too far from the plan
};

enum class StopReason : std::uint8_t {
  none,
  path_tolerance,       // |command - measured| above the path tolerance of an axis
  goal_tolerance,       // not within the goal tolerance goal_time after the plan's end
  watchdog,             // watchdog_cycles in a row without fresh feedback
  read_error,           // read() reported a failure
  write_error,          // write() reported a failure
  activation_failed,    // activate() threw
  no_initial_feedback,  // no fresh feedback within activation_cycles of activate()
  start_mismatch,       // the measured start is further than start_tolerance from the plan start
  signal,               // first SIGINT / SIGTERM: controlled stop
  second_signal,        // another signal during the controlled stop: stopped at once
  stop_command,         // a `stop` line of the target stream: controlled stop
  target_timeout,       // the target stream was silent for controller.target_timeout: controlled stop
  axis_limit,           // the next setpoint would put an axis outside [stop_min, stop_max] (a mount joint's
                        // position limits): not written; controlled stop per axis, within the limits
};

enum class StopAction : std::uint8_t {
  none,         // completed, or never moved
  held,         // streamed the last command with zero velocity, then stop()
  decelerated,  // brought the command to standstill within the limits (along the path), then stop()
  immediate,    // stop() at once (backend gone, write failed, or a second signal)
};

[[nodiscard]] std::string_view to_string(Outcome o) noexcept;
[[nodiscard]] std::string_view to_string(StopReason r) noexcept;
[[nodiscard]] std::string_view to_string(StopAction a) noexcept;

struct RunReport {
  Outcome outcome = Outcome::refused;
  StopReason reason = StopReason::none;
  StopAction action = StopAction::none;
  std::string message;                           // one line a user can act on
  hal::Status backend_status = hal::Status::ok;  // the failing call's status (read/write errors)
  int axis = -1;                                 // the axis that tripped a tolerance, else -1
  double value = 0.0;                            // [rad] its error
  double limit = 0.0;                            // [rad] its tolerance
  std::uint64_t stop_cycle = 0;                  // cycle at which the fault / signal was seen
  double stop_time = 0.0;                        // [s] loop time of that cycle
  double plan_time = 0.0;                        // [s] plan time commanded at that cycle
  double plan_duration = 0.0;                    // [s] of the whole plan (before --speed)
  double run_time = 0.0;                         // [s] loop time from the first cycle to deactivate
  std::vector<std::string> axis_names;
  std::array<double, kMaxAxes> final_command{};   // [rad] last streamed command
  std::array<double, kMaxAxes> final_position{};  // [rad] last fresh measurement
  int stop_limited_axis =
      -1;  // a controlled stop braked this axis harder than stop_deceleration to stay within its limits
  // A stop along the path (LoopSetup::stop_along_path): the loop time it took to bring the rate s
  // to 0 [s] (a coast at the constant rate first included), the minimal time for the limits from
  // the commanded |omega| and its rate of change at its start [s] (minimal_stop_time, a lower
  // bound for any stop within the limits), and whether the plan alone left
  // (nearly) no room in a limit there.
  double stop_ramp_time = 0.0;
  double stop_coast_time = 0.0;  // [s] of stop_ramp_time at the constant rate before braking
  double stop_minimal_time = 0.0;
  bool stop_saturated = false;
  // The stop's |alpha| and |jerk| bounds are certified (time_scale.hpp): what the stop adds keeps the
  // limits; impulses of the plan itself (bezier's jerk, plain slerp's alpha at its waypoints) stay the plan's.
  bool stop_certified = false;
  bool stop_left_path = false;                // the path ahead led beyond stop_limited_axis's limits: stopped per axis
  double final_speed = 0.0;                   // the rate s of plan time in force at the end
  std::uint64_t speed_changes = 0;            // speed requests applied
  std::uint64_t speed_changes_certified = 0;  // of those, with certified |alpha| and |jerk| bounds
  // A change in progress when the source's path changed (a followed target): planned again from the
  // state due on the new path's bounds; how often, and how often those bounds were not certified.
  std::uint64_t speed_replans = 0;
  std::uint64_t speed_replans_uncertified = 0;
  LoopStats stats;
  RealtimeResult realtime;
  std::vector<std::pair<std::string, double>> counters;  // the backend's
};

}  // namespace rotrax
