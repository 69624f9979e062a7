// The `controller:` section of a job: tolerances, goal time, watchdog, real-time options and the
// stop policy. Per-axis arrays follow the streamed axes (the mount's joints, or the three Euler
// angles); values are in the streamed units [rad].
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "rotrax/control/realtime.hpp"
#include "rotrax/hal/command.hpp"

namespace rotrax {

// What the loop does after an abort, a lost feedback or a first SIGINT/SIGTERM.
enum class StopPolicy : std::uint8_t {
  hold,        // stream the last commanded position with zero velocity, then stop()
  decelerate,  // ramp each axis's commanded velocity to zero at stop_deceleration, then hold
};
[[nodiscard]] constexpr std::string_view to_string(StopPolicy p) noexcept {
  return p == StopPolicy::hold ? "hold" : "decelerate";
}

[[nodiscard]] constexpr std::array<double, kMaxAxes> per_axis(double value) noexcept {
  std::array<double, kMaxAxes> a{};
  a.fill(value);
  return a;
}

// The defaults below are the one source of truth: README "Controller defaults" states them and
// tests/app/docs_defaults_test.cpp fails when the two differ.
struct ControllerConfig {
  std::array<double, kMaxAxes> path_tolerance = per_axis(0.1);    // [rad] |command - measured| while moving; 0 = off
  std::array<double, kMaxAxes> goal_tolerance = per_axis(0.002);  // [rad] at the end; > 0
  double goal_time = 0.5;                                         // [s] after the plan's end to settle
  std::array<double, kMaxAxes> start_tolerance = per_axis(0.05);  // [rad] measured start vs plan start; > 0
  std::uint32_t watchdog_cycles = 20;     // consecutive cycles without fresh feedback -> abort; >= 1
  std::uint32_t activation_cycles = 100;  // cycles to wait for the first fresh feedback after activate()
  RealtimeOptions realtime;
  StopPolicy stop_policy = StopPolicy::decelerate;
  double stop_deceleration = 20.0;  // [rad/s^2] per axis, for StopPolicy::decelerate; > 0
  double stop_hold_time = 0.05;     // [s] streaming the held position before stop()
  double target_timeout = 0.0;      // [s] a target stream silent this long: controlled stop; 0 = off
};

}  // namespace rotrax
