#include "rotrax/control/loop.hpp"

#include "rotrax/plan/bounds.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

namespace rotrax {

namespace {

bool hard_error(hal::Status s) noexcept {
  return s != hal::Status::ok && s != hal::Status::no_data && s != hal::Status::timeout;
}
// Nothing can be streamed any more: go straight to stop().
bool gone(hal::Status s) noexcept { return s == hal::Status::disconnected || s == hal::Status::not_active; }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("control loop: " + what);
}

}  // namespace

std::string_view to_string(Outcome o) noexcept {
  switch (o) {
    case Outcome::completed: return "completed";
    case Outcome::aborted: return "aborted";
    case Outcome::interrupted: return "interrupted";
    case Outcome::refused: return "refused";
  }
  return "unknown";
}

std::string_view to_string(StopReason r) noexcept {
  switch (r) {
    case StopReason::none: return "none";
    case StopReason::path_tolerance: return "path_tolerance";
    case StopReason::goal_tolerance: return "goal_tolerance";
    case StopReason::watchdog: return "watchdog";
    case StopReason::read_error: return "read_error";
    case StopReason::write_error: return "write_error";
    case StopReason::activation_failed: return "activation_failed";
    case StopReason::no_initial_feedback: return "no_initial_feedback";
    case StopReason::start_mismatch: return "start_mismatch";
    case StopReason::signal: return "signal";
    case StopReason::second_signal: return "second_signal";
    case StopReason::stop_command: return "stop_command";
    case StopReason::target_timeout: return "target_timeout";
  }
  return "unknown";
}

std::string_view to_string(StopAction a) noexcept {
  switch (a) {
    case StopAction::none: return "none";
    case StopAction::held: return "held";
    case StopAction::decelerated: return "decelerated";
    case StopAction::immediate: return "immediate";
  }
  return "unknown";
}

ControlLoop::ControlLoop(const SetpointSource& source, hal::Backend& backend, Clock& clock, LoopSetup setup)
    : source_(source), backend_(backend), clock_(clock), setup_(std::move(setup)), axes_(setup_.axis_names.size()) {
  const auto& c = setup_.controller;
  require(std::isfinite(setup_.rate_hz) && setup_.rate_hz > 0.0, "rate_hz must be > 0");
  require(std::isfinite(setup_.speed) && setup_.speed > 0.0, "speed must be > 0");
  require(axes_ >= 1 && axes_ <= kMaxAxes, "1 to " + std::to_string(kMaxAxes) + " axes expected, got " +
                                               std::to_string(axes_));
  require(setup_.stream == hal::CommandKind::joints || axes_ == 3, "Euler streams have 3 axes");
  require(c.watchdog_cycles >= 1, "watchdog_cycles must be >= 1");
  require(std::isfinite(c.goal_time) && c.goal_time >= 0.0, "goal_time must be >= 0");
  require(std::isfinite(c.stop_deceleration) && c.stop_deceleration > 0.0, "stop_deceleration must be > 0");
  require(std::isfinite(c.stop_hold_time) && c.stop_hold_time >= 0.0, "stop_hold_time must be >= 0");
  const PathLimits& pl = setup_.path_limits;
  require(std::isfinite(pl.max_velocity) && pl.max_velocity >= 0.0 && std::isfinite(pl.max_acceleration) &&
              pl.max_acceleration >= 0.0 && std::isfinite(pl.max_jerk) && pl.max_jerk >= 0.0,
          "path limits must be finite and >= 0");
  for (std::size_t i = 0; i < axes_; ++i) {
    require(!(setup_.stop_min[i] > setup_.stop_max[i]) && !std::isnan(setup_.stop_min[i]) && !std::isnan(setup_.stop_max[i]),
            "stop limits must be an interval [min, max]");
    require(std::isfinite(c.path_tolerance[i]) && c.path_tolerance[i] >= 0.0, "path tolerance must be >= 0");
    require(std::isfinite(c.goal_tolerance[i]) && c.goal_tolerance[i] > 0.0, "goal tolerance must be > 0");
    require(std::isfinite(c.start_tolerance[i]) && c.start_tolerance[i] > 0.0, "start tolerance must be > 0");
  }
  const double duration = source_.duration();
  require(std::isfinite(duration) && duration >= 0.0, "the plan's duration must be finite and >= 0");
  if (!backend_.accepts(setup_.stream)) {
    throw hal::BackendError("backend '" + std::string(backend_.type()) + "' cannot stream " +
                            std::string(hal::to_string(setup_.stream)) + " setpoints");
  }

  period_s_ = 1.0 / setup_.rate_hz;
  require(1e9 / setup_.rate_hz <= 1e15, "rate_hz must be >= 1e-6 Hz");
  period_ns_ = std::max<std::int64_t>(1, std::llround(1e9 / setup_.rate_hz));
  // Every cycle count below is converted from a double through bounds::to_count (a cast of an
  // out-of-range double is undefined, and reported "completed" with --speed 1e-17): the largest
  // cycle any deadline t0 + cycle * period can reach must fit an int64 with room to spare.
  max_cycles_ = 1e18 / static_cast<double>(period_ns_);
  // The first cycle whose plan time reaches the end: ceil(duration * rate / speed), with a
  // relative guard so that an exact multiple does not round up by one ulp.
  const double cycles = duration * setup_.rate_hz / setup_.speed;
  const auto end = bounds::to_count(std::ceil(cycles * (1.0 - 1e-12)), max_cycles_);
  require(end.has_value(), "the plan's duration x rate / speed (" + std::to_string(cycles) +
                               " cycles) is more than the loop can count");
  end_cycle_ = *end;
  scale_ = TimeScale(setup_.rate_hz, setup_.speed, duration, end_cycle_);
  const auto goal = bounds::to_count(std::ceil(c.goal_time * setup_.rate_hz), max_cycles_ / 4);
  const auto hold = bounds::to_count(std::ceil(c.stop_hold_time * setup_.rate_hz), max_cycles_ / 4);
  require(goal && hold && static_cast<double>(*end + *goal + *hold) < max_cycles_ / 2, "goal_time or stop_hold_time is too long to count in cycles");
  goal_cycles_ = *goal;
  hold_cycles_ = std::max<std::uint64_t>(1, *hold);

  backend_.configure(hal::BackendSetup{setup_.stream, setup_.axis_names, period_s_});

  report_.axis_names = setup_.axis_names;
  report_.plan_duration = duration;
  report_.stats.tracking.axes = axes_;
}

double ControlLoop::axis_value(const Setpoint& sp, std::size_t i) const noexcept {
  return setup_.stream == hal::CommandKind::joints ? sp.joint_pos[i] : sp.euler[static_cast<Eigen::Index>(i)];
}

double ControlLoop::axis_velocity(const Setpoint& sp, std::size_t i) const noexcept {
  return setup_.stream == hal::CommandKind::joints ? sp.joint_vel[i] : sp.euler_vel[static_cast<Eigen::Index>(i)];
}

void ControlLoop::set_axis(Setpoint& sp, std::size_t i, double value, double velocity) const noexcept {
  if (setup_.stream == hal::CommandKind::joints) {
    sp.joint_pos[i] = value;
    sp.joint_vel[i] = velocity;
  } else {
    sp.euler[static_cast<Eigen::Index>(i)] = value;
    sp.euler_vel[static_cast<Eigen::Index>(i)] = velocity;
  }
}

double ControlLoop::acceleration_limit() const noexcept {
  return setup_.path_limits.max_acceleration > 0.0 ? setup_.path_limits.max_acceleration
                                                   : setup_.controller.stop_deceleration;
}

void ControlLoop::change_speed(double target) noexcept {
  const TimeScale::Tick now = scale_.at(due_tick_);
  if (now.end || !(target >= 0.0)) return;
  target = std::min(target, bounds::kMaxSpeed);
  const ScaleBounds b = scale_bounds(source_, now.tau, now.s, target, acceleration_limit(), setup_.path_limits.max_jerk,
                                     setup_.rate_hz);
  scale_.retarget(due_tick_, target, b.d_max, b.j_max);
  ++report_.speed_changes;
}

int ControlLoop::stop_requests() const noexcept {
  return setup_.stop_requests ? setup_.stop_requests->load(std::memory_order_relaxed) : 0;
}

bool ControlLoop::read_feedback(std::int64_t now_ns) noexcept {
  status_ = backend_.read(cycle_time(now_ns), feedback_);
  fresh_ = status_ == hal::Status::ok && feedback_.fresh &&
           (feedback_.stamp_ns == 0 || feedback_.stamp_ns != last_stamp_);
  if (fresh_) {
    last_stamp_ = feedback_.stamp_ns;
    for (std::size_t i = 0; i < axes_; ++i) report_.final_position[i] = feedback_.position[i];
  }
  return fresh_;
}

void ControlLoop::log(std::uint64_t cycle, double time, LoopPhase phase, const Setpoint& due) noexcept {
  if (setup_.log == nullptr) return;
  LogRecord r;
  r.cycle = cycle;
  r.time = time;
  r.phase = phase;
  r.fresh = fresh_;
  r.axes = static_cast<std::uint8_t>(axes_);
  r.setpoint = due;
  for (std::size_t i = 0; i < axes_; ++i) {
    r.command[i] = axis_value(due, i);
    r.position[i] = report_.final_position[i];
    r.velocity[i] = feedback_.velocity[i];
    r.error[i] = r.command[i] - r.position[i];
  }
  setup_.log->push(r);
}

void ControlLoop::fault(StopReason reason, hal::Status status, int axis, double value, double limit) noexcept {
  if (report_.reason != StopReason::none) return;  // the first cause is the one reported
  report_.reason = reason;
  report_.backend_status = status;
  report_.axis = axis;
  report_.value = value;
  report_.limit = limit;
  report_.stop_cycle = cycle_;
  report_.stop_time = static_cast<double>(cycle_) * period_s_;
  report_.plan_time = due_.t;
}

RunReport ControlLoop::run() {
  const auto& c = setup_.controller;
  report_.realtime = apply_realtime(c.realtime);
  progress_.running.store(true, std::memory_order_release);

  try {
    backend_.activate();
  } catch (const std::exception& e) {
    fault(StopReason::activation_failed, hal::Status::ok, -1, 0.0, 0.0);
    report_.message = e.what();
    backend_.deactivate();
    finish();
    return report_;
  }

  // First fresh feedback: poll once per period for at most activation_cycles periods.
  deadline_ns_ = clock_.now_ns();
  bool seeded = read_feedback(deadline_ns_);
  for (std::uint32_t i = 0; !seeded && i < c.activation_cycles && !hard_error(status_) && stop_requests() == 0;
       ++i) {
    deadline_ns_ += period_ns_;
    clock_.sleep_until(deadline_ns_);
    seeded = read_feedback(clock_.now_ns());
  }
  due_ = source_.at(0.0, nullptr);
  if (!seeded) {
    if (stop_requests() > 0) {
      fault(StopReason::signal, status_, -1, 0.0, 0.0);
    } else {
      fault(hard_error(status_) ? StopReason::read_error : StopReason::no_initial_feedback, status_, -1, 0.0, 0.0);
    }
    backend_.stop();
    backend_.deactivate();
    finish();
    return report_;
  }
  // Seed: the command held so far is the measured position. Refuse a start too far from the plan.
  for (std::size_t i = 0; i < axes_; ++i) {
    report_.final_command[i] = feedback_.position[i];
    const double e = axis_value(due_, i) - feedback_.position[i];
    if (std::abs(e) > c.start_tolerance[i]) {
      fault(StopReason::start_mismatch, hal::Status::ok, static_cast<int>(i), e, c.start_tolerance[i]);
      backend_.stop();
      backend_.deactivate();
      finish();
      return report_;
    }
  }
  due_tick_ = 0;
  due_end_ = scale_.at(0).end;

  t0_ns_ = deadline_ns_ + period_ns_;
  const std::uint64_t goal_cycles = goal_cycles_;  // real time
  std::uint64_t goal_start = 0;  // first cycle of the goal phase (end_cycle_ unless ticks were skipped)
  bool in_goal = false;
  std::uint32_t stale_run = 0;
  Next next = Next::keep_going;
  for (cycle_ = 0; next == Next::keep_going;) {
    const std::int64_t deadline = t0_ns_ + static_cast<std::int64_t>(cycle_) * period_ns_;
    clock_.sleep_until(deadline);
    const std::int64_t wake = clock_.now_ns();
    auto& stats = report_.stats;
    stats.wake_latency.record(wake - deadline);
    ++stats.cycles;
    const double time = static_cast<double>(cycle_) * period_s_;
    // The phase follows the command in force, not the clock: after skipped ticks the cycle can be
    // past end_cycle_ while due_ is still a setpoint short of the end.
    const LoopPhase phase = due_end_ ? LoopPhase::goal : LoopPhase::motion;
    if (phase == LoopPhase::goal && !in_goal) {
      in_goal = true;
      goal_start = cycle_;
    }

    const int requests = stop_requests();
    read_feedback(wake);
    double worst = 0.0;
    if (requests > 0) {
      fault(requests >= 2 ? StopReason::second_signal : StopReason::signal, hal::Status::ok, -1, 0.0, 0.0);
      next = requests >= 2 ? Next::immediate : Next::fault;
    } else if (hard_error(status_)) {
      fault(StopReason::read_error, status_, -1, 0.0, 0.0);
      next = gone(status_) ? Next::immediate : Next::fault;
    } else if (!fresh_) {
      ++stats.stale_feedback;
      if (++stale_run >= c.watchdog_cycles) {
        fault(StopReason::watchdog, status_, -1, static_cast<double>(stale_run), static_cast<double>(c.watchdog_cycles));
        next = Next::fault;
      }
    } else {
      stale_run = 0;
      bool settled = true;
      for (std::size_t i = 0; i < axes_; ++i) {
        error_[i] = axis_value(due_, i) - feedback_.position[i];
        const double e = std::abs(error_[i]);
        worst = std::max(worst, e);
        if (c.path_tolerance[i] > 0.0 && e > c.path_tolerance[i] && next == Next::keep_going) {
          fault(StopReason::path_tolerance, hal::Status::ok, static_cast<int>(i), error_[i], c.path_tolerance[i]);
          next = Next::fault;
        }
        settled = settled && e <= c.goal_tolerance[i];
      }
      stats.tracking.record(error_);
      if (next == Next::keep_going && phase == LoopPhase::goal && settled) next = Next::done;
    }
    if (next == Next::keep_going && phase == LoopPhase::goal && cycle_ - goal_start >= goal_cycles) {
      int axis = 0;
      for (std::size_t i = 0; i < axes_; ++i) {
        if (std::abs(error_[i]) - c.goal_tolerance[i] > std::abs(error_[axis]) - c.goal_tolerance[axis]) {
          axis = static_cast<int>(i);
        }
      }
      fault(StopReason::goal_tolerance, status_, axis, error_[axis], c.goal_tolerance[axis]);
      next = Next::fault;
    }
    log(cycle_, time, phase, due_);
    progress_.cycle.store(cycle_, std::memory_order_relaxed);
    progress_.plan_time.store(due_.t, std::memory_order_relaxed);
    progress_.error.store(worst, std::memory_order_relaxed);
    if (next != Next::keep_going) break;
    if (setup_.input != nullptr) {
      const LoopCommand command = setup_.input->poll(time, due_);
      if (command.stop) {
        fault(command.reason, hal::Status::ok, -1, 0.0, 0.0);
        next = Next::fault;
        break;
      }
      if (command.speed >= 0.0) change_speed(command.speed);
      if (command.finish) scale_.finish_at(due_tick_);
    }

    const TimeScale::Tick tick = scale_.at(cycle_ + 1);
    Setpoint sp = source_.at(tick.tau, &due_);
    scale_setpoint(sp, tick);
    const hal::Status written = backend_.write(cycle_time(clock_.now_ns()), sp);
    if (written != hal::Status::ok) {
      fault(StopReason::write_error, written, -1, 0.0, 0.0);
      next = Next::immediate;
      break;
    }
    due_ = sp;
    due_tick_ = cycle_ + 1;
    due_end_ = tick.end;
    for (std::size_t i = 0; i < axes_; ++i) report_.final_command[i] = axis_value(due_, i);
    stats.compute.record(clock_.now_ns() - wake);

    // Overrun policy: if the next deadline has passed, resume at the first deadline still ahead,
    // skipping the missed ticks (their setpoints are never streamed, no cycle runs late on purpose).
    ++cycle_;
    const std::int64_t now = clock_.now_ns();
    if (now > t0_ns_ + static_cast<std::int64_t>(cycle_) * period_ns_) {
      ++stats.overruns;
      const auto ahead = static_cast<std::uint64_t>((now - t0_ns_) / period_ns_) + 1;
      stats.skipped_ticks += ahead - cycle_;
      cycle_ = ahead;
      progress_.overruns.store(stats.overruns, std::memory_order_relaxed);
    }
  }

  if (next == Next::fault) {
    controlled_stop();
  } else {
    if (next == Next::immediate) report_.action = StopAction::immediate;
    backend_.stop();
  }
  backend_.deactivate();
  finish();
  return report_;
}

void ControlLoop::controlled_stop() noexcept {
  const auto& c = setup_.controller;
  // Past the plan's end there is no path to follow: ramping down the end's velocity (non-zero
  // with `ends: lecture`) would drive past the end point, so the stop holds it instead.
  const bool past_end = due_end_;
  const bool decelerate = c.stop_policy == StopPolicy::decelerate && !past_end;
  report_.action = decelerate ? StopAction::decelerated : StopAction::held;
  if (decelerate && setup_.stop_along_path) {
    stop_on_path();
    return;
  }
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
      cycle_ + hold_cycles + bounds::to_count(ramp, max_cycles_ / 4).value_or(static_cast<std::uint64_t>(max_cycles_ / 4));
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
    const hal::Status written = backend_.write(cycle_time(clock_.now_ns()), command);
    if (written != hal::Status::ok) {
      report_.action = StopAction::immediate;
      backend_.stop();
      return;
    }
    due_ = command;
    for (std::size_t i = 0; i < axes_; ++i) report_.final_command[i] = position[i];
    if (!moving) ++held;
  }
  backend_.stop();
}

// One cycle of a controlled stop, up to the command: wait for the tick, count it, read feedback and
// log. A new stop request since the stop began ends it at once (backend stop()): false.
bool ControlLoop::next_stop_cycle(int requests_at_start) noexcept {
  ++cycle_;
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

// The rate s goes to 0 along the current path (time_scale.hpp), from the state due; each cycle
// streams the next tick of the scaled plan, as the motion did; once s is 0 (or the plan's end is
// reached: hold) the command rests on the path for the hold time.
void ControlLoop::stop_on_path() noexcept {
  const int requests_at_start = stop_requests();
  const TimeScale::Tick now = scale_.at(due_tick_);
  const double a = acceleration_limit();
  const ScaleBounds b = scale_bounds(source_, now.tau, now.s, 0.0, a, setup_.path_limits.max_jerk, setup_.rate_hz);
  scale_.retarget(due_tick_, 0.0, b.d_max, b.j_max);
  report_.stop_ramp_time = scale_.change_duration();
  report_.stop_minimal_time = minimal_stop_time(due_.omega.norm(), a, setup_.path_limits.max_jerk);
  report_.stop_saturated = b.saturated;
  const double ramp = std::ceil((scale_.change_duration() + 1.0) * setup_.rate_hz);
  const std::uint64_t last_cycle =
      cycle_ + hold_cycles_ + bounds::to_count(ramp, max_cycles_ / 4).value_or(static_cast<std::uint64_t>(max_cycles_ / 4));
  std::uint64_t tick = due_tick_;
  std::uint64_t held = 0;
  while (held < hold_cycles_ && cycle_ < last_cycle) {
    if (!next_stop_cycle(requests_at_start)) return;
    const TimeScale::Tick k = scale_.at(++tick);
    Setpoint command = source_.at(k.tau, &due_);
    scale_setpoint(command, k);
    const hal::Status written = backend_.write(cycle_time(clock_.now_ns()), command);
    if (written != hal::Status::ok) {
      report_.action = StopAction::immediate;
      backend_.stop();
      return;
    }
    due_ = command;
    due_tick_ = tick;
    due_end_ = k.end;
    for (std::size_t i = 0; i < axes_; ++i) report_.final_command[i] = axis_value(due_, i);
    if (k.end || (k.s <= 0.0 && k.ds == 0.0)) ++held;
  }
  backend_.stop();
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
        m << "axis " << axis << ": error " << r.value << " rad still above the goal tolerance " << r.limit
          << " rad " << setup_.controller.goal_time << " s after the plan's end";
        break;
      case StopReason::watchdog:
        m << "no fresh feedback for " << setup_.controller.watchdog_cycles << " cycles (last read: "
          << hal::to_string(r.backend_status) << ")";
        break;
      case StopReason::read_error: m << "backend read failed: " << hal::to_string(r.backend_status); break;
      case StopReason::write_error: m << "backend write failed: " << hal::to_string(r.backend_status); break;
      case StopReason::activation_failed: m << "activation failed: " << r.message; break;
      case StopReason::no_initial_feedback:
        m << "no feedback within " << setup_.controller.activation_cycles << " cycles of activation";
        break;
      case StopReason::start_mismatch:
        m << "axis " << axis << ": measured start is " << r.value << " rad from the plan start (tolerance "
          << r.limit << " rad); nothing was commanded";
        break;
      case StopReason::signal: m << "stop requested (SIGINT/SIGTERM)"; break;
      case StopReason::second_signal: m << "second stop request: stopped at once"; break;
      case StopReason::stop_command: m << "stop requested by the target stream"; break;
      case StopReason::target_timeout:
        m << "the target stream was silent for longer than controller.target_timeout";
        break;
    }
    if (r.reason == StopReason::read_error || r.reason == StopReason::write_error || r.reason == StopReason::watchdog) {
      if (const std::string detail = backend_.last_error(); !detail.empty()) m << " (" << detail << ")";
    }
    if (r.reason != StopReason::none && r.action != StopAction::none) m << "; stop: " << to_string(r.action);
    if (r.stop_limited_axis >= 0) {
      m << " (axis " << r.axis_names[static_cast<std::size_t>(r.stop_limited_axis)]
        << " braked harder than stop_deceleration to stay within its limits)";
    }
    r.message = m.str();
  } catch (...) {
    // Out of memory while describing the end of the run: the enums still say what happened.
  }
}

}  // namespace rotrax
