#include "backend/sim_backend.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rotrax::sim {

std::string_view to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::feedback_frozen: return "feedback_frozen";
    case FaultKind::feedback_dropped: return "feedback_dropped";
    case FaultKind::feedback_delayed: return "feedback_delayed";
    case FaultKind::joint_stuck: return "joint_stuck";
    case FaultKind::joint_slowed: return "joint_slowed";
    case FaultKind::write_failure: return "write_failure";
    case FaultKind::disconnect: return "disconnect";
  }
  return "unknown";
}

SimBackend::SimBackend(SimConfig config) : config_(std::move(config)) {
  sim::validate(config_.servo);
  for (const auto& f : config_.faults) validate_fault(f);
}

bool SimBackend::accepts(hal::CommandKind kind) const noexcept {
  return kind == hal::CommandKind::joints || kind == hal::CommandKind::euler;
}

void SimBackend::validate_fault(const Fault& f) const {
  const std::string name(to_string(f.kind));
  if (f.kind == FaultKind::feedback_delayed && (f.delay_cycles < 1 || f.delay_cycles > 100'000)) {
    throw std::invalid_argument(name + ": delay_cycles must be in 1..100000");
  }
  if (f.kind == FaultKind::joint_slowed && !(f.factor > 0.0 && f.factor < 1.0)) {
    throw std::invalid_argument(name + ": factor must be in (0, 1)");
  }
  if (f.kind == FaultKind::write_failure && (f.status == hal::Status::ok || f.status == hal::Status::no_data)) {
    throw std::invalid_argument(name + ": status must be an error");
  }
  if (f.axis < -1 || (configured_ && f.axis >= static_cast<int>(axes_))) {
    throw std::invalid_argument(name + ": axis " + std::to_string(f.axis) + " out of range");
  }
}

void SimBackend::inject(const Fault& fault) {
  if (enabled_) throw std::invalid_argument("sim: faults are injected before activate()");
  validate_fault(fault);
  config_.faults.push_back(fault);
  if (configured_ && fault.kind == FaultKind::feedback_delayed) {
    history_.resize(std::max<std::size_t>(history_.size(), fault.delay_cycles + 1));
  }
}

void SimBackend::validate(const hal::BackendSetup& setup) const {
  if (!accepts(setup.stream)) {
    throw hal::BackendError("sim: cannot stream " + std::string(hal::to_string(setup.stream)) +
                            " setpoints (accepts joints, euler)");
  }
  if (setup.axis_names.empty() || setup.axis_names.size() > kMaxAxes) {
    throw hal::BackendError("sim: 1 to " + std::to_string(kMaxAxes) + " axes expected");
  }
  if (!(setup.period_s > 0.0) || !std::isfinite(setup.period_s)) throw hal::BackendError("sim: period must be > 0");
  const std::size_t axes = setup.axis_names.size();
  if (!config_.initial_position.empty() && config_.initial_position.size() != axes) {
    throw hal::BackendError("sim: initial_position has " + std::to_string(config_.initial_position.size()) +
                            " values for " + std::to_string(axes) + " axes");
  }
}

void SimBackend::configure(const hal::BackendSetup& setup) {
  validate(setup);
  const std::size_t axes = setup.axis_names.size();
  setup_ = setup;
  axes_ = axes;
  period_ns_ = std::max<std::int64_t>(1, std::llround(setup.period_s * 1e9));
  servos_.clear();
  for (std::size_t i = 0; i < axes_; ++i) {
    ServoParams p = config_.servo;
    p.seed = config_.servo.seed + i;
    servos_.emplace_back(p);
  }
  configured_ = true;
  std::size_t depth = 1;
  for (const auto& f : config_.faults) {
    try {
      validate_fault(f);
    } catch (const std::invalid_argument& e) {
      throw hal::BackendError(std::string("sim: ") + e.what());
    }
    if (f.kind == FaultKind::feedback_delayed) depth = std::max<std::size_t>(depth, f.delay_cycles + 1);
  }
  history_.assign(depth, Sample{});
}

void SimBackend::activate() {
  if (!configured_) throw hal::BackendError("sim: activate() before configure()");
  for (std::size_t i = 0; i < axes_; ++i) {
    const double p0 = config_.initial_position.empty() ? 0.0 : config_.initial_position[i];
    servos_[i].reset(p0);
  }
  cycle_ = 0;
  frozen_taken_ = false;
  last_read_stamp_ = -1;
  Sample now;
  measure_into(now);
  std::fill(history_.begin(), history_.end(), now);
  enabled_ = true;
  stopped_ = false;
  clock_seeded_ = false;
}

bool SimBackend::any_active(FaultKind kind) const noexcept {
  return std::any_of(config_.faults.begin(), config_.faults.end(),
                     [&](const Fault& f) { return f.kind == kind && f.active(cycle_); });
}

void SimBackend::measure_into(Sample& s) const noexcept {
  // Stamp: the end of the current sim cycle, so every step gives a new, increasing stamp.
  s.stamp_ns = static_cast<std::int64_t>(cycle_ + 1) * period_ns_;
  for (std::size_t i = 0; i < axes_; ++i) {
    s.position[i] = servos_[i].measured_position();
    s.velocity[i] = servos_[i].measured_velocity();
  }
}

void SimBackend::seed_clock(std::int64_t now_ns) noexcept {
  if (clock_seeded_) return;
  stepped_to_ns_ = now_ns;
  clock_seeded_ = true;
}

hal::Status SimBackend::read(const hal::CycleTime& time, hal::Feedback& out) noexcept {
  out.fresh = false;
  if (!enabled_) return hal::Status::not_active;
  seed_clock(time.now_ns);
  if (any_active(FaultKind::disconnect)) {
    ++disconnected_calls_;
    return hal::Status::disconnected;
  }
  ++reads_;
  if (any_active(FaultKind::feedback_dropped)) {
    ++dropped_reads_;
    return hal::Status::no_data;
  }
  Sample s;
  if (any_active(FaultKind::feedback_frozen)) {
    if (!frozen_taken_) {
      measure_into(frozen_);
      frozen_taken_ = true;
    }
    ++frozen_reads_;
    s = frozen_;
  } else {
    frozen_taken_ = false;
    std::uint32_t delay = 0;
    for (const auto& f : config_.faults) {
      if (f.kind == FaultKind::feedback_delayed && f.active(cycle_)) delay = std::max(delay, f.delay_cycles);
    }
    if (delay > 0) {
      ++delayed_reads_;
      const std::uint64_t from = cycle_ >= delay ? cycle_ - delay : 0;
      s = history_[from % history_.size()];
    } else {
      measure_into(s);
    }
  }
  out.stamp_ns = s.stamp_ns;
  out.fresh = s.stamp_ns != last_read_stamp_;
  last_read_stamp_ = s.stamp_ns;
  out.axis_count = static_cast<std::uint8_t>(axes_);
  out.position = s.position;
  out.velocity = s.velocity;
  out.fault_code = 0;
  return hal::Status::ok;
}

hal::Status SimBackend::write(const hal::CycleTime& time, const Setpoint& sp) noexcept {
  if (!enabled_ || stopped_) return hal::Status::not_active;
  if (any_active(FaultKind::disconnect)) {
    ++disconnected_calls_;
    return hal::Status::disconnected;
  }
  hal::Status result = hal::Status::ok;
  for (const auto& f : config_.faults) {
    if (f.kind == FaultKind::write_failure && f.active(cycle_)) result = f.status;
  }
  const double dt = setup_.period_s;
  {
    // Whole periods that passed beyond the one simulated at the previous write: the axes kept
    // following the previous command meanwhile (bounded to 10 s of catch-up).
    const std::int64_t now = time.now_ns;
    seed_clock(now);
    const std::int64_t behind = std::min<std::int64_t>((now - stepped_to_ns_) / period_ns_, std::llround(10.0 / dt));
    for (std::int64_t k = 0; k < behind; ++k) {
      for (auto& servo : servos_) servo.step(dt);
    }
    stepped_to_ns_ = std::max(stepped_to_ns_, now) + period_ns_;
  }
  for (std::size_t i = 0; i < axes_; ++i) {
    double factor = 1.0;
    for (const auto& f : config_.faults) {
      if (!f.active(cycle_) || (f.axis != -1 && f.axis != static_cast<int>(i))) continue;
      if (f.kind == FaultKind::joint_stuck) factor = 0.0;
      if (f.kind == FaultKind::joint_slowed) factor = std::min(factor, f.factor);
    }
    servos_[i].set_speed_factor(factor);
    if (result == hal::Status::ok) {
      if (setup_.stream == hal::CommandKind::joints) {
        servos_[i].command(sp.joint_pos[i], sp.joint_vel[i]);
      } else {
        const auto axis = static_cast<Eigen::Index>(i);
        servos_[i].command(sp.euler[axis], sp.euler_vel[axis]);
      }
    }
    servos_[i].step(dt);
  }
  ++cycle_;
  ++writes_;
  measure_into(history_[cycle_ % history_.size()]);
  if (result != hal::Status::ok) ++write_failures_;
  return result;
}

void SimBackend::stop() noexcept {
  if (!enabled_ || stopped_) return;
  stopped_ = true;
  // Quick stop: hold where the axis is and let it come to rest within its limits (at most 10 s
  // of simulated time).
  const double dt = setup_.period_s;
  const auto max_steps = static_cast<std::uint64_t>(std::ceil(10.0 / dt));
  for (std::size_t i = 0; i < axes_; ++i) {
    for (std::uint64_t k = 0; k < max_steps && std::abs(servos_[i].velocity()) > 1e-9; ++k) {
      servos_[i].hold();
      servos_[i].step(dt);
    }
    servos_[i].command(servos_[i].position(), 0.0);
  }
}

void SimBackend::deactivate() noexcept {
  stop();
  enabled_ = false;
}

std::vector<std::pair<std::string, double>> SimBackend::counters() const {
  return {{"sim_cycles", static_cast<double>(cycle_)},
          {"reads", static_cast<double>(reads_)},
          {"writes", static_cast<double>(writes_)},
          {"write_failures", static_cast<double>(write_failures_)},
          {"feedback_dropped", static_cast<double>(dropped_reads_)},
          {"feedback_frozen", static_cast<double>(frozen_reads_)},
          {"feedback_delayed", static_cast<double>(delayed_reads_)},
          {"disconnected_calls", static_cast<double>(disconnected_calls_)}};
}

}  // namespace rotrax::sim
