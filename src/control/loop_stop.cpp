// The control loop's stops (rotrax/control/loop.hpp): the controlled stop (along the path, or
// per axis when the loop has no path limits), its cycles, and the report at the end of run().
#include "rotrax/control/loop.hpp"

#include <algorithm>
#include <cmath>

#include "rotrax/plan/bounds.hpp"

namespace rotrax {

void ControlLoop::controlled_stop() noexcept {
  const auto& c = setup_.controller;
  // Past the plan's end there is no path to follow: ramping down the end's velocity (non-zero
  // with `ends: lecture`) would drive past the end point, so the stop holds it instead.
  const bool past_end = due_end_;
  const bool decelerate = c.stop_policy == StopPolicy::decelerate && !past_end;
  report_.action = decelerate ? StopAction::decelerated : StopAction::held;
  // At an axis limit the path leads out of the limits: the stop brakes each axis within them.
  if (decelerate && setup_.stop_along_path && report_.reason != StopReason::axis_limit && stop_on_path()) return;
  const int requests_at_start = stop_requests();

  // Commanded velocity per axis [rad/s] at the moment of the stop (the sampler's feed-forward).
  std::array<double, kMaxAxes> position{};
  std::array<double, kMaxAxes> velocity{};
  for (std::size_t i = 0; i < axes_; ++i) {
    position[i] = axis_value(due_, i);
    if (decelerate) velocity[i] = axis_velocity(due_, i);
  }
  Setpoint command = due_;
  command.omega.setZero();
  command.alpha.setZero();
  const double dv = c.stop_deceleration * period_s_;  // [rad/s] per cycle
  const std::uint64_t hold_cycles = hold_cycles_;
  // A backstop on the ramp's length: from the largest commanded speed at stop_deceleration, plus
  // the hold, plus a second (a ramp longer than this cannot happen with finite velocities).
  double v_max = 0.0;
  for (std::size_t i = 0; i < axes_; ++i) {
    if (!std::isfinite(velocity[i])) velocity[i] = 0.0;  // never ramp from a non-finite speed: hold
    v_max = std::max(v_max, std::abs(velocity[i]));
  }
  const double ramp = std::ceil((v_max / c.stop_deceleration + 1.0) * setup_.rate_hz);
  const std::uint64_t last_cycle =
      cycle_ + hold_cycles +
      bounds::to_count(ramp, max_cycles_ / 4).value_or(static_cast<std::uint64_t>(max_cycles_ / 4));
  std::uint64_t held = 0;
  while (held < hold_cycles && cycle_ < last_cycle) {
    if (!next_stop_cycle(requests_at_start)) return;
    bool moving = false;
    for (std::size_t i = 0; i < axes_; ++i) {
      // Constant deceleration toward zero velocity; trapezoidal position update (exact for it).
      // Toward a limit at distance d, an axis needs v^2 / (2 d) to come to rest on it: where that
      // is more than stop_deceleration it brakes at that rate instead, and the position is
      // clamped to the limit in any case (a limit is never crossed, whatever the deceleration).
      const double v = velocity[i];
      double step = dv;
      const double room = v > 0.0 ? setup_.stop_max[i] - position[i] : position[i] - setup_.stop_min[i];
      if (v != 0.0 && std::isfinite(room)) {
        const double need = room > 0.0 ? v * v / (2.0 * room) * period_s_ : std::abs(v);
        if (need > step) {
          step = need;
          if (report_.stop_limited_axis < 0) report_.stop_limited_axis = static_cast<int>(i);
        }
      }
      const double v_new = v > 0.0 ? std::max(v - step, 0.0) : std::min(v + step, 0.0);
      position[i] = std::clamp(position[i] + 0.5 * (v + v_new) * period_s_, setup_.stop_min[i], setup_.stop_max[i]);
      velocity[i] = v_new;
      moving = moving || v_new != 0.0;
      set_axis(command, i, position[i], v_new);
    }
    if (setup_.stream == hal::CommandKind::euler) command.q = from_euler(command.euler, setup_.euler);
    if (!write_stop_command(command)) return;
    due_ = command;
    for (std::size_t i = 0; i < axes_; ++i) report_.final_command[i] = position[i];
    if (!moving) ++held;
  }
  backend_.stop();
}

// One cycle of a controlled stop, up to the command: wait for the tick, count it, read feedback and
// log. A new stop request since the stop began ends it at once (backend stop()): false.
// The main loop's overrun policy holds here too: a cycle whose deadline has already passed (the
// previous cycle, or the stop's planning in the cycle it began, ran past it) counts an overrun and
// resumes at the first deadline still ahead, the missed ticks counted as skipped. The stop's own
// commands are not skipped: each cycle writes the stop's next one (its motion runs that much
// later), so the commanded motion stays continuous.
bool ControlLoop::next_stop_cycle(int requests_at_start) noexcept {
  if (resume_cycle_) {  // the along-path stop gave this cycle up before writing: it is still due
    resume_cycle_ = false;
    return true;
  }
  ++cycle_;
  if (const std::int64_t now = clock_.now_ns(); now > t0_ns_ + static_cast<std::int64_t>(cycle_) * period_ns_) {
    ++report_.stats.overruns;
    const auto ahead = static_cast<std::uint64_t>((now - t0_ns_) / period_ns_) + 1;
    report_.stats.skipped_ticks += ahead - cycle_;
    cycle_ = ahead;
    progress_.overruns.store(report_.stats.overruns, std::memory_order_relaxed);
  }
  const std::int64_t deadline = t0_ns_ + static_cast<std::int64_t>(cycle_) * period_ns_;
  clock_.sleep_until(deadline);
  const std::int64_t wake = clock_.now_ns();
  report_.stats.wake_latency.record(wake - deadline);
  ++report_.stats.cycles;
  if (stop_requests() > requests_at_start) {
    report_.action = StopAction::immediate;
    backend_.stop();
    return false;
  }
  read_feedback(wake);
  log(cycle_, static_cast<double>(cycle_) * period_s_, LoopPhase::stop, due_);
  return true;
}

// Writes one command of a controlled stop; a write that fails ends the stop at once (backend
// stop()): false.
bool ControlLoop::write_stop_command(const Setpoint& command) noexcept {
  if (backend_.write(cycle_time(clock_.now_ns()), command) == hal::Status::ok) return true;
  report_.action = StopAction::immediate;
  backend_.stop();
  return false;
}

// The rate s goes to 0 along the current path (time_scale.hpp), from the state due; each cycle
// streams the next tick of the scaled plan, as the motion did; once s is 0 (or the plan's end is
// reached: hold) the command rests on the path for the hold time.
// A stop may first coast at its constant rate s (s' = 0, s <= 1: the commanded motion is the path's
// own, scaled by s, so within its limits) to where the source's motion moves to its next piece
// (SetpointSource::next_piece), when braking from there on certified bounds ends sooner than
// braking now: a followed target's correction uses the whole jerk limit and leaves a brake no room,
// its steady motion after it leaves all of it. At most one coast, of at most kMaxCoast.
std::uint64_t ControlLoop::coast_ticks(const TimeScale::Tick& now) const noexcept {
  const double piece = source_.next_piece(now.tau);
  if (!(now.ds == 0.0 && now.dds == 0.0 && now.s > 0.0 && now.s <= 1.0 && piece < source_.duration() &&
        (piece - now.tau) / now.s <= kMaxCoast)) {
    return 0;
  }
  return static_cast<std::uint64_t>(std::ceil((piece - now.tau) / now.s * setup_.rate_hz));
}

ControlLoop::StopPlan ControlLoop::plan_stop_on_path(const TimeScale::Tick& now, double a) const noexcept {
  const double j = setup_.path_limits.max_jerk;
  const auto plan_from = [&](std::uint64_t coast, double tau) {
    const ScaleBounds b =
        scale_bounds(source_, tau, now.s, now.ds, 0.0, a, j, setup_.rate_hz, setup_.path_limits.max_velocity);
    const double brake = profile_of(b, now.s, now.ds, 0.0).duration();
    return StopPlan{b, coast, static_cast<double>(coast) / setup_.rate_hz + brake};
  };
  const StopPlan now_plan = plan_from(0, now.tau);
  const std::uint64_t coast = coast_ticks(now);
  if (coast == 0) return now_plan;
  const StopPlan later = plan_from(coast, scale_.at(due_tick_ + coast).tau);  // as the loop will sample it
  const bool better = later.b.certified && (!now_plan.b.certified || later.total < now_plan.total);
  return better ? later : now_plan;
}

bool ControlLoop::stop_on_path() noexcept {
  const int requests_at_start = stop_requests();
  const TimeScale::Tick now = scale_.at(due_tick_);
  const double a = acceleration_limit();
  const StopPlan plan = plan_stop_on_path(now, a);
  const ScaleBounds& b = plan.b;
  const std::uint64_t brake_tick = due_tick_ + plan.coast;
  // The brake starts from (now.s, now.ds): at once, or after a coast at now.s (s' = 0).
  const ScaleProfile brake = profile_of(b, now.s, now.ds, 0.0);
  if (plan.coast == 0) scale_.retarget(due_tick_, brake);
  report_.stop_ramp_time = plan.total;
  report_.stop_coast_time = static_cast<double>(plan.coast) / setup_.rate_hz;
  const double speed = due_.omega.norm();
  const double along = speed > 0.0 ? due_.omega.dot(due_.alpha) / speed : 0.0;  // d|omega|/dt
  report_.stop_minimal_time = minimal_stop_time(speed, along, a, setup_.path_limits.max_jerk);
  report_.stop_saturated = b.saturated;
  report_.stop_certified = b.certified;
  const double ramp = std::ceil((plan.total + 1.0) * setup_.rate_hz);
  const std::uint64_t last_cycle =
      cycle_ + hold_cycles_ +
      bounds::to_count(ramp, max_cycles_ / 4).value_or(static_cast<std::uint64_t>(max_cycles_ / 4));
  std::uint64_t tick = due_tick_;
  std::uint64_t held = 0;
  while (held < hold_cycles_ && cycle_ < last_cycle) {
    if (!next_stop_cycle(requests_at_start)) return true;
    if (++tick == brake_tick && plan.coast > 0) scale_.retarget(tick, brake);
    const TimeScale::Tick k = scale_.at(tick);
    Setpoint command = source_.at(k.tau, &due_);
    scale_setpoint(command, k);
    if (const int axis = beyond_axis_limit(command); axis >= 0) {
      // The path leads out of an axis's limits: not written; each axis brakes within them from
      // the command due (controlled_stop's per-axis stop), this cycle already counted.
      report_.stop_limited_axis = axis;
      report_.stop_left_path = true;
      resume_cycle_ = true;
      return false;
    }
    if (!write_stop_command(command)) return true;
    due_ = command;
    due_tick_ = tick;
    due_end_ = k.end;
    for (std::size_t i = 0; i < axes_; ++i) report_.final_command[i] = axis_value(due_, i);
    if (k.end || (k.s <= 0.0 && k.ds == 0.0)) ++held;
  }
  backend_.stop();
  return true;
}

void ControlLoop::finish() noexcept {
  progress_.running.store(false, std::memory_order_relaxed);
  auto& r = report_;
  r.final_speed = scale_.at(due_tick_).s;
  r.run_time = r.stats.cycles > 0 ? static_cast<double>(cycle_ + 1) * period_s_ : 0.0;  // skipped ticks included
  if (setup_.log) r.stats.log_dropped = setup_.log->dropped();
  switch (r.reason) {
    case StopReason::none: r.outcome = Outcome::completed; break;
    case StopReason::signal:
    case StopReason::second_signal:
    case StopReason::stop_command: r.outcome = Outcome::interrupted; break;
    case StopReason::activation_failed:
    case StopReason::no_initial_feedback:
    case StopReason::start_mismatch: r.outcome = Outcome::refused; break;
    default: r.outcome = Outcome::aborted; break;
  }
  try {
    r.counters = backend_.counters();
    const std::string axis = r.axis >= 0 ? r.axis_names[static_cast<std::size_t>(r.axis)] : std::string();
    std::ostringstream m;
    m.precision(4);
    switch (r.reason) {
      case StopReason::none: m << "plan completed and settled within the goal tolerance"; break;
      case StopReason::path_tolerance:
        m << "axis " << axis << ": tracking error " << r.value << " rad exceeds the path tolerance " << r.limit
          << " rad at t = " << r.plan_time << " s";
        break;
      case StopReason::goal_tolerance:
        m << "axis " << axis << ": error " << r.value << " rad still above the goal tolerance " << r.limit << " rad "
          << setup_.controller.goal_time << " s after the plan's end";
        break;
      case StopReason::watchdog:
        m << "no fresh feedback for " << setup_.controller.watchdog_cycles
          << " cycles (last read: " << hal::to_string(r.backend_status) << ")";
        break;
      case StopReason::read_error: m << "backend read failed: " << hal::to_string(r.backend_status); break;
      case StopReason::write_error: m << "backend write failed: " << hal::to_string(r.backend_status); break;
      case StopReason::activation_failed: m << "activation failed: " << r.message; break;
      case StopReason::no_initial_feedback:
        m << "no feedback within " << setup_.controller.activation_cycles << " cycles of activation";
        break;
      case StopReason::start_mismatch:
        m << "axis " << axis << ": measured start is " << r.value << " rad from the plan start (tolerance " << r.limit
          << " rad); nothing was commanded";
        break;
      case StopReason::signal: m << "stop requested (SIGINT/SIGTERM)"; break;
      case StopReason::second_signal: m << "second stop request: stopped at once"; break;
      case StopReason::stop_command: m << "stop requested by the target stream"; break;
      case StopReason::target_timeout:
        m << "the target stream was silent for longer than controller.target_timeout";
        break;
      case StopReason::axis_limit:
        m << "axis " << axis << ": the next command " << r.value << " rad is beyond its limit " << r.limit
          << " rad at t = " << r.plan_time << " s; it was not sent";
        break;
    }
    if (r.reason == StopReason::read_error || r.reason == StopReason::write_error || r.reason == StopReason::watchdog) {
      if (const std::string detail = backend_.last_error(); !detail.empty()) m << " (" << detail << ")";
    }
    if (r.reason != StopReason::none && r.action != StopAction::none) m << "; stop: " << to_string(r.action);
    if (r.stop_limited_axis >= 0 && r.stop_left_path) {
      m << " (the path led beyond the limits of axis " << r.axis_names[static_cast<std::size_t>(r.stop_limited_axis)]
        << ": each axis braked within its limits instead)";
    } else if (r.stop_limited_axis >= 0) {
      m << " (axis " << r.axis_names[static_cast<std::size_t>(r.stop_limited_axis)]
        << " braked harder than stop_deceleration to stay within its limits)";
    }
    r.message = m.str();
  } catch (...) {
    // Out of memory while describing the end of the run: the enums still say what happened.
  }
}

}  // namespace rotrax
