// The Modbus backend's lifecycle and cyclic calls: configure, activate (fault reset, enable at
// the measured position), the mode state machine of read/write/stop (following, holding, held
// after a reconnect) and the counters. The link (transactions, resync, backoff, reconnect) is in
// link.cpp, the feedback health checks and fault text in health.cpp, validation in validate.cpp.
#include "rotrax/modbus/backend.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "backend_private.hpp"
#include "rotrax/modbus/errors.hpp"

namespace rotrax::modbus {

using detail::link_name;
using detail::set_timeout;
using detail::transactions_per_cycle;

ModbusBackend::ModbusBackend(ModbusConfig cfg) : cfg_(std::move(cfg)) { modbus::validate(cfg_); }

ModbusBackend::~ModbusBackend() { deactivate(); }

bool ModbusBackend::accepts(hal::CommandKind kind) const noexcept {
  return kind == hal::CommandKind::joints || kind == hal::CommandKind::euler;
}

void ModbusBackend::validate(const hal::BackendSetup& setup) const {
  if (!accepts(setup.stream)) {
    throw hal::BackendError("modbus: cannot stream " + std::string(hal::to_string(setup.stream)) +
                            " (joints or euler)");
  }
  modbus::validate(cfg_, setup);  // the register layout and the RTU link's capacity (validate.cpp)
}

void ModbusBackend::configure(const hal::BackendSetup& setup) {
  if (active_) throw hal::BackendError("modbus: configure() while active");
  validate(setup);
  const std::size_t n = setup.axis_names.size();
  std::vector<AxisScaling> axes = cfg_.axes.empty() ? std::vector<AxisScaling>(n) : cfg_.axes;
  codec_.emplace(cfg_.map, axes, cfg_.word_order);  // validate() built this layout already
  const double k = static_cast<double>(transactions_per_cycle(cfg_));
  response_timeout_s_ = cfg_.response_timeout_s > 0.0 ? cfg_.response_timeout_s : 0.8 * setup.period_s / k;
  const double wd = cfg_.watchdog_ms > 0 ? cfg_.watchdog_ms : std::max(100.0, std::ceil(10.0 * setup.period_s * 1e3));
  watchdog_ms_ = static_cast<std::uint16_t>(std::min(wd, 65535.0));
  setup_ = setup;
  if (!ctx_) ctx_ = std::make_unique<Context>();
  if (ctx_->mb == nullptr) {
    ctx_->mb = cfg_.transport == Transport::tcp
                   ? modbus_new_tcp(cfg_.host.c_str(), cfg_.port)
                   : modbus_new_rtu(cfg_.device.c_str(), static_cast<int>(cfg_.serial.baud), cfg_.serial.parity,
                                    cfg_.serial.data_bits, cfg_.serial.stop_bits);
    if (ctx_->mb == nullptr) {
      throw hal::BackendError("modbus: cannot create a context for " + link_name(cfg_) + ": " + modbus_strerror(errno));
    }
  }
  modbus_t* mb = ctx_->mb;
  modbus_set_slave(mb, cfg_.unit_id);
  modbus_set_error_recovery(mb, MODBUS_ERROR_RECOVERY_NONE);  // reconnects are ours
  set_timeout(modbus_set_response_timeout, mb, response_timeout_s_);
  // Byte timeout: the gap allowed inside one reply. TCP delivers a reply in one segment; on a
  // serial line allow ten characters (a USB adapter's latency), at least 1 ms.
  const double byte_timeout = cfg_.transport == Transport::tcp
                                  ? response_timeout_s_
                                  : std::min(response_timeout_s_, std::max(1e-3, 10.0 * rtu_char_time(cfg_.serial)));
  set_timeout(modbus_set_byte_timeout, mb, byte_timeout);
}

std::int64_t ModbusBackend::now_ns() const noexcept {
  // The loop's clock as read()/write() were given it (hal::CycleTime), so backoff, feedback
  // stamps, the frozen-feedback spell and the connect deadline run on the loop's time, real or
  // manual. Before the first cycle (activate) there is none: the monotonic clock.
  if (have_cycle_time_) return cycle_now_ns_;
  return wall_ns();
}

std::int64_t ModbusBackend::wall_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void ModbusBackend::hold_at_measured() noexcept {
  cmd_.controlword = kControlHold;
  cmd_.mode = kModePosition;
  cmd_.watchdog_ms = watchdog_ms_;
  cmd_.sequence = ++seq_;
  for (std::size_t i = 0; i < codec_->axis_count(); ++i) {
    cmd_.position[i] = state_.position[i];
    cmd_.velocity[i] = 0.0;
  }
  (void)codec_->encode(cmd_, tx_);
}

void ModbusBackend::activate() {
  if (!codec_) throw hal::BackendError("modbus: activate() before configure()");
  if (active_) return;
  // Activation is not real-time: its transactions get the enable timeout, the cycles the budget.
  set_timeout(modbus_set_response_timeout, ctx_->mb, std::max(response_timeout_s_, cfg_.enable_timeout_s));
  struct CycleTimeout {
    ModbusBackend* self;
    ~CycleTimeout() { set_timeout(modbus_set_response_timeout, self->ctx_->mb, self->response_timeout_s_); }
  } restore{this};
  if (link_ == Link::down) open_link();
  auto read_now = [this](const char* what) {
    if (transact_read() != hal::Status::ok) {
      const std::string msg = "modbus: " + link_name(cfg_) + ": " + what + ": " + last_error();
      close_link();
      throw hal::BackendError(msg);
    }
    state_ = codec_->decode({rx_.data(), codec_->feedback_block().count});
  };
  auto write_now = [this](const char* what) {
    if (transact_write(false) != hal::Status::ok) {
      const std::string msg = "modbus: " + link_name(cfg_) + ": " + what + ": " + last_error();
      close_link();
      throw hal::BackendError(msg);
    }
  };
  read_now("reading the feedback block");
  if ((state_.statusword & kStatusFault) != 0) {
    hold_at_measured();
    cmd_.controlword = kControlFaultReset;
    (void)codec_->encode(cmd_, tx_);
    write_now("fault reset");
    read_now("reading the feedback block after the fault reset");
  }
  // Enable at the measured position, so nothing moves until the loop streams.
  hold_at_measured();
  cmd_.controlword = kControlEnable;
  (void)codec_->encode(cmd_, tx_);
  write_now("enable");
  const std::int64_t deadline = now_ns() + static_cast<std::int64_t>(cfg_.enable_timeout_s * 1e9);
  for (;;) {
    read_now("reading the feedback block after enable");
    if ((state_.statusword & (kStatusEnabled | kStatusFollowing)) == (kStatusEnabled | kStatusFollowing)) break;
    if ((state_.statusword & kStatusFault) != 0 || now_ns() > deadline) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "modbus: %s: the device did not enable (statusword 0x%04X, error code 0x%04X, %s)",
                    link_name(cfg_).c_str(), state_.statusword, state_.error_code,
                    (state_.statusword & kStatusFault) != 0 ? "fault" : "timed out");
      close_link();
      throw hal::BackendError(buf);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  prev_position_ = state_.position;
  last_echo_ = state_.echo;
  stall_count_ = timeout_run_ = 0;
  frozen_since_ns_ = 0;
  wrote_since_read_ = rx_fresh_ = false;
  mode_ = Mode::following;
  error_ = {};
  active_ = true;
}

bool ModbusBackend::riding_through() const noexcept { return cfg_.resume_after_reconnect && mode_ == Mode::following; }

hal::Status ModbusBackend::read(const hal::CycleTime& time, hal::Feedback& out) noexcept {
  if (!active_) return hal::Status::not_active;
  cycle_now_ns_ = time.now_ns;
  have_cycle_time_ = true;
  // A resync still connecting is this cycle's timeout (or the lost link); once connected, read.
  hal::Status s = link_ == Link::resyncing ? poll_resync() : hal::Status::ok;
  out.fresh = false;
  if (s == hal::Status::ok) {
    if (link_ == Link::down) {
      s = try_reconnect();
    } else if (rx_fresh_) {
      rx_fresh_ = false;
    } else {
      s = transact_read();
    }
  }
  if (s == hal::Status::disconnected && riding_through()) return hal::Status::no_data;
  if (s != hal::Status::ok) {
    out.fault_code = error_.fault;
    return s;
  }
  s = absorb_feedback();
  const std::size_t n = codec_->axis_count();
  out.stamp_ns = rx_stamp_ns_;
  out.fresh = true;
  out.axis_count = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.position[i] = state_.position[i];
    out.velocity[i] = state_.velocity[i];
  }
  out.fault_code = s == hal::Status::ok ? 0 : error_.fault;
  return s;
}

hal::Status ModbusBackend::write(const hal::CycleTime& time, const Setpoint& sp) noexcept {
  if (!active_) return hal::Status::not_active;
  cycle_now_ns_ = time.now_ns;
  have_cycle_time_ = true;
  if (link_ == Link::resyncing) {
    const hal::Status s = poll_resync();
    if (s == hal::Status::disconnected && riding_through()) {
      ++counts_.dropped_while_down;
      return hal::Status::ok;
    }
    if (s != hal::Status::ok) return s;
  }
  if (link_ == Link::down) {
    const hal::Status s = try_reconnect();
    if (s == hal::Status::disconnected && riding_through()) {
      ++counts_.dropped_while_down;
      return hal::Status::ok;
    }
    if (s != hal::Status::ok) return s;
  }
  if (mode_ != Mode::following) {
    // Keep the device's watchdog fed while it holds; a hold after a lost link stays reported.
    cmd_.sequence = ++seq_;
    (void)codec_->encode(cmd_, tx_);
    const hal::Status s = transact_write(cfg_.write_and_read);
    if (s != hal::Status::ok) return s;
    if (mode_ == Mode::held_after_reconnect) {
      error_ = {hal::Status::disconnected, 0, 0, "reconnected; holding (resume_after_reconnect is off)"};
      return hal::Status::disconnected;
    }
    return hal::Status::ok;
  }
  const std::size_t n = codec_->axis_count();
  cmd_.controlword = kControlEnable;
  cmd_.mode = kModePosition;
  cmd_.watchdog_ms = watchdog_ms_;
  cmd_.sequence = ++seq_;
  if (setup_.stream == hal::CommandKind::euler) {
    // The sampler's Euler rates [rad/s] (damped, so finite, through gimbal lock).
    for (std::size_t i = 0; i < 3; ++i) {
      cmd_.position[i] = sp.euler[static_cast<Eigen::Index>(i)];
      cmd_.velocity[i] = sp.euler_vel[static_cast<Eigen::Index>(i)];
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      cmd_.position[i] = sp.joint_pos[i];
      cmd_.velocity[i] = sp.joint_vel[i];
    }
  }
  if (!codec_->encode(cmd_, tx_)) {
    ++counts_.saturations;
    error_ = {hal::Status::device_fault, 0, kFaultSaturated, "encoding the targets"};
    return hal::Status::device_fault;
  }
  const hal::Status s = transact_write(cfg_.write_and_read);
  if (s == hal::Status::disconnected && riding_through()) {
    ++counts_.dropped_while_down;
    return hal::Status::ok;
  }
  return s;
}

void ModbusBackend::stop() noexcept {
  if (!active_) return;
  // A resync's connect in flight is finished as a reconnect: the feedback read, then the hold.
  if (link_ == Link::resyncing) link_ = Link::down;
  if (link_ == Link::down) {
    // One attempt now, whatever the backoff says: reaching the device to command the hold is
    // worth a response timeout.
    next_reconnect_ns_ = 0;
    if (mode_ == Mode::following) mode_ = Mode::holding;
    (void)try_reconnect(response_timeout_s_);  // holds on success (mode_ is not following)
    return;
  }
  if (mode_ == Mode::following) mode_ = Mode::holding;
  hold_at_measured();
  (void)transact_write(false);
  rx_fresh_ = false;
}

void ModbusBackend::deactivate() noexcept {
  if (link_ == Link::resyncing) (void)poll_resync(response_timeout_s_);  // to send the disable
  if (link_ == Link::up && codec_) {
    hold_at_measured();
    cmd_.controlword = kControlDisable;
    (void)codec_->encode(cmd_, tx_);
    (void)transact_write(false);
  }
  if (ctx_) close_link();
  abandon_connect();
  active_ = false;
}

std::vector<std::pair<std::string, double>> ModbusBackend::counters() const {
  return {{"cycles_written", counts_.cycles_written},
          {"feedback_reads", counts_.feedback_reads},
          {"timeouts", counts_.timeouts},
          {"crc_errors", counts_.crc_errors},
          {"exceptions", counts_.exceptions},
          {"comm_errors", counts_.comm_errors},
          {"disconnects", counts_.disconnects},
          {"reconnect_attempts", counts_.reconnect_attempts},
          {"reconnects", counts_.reconnects},
          {"stalls", counts_.stalls},
          {"frozen", counts_.frozen},
          {"saturations", counts_.saturations},
          {"dropped_while_down", counts_.dropped_while_down},
          {"resyncs", counts_.resyncs},
          {"connect_pending", counts_.connect_pending},
          {"max_transaction_us", counts_.max_transaction_us},
          {"response_timeout_us", response_timeout_s_ * 1e6}};
}

}  // namespace rotrax::modbus
