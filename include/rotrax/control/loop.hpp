// The fixed-rate control loop, generic over hal::Backend.
//
// Timeline: cycle c wakes at the absolute deadline T0 + c * period (Clock::sleep_until), then
//   1. reads feedback (fresh = read ok, Feedback::fresh, and a stamp that moved, or stamp 0);
//   2. checks it against the command due now (the one written at cycle c - 1): path tolerance
//      per axis, the watchdog (watchdog_cycles in a row without fresh feedback), read errors;
//      once the command due is the plan's end, the goal tolerance within goal_time of the first
//      such cycle (after skipped ticks the command due can be one planned for an earlier tick:
//      the goal phase waits for the end to be written, so a run never completes short of it);
//   3. polls the optional LoopInput (a new speed, a stop);
//   4. samples the setpoint for the NEXT tick at its plan time (TimeScale: (c + 1) * speed / rate_hz
//      at a constant speed; after a speed change, the integral of the rate s), scaled to the rate
//      (scale_setpoint: feed-forward, alpha and jerk by the chain rule), clamped to the duration
//      (one-cycle look-ahead: a command takes effect over the coming period, as in ros2_control's
//      joint_trajectory_controller);
//   5. writes it.
// Overrun policy: when a cycle ends after the next deadline, the loop does not catch up by
// streaming the missed ticks; it skips to the first tick whose deadline is still ahead (counted
// in LoopStats::overruns and skipped_ticks), sleeps until it and samples from there, so a drive
// never receives a burst of stale setpoints and no cycle is started late on purpose.
// Safety: activation seeds the held command from the first fresh feedback and refuses to start
// when that is further than start_tolerance from the plan start (nothing is written). A fault, a
// first SIGINT/SIGTERM (stop request) or a stop from the LoopInput starts a controlled stop
// (StopPolicy: hold, or decelerate), then stop() and deactivate(); a backend that is gone, a failed
// write or a second stop request go straight to stop(). run() always ends with the backend
// deactivated. decelerate with stop_along_path (what the Runner sets) brings the rate s of plan time
// to 0 along the current path within path_limits (time_scale.hpp), so the command never leaves the
// path; past the plan's end there is no path to follow and the end point is held (issue 16.6).
// No setpoint beyond an axis's [stop_min, stop_max] is ever written (StopReason::axis_limit).
// Without stop_along_path each axis ramps its velocity down at stop_deceleration on its own.
// Tracked axes: Setpoint::joint_pos for joint streams, Setpoint::euler for Euler streams (the
// backend's Feedback::position then holds the three Euler angles). Every read() and write() gets
// the loop clock's time (hal::CycleTime).
// Per cycle nothing allocates, locks or logs: buffers are sized in the constructor; the optional
// log goes through a LogRing.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "rotrax/control/clock.hpp"
#include "rotrax/control/controller_config.hpp"
#include "rotrax/control/log_ring.hpp"
#include "rotrax/control/run_report.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/hal/backend.hpp"
#include "rotrax/hal/command.hpp"
#include "rotrax/math/euler.hpp"

namespace rotrax {

// What the loop samples: a plan of known duration, evaluated at any plan time. The Sampler is
// adapted by SamplerSource (control/sampler_source.hpp); tests may supply their own.
class SetpointSource {
 public:
  virtual ~SetpointSource() = default;
  [[nodiscard]] virtual double duration() const noexcept = 0;  // [s]
  // t in [0, duration]; previous: the preceding setpoint, for continuity (nullptr at the start).
  [[nodiscard]] virtual Setpoint at(double t, const Setpoint* previous) const noexcept = 0;
  // Upper bounds of |omega|, |alpha| and |jerk| of at(t) over every plan time t in [t0, t1]
  // (0 <= t0 <= t1 <= duration), certified: they hold at every instant, not only where sampled
  // (jerk may be +infinity where the source's own jerk is unbounded, as at bezier's waypoints).
  // false: the source cannot bound them, and speed changes sample it instead (time_scale.hpp).
  // Called on the loop's thread when a speed change or a stop starts: no allocation, no lock.
  [[nodiscard]] virtual bool rate_bounds(double t0, double t1, RateBounds& out) const noexcept {
    (void)t0;
    (void)t1;
    (void)out;
    return false;
  }
  // A stop without a jerk limit from rate s0 > 0 at rest (s' = 0) at plan time tau0, braked in
  // phases (BrakeSchedule, time_scale.hpp) whose rates lie in [d_lo, d_cap] and may grow as s
  // falls, such that |alpha| stays within a_max at every instant of the stop, certified with the
  // direction of the path's own alpha (which braking may cancel), not only its norm; written to
  // out. false: the source cannot say (the caller keeps its norm bounds' D, which every stretch
  // a schedule covers lies within). Called on the loop's thread when a stop starts: bounded work,
  // no allocation, no lock.
  [[nodiscard]] virtual bool brake_schedule(double tau0, double s0, double a_max, double d_lo, double d_cap,
                                            BrakeSchedule& out) const noexcept {
    (void)tau0, (void)s0, (void)a_max, (void)d_lo, (void)d_cap, (void)out;
    return false;
  }
  // The largest D in [d_lo, d_cap] such that |alpha| = |alpha_p s^2 + omega_p s'| stays within
  // a_max at every plan time of [tau0, t1] for every s in [0, s0] and s' in [-D, 0], certified with
  // the direction of the path's own alpha; written to d. A stop with a jerk limit brakes within
  // it (phased_jerk_stop). false: the source cannot say. On the loop's thread: bounded work, no
  // allocation, no lock.
  [[nodiscard]] virtual bool brake_box(double tau0, double t1, double s0, double a_max, double d_lo, double d_cap,
                                       double& d) const noexcept {
    (void)tau0, (void)t1, (void)s0, (void)a_max, (void)d_lo, (void)d_cap, (void)d;
    return false;
  }
  // A stop with a jerk limit from rate s0 > 0 at rest in s' (s' = 0) at plan time tau0 to rest:
  // pieces of constant s'' (ProfilePieces, from (s0, 0)) such that |alpha| <= a_max and
  // |jerk| <= j_max at every instant of the stop, s' <= 0 throughout and s = s' = 0 at its end,
  // certified with the directions of the path's own omega, alpha and jerk (not only their norms),
  // and taking less than t_max [s]; written to out. false: the source cannot say (the caller keeps
  // its other stops). On the loop's thread when a stop starts: bounded work, no allocation, no lock.
  [[nodiscard]] virtual bool jerk_stop(double tau0, double s0, double a_max, double j_max, double t_max,
                                       ProfilePieces& out) const noexcept {
    (void)tau0, (void)s0, (void)a_max, (void)j_max, (void)t_max, (void)out;
    return false;
  }
  // Bounds of every path the source may replace its path ahead with while a speed change runs
  // (a followed stream takes targets then); false: it keeps its path.
  [[nodiscard]] virtual bool replan_envelope(RateBounds& out) const noexcept {
    (void)out;
    return false;
  }
  // The first plan time after t where the source's motion moves to its next piece (where its
  // rate bounds may drop: a followed target's correction ends and its steady motion begins);
  // +infinity when none is known. A stop may coast at a constant rate to there before it brakes
  // (ControlLoop::stop_on_path). No allocation, no lock.
  [[nodiscard]] virtual double next_piece(double t) const noexcept {
    (void)t;
    return std::numeric_limits<double>::infinity();
  }
};

// What reaches the loop while it runs besides the stop requests (the target stream of `rotrax run
// --targets`).
struct LoopCommand {
  double speed = -1.0;                           // a new rate of plan time in [0, 1] (0: pause on the path); < 0: none
  bool stop = false;                             // a controlled stop, for `reason`
  StopReason reason = StopReason::stop_command;  // stop_command or target_timeout
  bool finish = false;     // the source's motion is over (a target stream ended and its last target is reached):
                           // the plan's end is the command due, the goal phase follows
  bool replanned = false;  // the source's path ahead changed (a target was followed): a speed change in
                           // progress is planned again from the state due, on the new path's bounds
};
// Polled once per cycle on the loop's thread, after the checks and before the next setpoint is
// sampled: no allocation, no lock, no blocking. `time` [s] loop time of the cycle, `due` the command
// in force (its t is the plan time).
class LoopInput {
 public:
  virtual ~LoopInput() = default;
  [[nodiscard]] virtual LoopCommand poll(double time, const Setpoint& due) noexcept = 0;
  // Called before each poll: whether a change of the rate of plan time is under way (s moving
  // toward its target). A follower then leaves the change part of the limits (TargetFollower).
  virtual void scale_changing(bool changing) noexcept { (void)changing; }
};

struct LoopSetup {
  hal::CommandKind stream = hal::CommandKind::joints;
  std::vector<std::string> axis_names;  // joints, or "e1", "e2", "e3"
  EulerConvention euler{};              // of Setpoint::euler (to keep q consistent while stopping)
  double rate_hz = 1000.0;              // [Hz]
  double speed = 1.0;                   // plan time advances `speed` times as fast as loop time; > 0
  ControllerConfig controller;
  LogRing* log = nullptr;                           // optional per-cycle log
  const std::atomic<int>* stop_requests = nullptr;  // optional: >= 1 controlled stop, >= 2 at once
  LoopInput* input = nullptr;                       // optional: speed changes and stops while running
  // Speed changes (and, with stop_along_path, the decelerating stop) keep the commanded |alpha| and
  // |jerk| within these (time_scale.hpp); max_acceleration 0: controller.stop_deceleration.
  PathLimits path_limits;
  bool stop_along_path = false;  // StopPolicy::decelerate brings s to 0 on the path (else per axis)
  // [rad] per axis: no command puts an axis outside [stop_min, stop_max] (the joint limits of the
  // mount; infinite = none). A motion setpoint beyond them (a followed target's path can lead out of
  // them) is not written: the loop stops (StopReason::axis_limit) with a controlled stop per axis.
  // Where stop_deceleration would carry an axis past a limit, that axis brakes harder, just enough
  // to come to rest on the limit.
  std::array<double, kMaxAxes> stop_min = per_axis(-std::numeric_limits<double>::infinity());
  std::array<double, kMaxAxes> stop_max = per_axis(std::numeric_limits<double>::infinity());
};

// Updated every cycle for a display thread (relaxed atomics).
struct LoopProgress {
  std::atomic<std::uint64_t> cycle{0};
  std::atomic<double> plan_time{0.0};  // [s]
  std::atomic<double> error{0.0};      // [rad] largest |error| over the axes, this cycle
  std::atomic<std::uint64_t> overruns{0};
  std::atomic<bool> running{false};  // set (release) after the real-time setup, cleared at the end
};

class ControlLoop {
 public:
  // Validates the setup (std::invalid_argument), sizes every buffer and configures the backend
  // (hal::BackendError). Keeps references to source, backend and clock.
  ControlLoop(const SetpointSource& source, hal::Backend& backend, Clock& clock, LoopSetup setup);

  // activate() .. deactivate(): never throws; the report says how and why it ended.
  [[nodiscard]] RunReport run();

  [[nodiscard]] const LoopProgress& progress() const noexcept { return progress_; }
  // The real-time setup's result: valid on any thread once progress().running reads true
  // (acquire), and after run().
  [[nodiscard]] const RealtimeResult& realtime() const noexcept { return report_.realtime; }
  [[nodiscard]] const LoopSetup& setup() const noexcept { return setup_; }

 private:
  enum class Next : std::uint8_t { keep_going, done, fault, immediate };

  [[nodiscard]] double axis_value(const Setpoint& sp, std::size_t i) const noexcept;
  [[nodiscard]] double axis_velocity(const Setpoint& sp, std::size_t i) const noexcept;
  void set_axis(Setpoint& sp, std::size_t i, double value, double velocity) const noexcept;
  // From the state due, toward target; `requested` counts it as a speed change (else the change in
  // progress is planned again, the source's path having changed).
  void change_speed(double target, bool requested = true) noexcept;
  // A change that cannot be certified from the state due may coast at the constant rate to the
  // source's next piece and start there (as a stop does, plan_stop_on_path): held here until then.
  struct PendingChange {
    bool active = false;
    std::uint64_t tick = 0;  // the tick it starts at
    double target = 0.0;
    ScaleBounds b;
  };
  PendingChange pending_;
  static constexpr double kMaxCoast = 1.0;  // [s] of loop time a stop or a change may coast first
  // Ticks from the state due, at its constant rate s (s' = 0, 0 < s <= 1), to the source's next
  // piece, if within kMaxCoast; 0: no coast.
  [[nodiscard]] std::uint64_t coast_ticks(const TimeScale::Tick& now) const noexcept;
  // Clamps sp onto [stop_min, stop_max] within kAxisLimitSlack; beyond it the first axis out (or
  // NaN), else -1. within_axis_limits: the same, beyond it a fault (false).
  [[nodiscard]] int beyond_axis_limit(Setpoint& sp) const noexcept;
  bool within_axis_limits(Setpoint& sp, double plan_time) noexcept;
  static constexpr double kAxisLimitSlack = 1e-9;  // [rad] rounding of a path planned onto a limit
  [[nodiscard]] double acceleration_limit() const noexcept;
  [[nodiscard]] int stop_requests() const noexcept;
  [[nodiscard]] hal::CycleTime cycle_time(std::int64_t now_ns) const noexcept { return {now_ns, period_ns_}; }
  bool read_feedback(std::int64_t now_ns) noexcept;  // updates feedback_, status_, fresh_; returns fresh_
  void log(std::uint64_t cycle, double time, LoopPhase phase, const Setpoint& due) noexcept;
  void fault(StopReason reason, hal::Status status, int axis, double value, double limit) noexcept;
  void controlled_stop() noexcept;  // ends with stop(); at once on a new stop request or a failed write
  // controlled_stop() for decelerate with stop_along_path. false: the path led beyond an axis
  // limit (nothing written there); the per-axis stop takes over from the command due.
  bool stop_on_path() noexcept;
  struct StopPlan {
    ScaleBounds b;            // the brake's bounds
    std::uint64_t coast = 0;  // ticks at the constant rate before it
    double total = 0.0;       // [s] coast and brake
  };
  [[nodiscard]] StopPlan plan_stop_on_path(const TimeScale::Tick& now, double a) const noexcept;
  bool next_stop_cycle(int requests_at_start) noexcept;       // false: a new stop request ended the stop
  bool write_stop_command(const Setpoint& command) noexcept;  // false: the write failed, stop() done
  void finish() noexcept;

  const SetpointSource& source_;
  hal::Backend& backend_;
  Clock& clock_;
  LoopSetup setup_;
  std::size_t axes_;
  std::int64_t period_ns_;
  double period_s_;
  std::uint64_t end_cycle_;        // first tick whose command is the plan's end
  double max_cycles_ = 0.0;        // no cycle count may reach this (deadlines fit an int64)
  std::uint64_t goal_cycles_ = 0;  // controller.goal_time in cycles
  std::uint64_t hold_cycles_ = 1;  // controller.stop_hold_time in cycles, >= 1
  LoopProgress progress_;
  RunReport report_;

  // Cycle state (sized here, touched in run()).
  hal::Feedback feedback_{};
  hal::Status status_ = hal::Status::ok;
  bool fresh_ = false;
  std::int64_t last_stamp_ = 0;
  std::int64_t t0_ns_ = 0;
  std::int64_t deadline_ns_ = 0;
  std::uint64_t cycle_ = 0;
  Setpoint due_{};              // command for the current cycle (written one cycle earlier)
  std::uint64_t due_tick_ = 0;  // the tick due_ was sampled for: cycle_, or less after skipped ticks
  bool due_end_ = false;        // due_ is the plan's end
  bool resume_cycle_ = false;   // next_stop_cycle: the current cycle is still due (no wait, no count)
  TimeScale scale_{1.0, 1.0, 0.0, 0};
  std::array<double, kMaxAxes> error_{};
};

}  // namespace rotrax
