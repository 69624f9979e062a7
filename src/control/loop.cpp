// The control loop (rotrax/control/loop.hpp): construction and its checks, the motion phase and
// the goal phase of run(). The stops are in loop_stop.cpp.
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

ControlLoop::ControlLoop(const SetpointSource& source, hal::Backend& backend, Clock& clock, LoopSetup setup)
    : source_(source), backend_(backend), clock_(clock), setup_(std::move(setup)), axes_(setup_.axis_names.size()) {
  const auto& c = setup_.controller;
  require(std::isfinite(setup_.rate_hz) && setup_.rate_hz > 0.0, "rate_hz must be > 0");
  require(std::isfinite(setup_.speed) && setup_.speed > 0.0, "speed must be > 0");
  require(axes_ >= 1 && axes_ <= kMaxAxes,
          "1 to " + std::to_string(kMaxAxes) + " axes expected, got " + std::to_string(axes_));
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
    require(!(setup_.stop_min[i] > setup_.stop_max[i]) && !std::isnan(setup_.stop_min[i]) &&
                !std::isnan(setup_.stop_max[i]),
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
  require(end.has_value(),
          "the plan's duration x rate / speed (" + std::to_string(cycles) + " cycles) is more than the loop can count");
  end_cycle_ = *end;
  scale_ = TimeScale(setup_.rate_hz, setup_.speed, duration, end_cycle_);
  const auto goal = bounds::to_count(std::ceil(c.goal_time * setup_.rate_hz), max_cycles_ / 4);
  const auto hold = bounds::to_count(std::ceil(c.stop_hold_time * setup_.rate_hz), max_cycles_ / 4);
  require(goal && hold && static_cast<double>(*end + *goal + *hold) < max_cycles_ / 2,
          "goal_time or stop_hold_time is too long to count in cycles");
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

// A setpoint never leaves [stop_min, stop_max] (a mount joint's limits): within kAxisLimitSlack
// of a limit the value is clamped onto it (rounding); beyond, the index of the first axis out
// (also for NaN), else -1.
int ControlLoop::beyond_axis_limit(Setpoint& sp) const noexcept {
  bool clamped = false;
  for (std::size_t i = 0; i < axes_; ++i) {
    const double v = axis_value(sp, i);
    const double lo = setup_.stop_min[i], hi = setup_.stop_max[i];
    if (v >= lo && v <= hi) continue;
    const double limit = v < lo ? lo : hi;
    if (!(std::abs(v - limit) <= kAxisLimitSlack)) return static_cast<int>(i);
    set_axis(sp, i, limit, axis_velocity(sp, i));
    clamped = true;
  }
  if (clamped && setup_.stream == hal::CommandKind::euler) sp.q = from_euler(sp.euler, setup_.euler);
  return -1;
}

bool ControlLoop::within_axis_limits(Setpoint& sp, double plan_time) noexcept {
  const int axis = beyond_axis_limit(sp);
  if (axis < 0) return true;
  const double v = axis_value(sp, static_cast<std::size_t>(axis));
  const auto i = static_cast<std::size_t>(axis);
  fault(StopReason::axis_limit, hal::Status::ok, axis, v,
        v < setup_.stop_min[i] ? setup_.stop_min[i] : setup_.stop_max[i]);
  report_.plan_time = plan_time;
  return false;
}

void ControlLoop::change_speed(double target, bool requested) noexcept {
  const TimeScale::Tick now = scale_.at(due_tick_);
  if (now.end || !(target >= 0.0)) return;
  if (!requested) {
    // Only while a change is under way (or waits): at a constant s the triangle bound needs no new budget.
    if (!(pending_.active || now.s != target || now.ds != 0.0)) return;
    ++report_.speed_replans;
  }
  target = std::min(target, bounds::kMaxSpeed);
  const double a = acceleration_limit(), j = setup_.path_limits.max_jerk;
  const ScaleBounds b = scale_bounds(source_, now.tau, now.s, now.ds, target, a, j, setup_.rate_hz,
                                     setup_.path_limits.max_velocity, true);
  pending_.active = false;
  // Not certified from here at a constant rate: coast to the source's next piece (within
  // kMaxCoast) when the change is certified from there.
  if (const std::uint64_t coast = b.certified ? 0 : coast_ticks(now); coast > 0) {
    const double tau = scale_.at(due_tick_ + coast).tau;  // as the loop will sample it
    const ScaleBounds later =
        scale_bounds(source_, tau, now.s, 0.0, target, a, j, setup_.rate_hz, setup_.path_limits.max_velocity, true);
    if (later.certified) {
      pending_ = {true, due_tick_ + coast, target, later};
      if (requested) {
        ++report_.speed_changes;
        ++report_.speed_changes_certified;
      }
      return;
    }
  }
  scale_.retarget(due_tick_, target, b.d_max, b.j_max);
  if (!requested) {
    if (!b.certified) ++report_.speed_replans_uncertified;
    return;
  }
  ++report_.speed_changes;
  if (b.certified) ++report_.speed_changes_certified;
}

int ControlLoop::stop_requests() const noexcept {
  return setup_.stop_requests ? setup_.stop_requests->load(std::memory_order_relaxed) : 0;
}

bool ControlLoop::read_feedback(std::int64_t now_ns) noexcept {
  status_ = backend_.read(cycle_time(now_ns), feedback_);
  fresh_ =
      status_ == hal::Status::ok && feedback_.fresh && (feedback_.stamp_ns == 0 || feedback_.stamp_ns != last_stamp_);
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
  for (std::uint32_t i = 0; !seeded && i < c.activation_cycles && !hard_error(status_) && stop_requests() == 0; ++i) {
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
        fault(StopReason::watchdog, status_, -1, static_cast<double>(stale_run),
              static_cast<double>(c.watchdog_cycles));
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
    if (pending_.active && due_tick_ == pending_.tick) {  // a coasted change starts
      pending_.active = false;
      scale_.retarget(due_tick_, pending_.target, pending_.b.d_max, pending_.b.j_max);
    } else if (pending_.active && due_tick_ > pending_.tick) {
      // Overran past its tick: its bounds were for the stretch from there; planned again from here.
      change_speed(pending_.target, false);
    }
    if (setup_.input != nullptr) {
      const TimeScale::Tick now = scale_.at(due_tick_);
      setup_.input->scale_changing(pending_.active ||
                                   (!now.end && (now.s != scale_.target() || now.ds != 0.0 || now.dds != 0.0)));
      const LoopCommand command = setup_.input->poll(time, due_);
      if (command.stop) {
        fault(command.reason, hal::Status::ok, -1, 0.0, 0.0);
        next = Next::fault;
        break;
      }
      if (command.speed >= 0.0) {
        change_speed(command.speed);
      } else if (command.replanned) {
        change_speed(pending_.active ? pending_.target : scale_.target(), false);
      }
      if (command.finish) scale_.finish_at(due_tick_);
    }

    const TimeScale::Tick tick = scale_.at(cycle_ + 1);
    Setpoint sp = source_.at(tick.tau, &due_);
    scale_setpoint(sp, tick);
    if (!within_axis_limits(sp, tick.tau)) {
      next = Next::fault;
      break;
    }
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

}  // namespace rotrax
