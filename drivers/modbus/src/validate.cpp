// Validation of a Modbus backend config, written once: validate(cfg) for what the config alone
// decides (the job-file loader and the backend's constructor both call it), validate(cfg, setup)
// for what the job adds (axis count, stream, the RTU link budget at the control rate; called by
// configure()). Every bound is stated here with the key it belongs to.
#include <arpa/inet.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>

#include "backend_private.hpp"

namespace rotrax::modbus {
namespace {

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// Bounds on durations [s]: every one is later converted to microseconds in a uint32 (libmodbus'
// timeouts, at most 4294 s) or nanoseconds in an int64; these keep far inside both.
constexpr double kMaxTimeout = 60.0;  // response and enable timeouts, turnaround [s]
constexpr double kMaxSpell = 3600.0;  // frozen_time_s, reconnect backoff [s]

void within(const char* key, double v, double lo, double hi, const char* unit, bool lo_open = false) {
  if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo)) {
    throw ModbusConfigError(
        key, fmt(lo_open ? "expected a value in (%.6g, %.6g] " : "expected a value in [%.6g, %.6g] ", lo, hi) + unit +
                 fmt(", got %.6g", v));
  }
}

}  // namespace

namespace detail {

std::string link_name(const ModbusConfig& c) {
  if (c.transport == Transport::tcp) return "tcp " + c.host + ":" + std::to_string(c.port);
  return "rtu " + c.device + " at " + std::to_string(c.serial.baud) + " baud " + std::to_string(c.serial.data_bits) +
         c.serial.parity + std::to_string(c.serial.stop_bits);
}

void set_timeout(int (*setter)(modbus_t*, std::uint32_t, std::uint32_t), modbus_t* mb, double s) noexcept {
  const auto us = static_cast<std::uint32_t>(std::llround(std::clamp(s, 0.0, kMaxTimeout) * 1e6));
  setter(mb, us / 1000000u, us % 1000000u);
}

}  // namespace detail

ModbusConfigError::ModbusConfigError(std::string key, const std::string& what)
    : hal::BackendError("modbus: " + key + ": " + what), key_(std::move(key)), message_(what) {}

void validate(const ModbusConfig& cfg) {
  if (cfg.unit_id < 1 || cfg.unit_id > 247) {
    throw ModbusConfigError("unit_id",
                            "expected 1..247 (0 is broadcast: no replies), got " + std::to_string(cfg.unit_id));
  }
  if (cfg.transport == Transport::tcp) {
    in_addr a{};
    if (inet_pton(AF_INET, cfg.host.c_str(), &a) != 1) {
      throw ModbusConfigError("host", "expected an IPv4 address such as 127.0.0.1, got '" + cfg.host + "'");
    }
    if (cfg.port == 0) throw ModbusConfigError("port", "expected 1..65535, got 0");
  } else {
    if (cfg.device.empty()) throw ModbusConfigError("device", "rtu needs a serial device");
    if (cfg.serial.baud < 300 || cfg.serial.baud > 4'000'000) {
      throw ModbusConfigError("baud", "expected 300..4000000, got " + std::to_string(cfg.serial.baud));
    }
    if (cfg.serial.parity != 'N' && cfg.serial.parity != 'E' && cfg.serial.parity != 'O') {
      throw ModbusConfigError("parity", "expected none, even or odd");
    }
    if (cfg.serial.data_bits < 7 || cfg.serial.data_bits > 8) throw ModbusConfigError("data_bits", "expected 7..8");
    if (cfg.serial.stop_bits < 1 || cfg.serial.stop_bits > 2) throw ModbusConfigError("stop_bits", "expected 1..2");
    within("turnaround_s", cfg.turnaround_s, 0.0, kMaxTimeout, "[s]");
  }
  if (cfg.write_and_read && cfg.feedback == FeedbackFunction::input) {
    throw ModbusConfigError(
        "feedback_function",
        "write_and_read (FC23) reads holding registers; drop feedback_function: input or write_and_read");
  }
  within("response_timeout_s", cfg.response_timeout_s, 0.0, kMaxTimeout, "[s] (0: derived from the period)");
  within("enable_timeout_s", cfg.enable_timeout_s, 0.0, kMaxTimeout, "[s]", true);
  within("frozen_time_s", cfg.frozen_time_s, 0.0, kMaxSpell, "[s] (0: off)");
  within("frozen_tolerance", cfg.frozen_tolerance, 0.0, 1e3, "[rad]");
  within("reconnect_initial_s", cfg.reconnect_initial_s, 0.0, kMaxSpell, "[s]", true);
  within("reconnect_max_s", cfg.reconnect_max_s, 0.0, kMaxSpell, "[s]", true);
  if (cfg.reconnect_max_s < cfg.reconnect_initial_s) {
    throw ModbusConfigError("reconnect_max_s", "must not be below reconnect_initial_s");
  }
  if (cfg.stall_cycles < 0) throw ModbusConfigError("stall_cycles", "expected >= 0 (0: off)");
  if (cfg.timeouts_before_disconnect < 0) throw ModbusConfigError("timeouts_before_disconnect", "expected >= 0");
  if (cfg.axes.size() > kMaxAxes)
    throw ModbusConfigError("axes", "expected 1 to " + std::to_string(kMaxAxes) + " axes");
  for (std::size_t i = 0; i < cfg.axes.size(); ++i) {
    const AxisScaling& x = cfg.axes[i];
    const std::string k = "axes[" + std::to_string(i) + "]";
    // A scale this large leaves less than a milliradian representable in int32 counts.
    constexpr double kMaxScale = static_cast<double>(std::numeric_limits<std::int32_t>::max()) / 1e-3;
    if (!std::isfinite(x.scale) || x.scale == 0.0 || std::abs(x.scale) > kMaxScale) {
      throw ModbusConfigError(k + ".scale",
                              fmt("expected a non-zero scale [counts/rad] of magnitude at most %.6g", kMaxScale));
    }
    if (!std::isfinite(x.velocity_scale) || x.velocity_scale == 0.0 || std::abs(x.velocity_scale) > kMaxScale) {
      throw ModbusConfigError(k + ".velocity_scale",
                              fmt("expected a non-zero scale [counts/(rad/s)] of magnitude at most %.6g", kMaxScale));
    }
    if (!std::isfinite(x.offset)) throw ModbusConfigError(k + ".offset", "expected a finite offset [rad]");
    if (x.sign != 1.0 && x.sign != -1.0) throw ModbusConfigError(k + ".sign", "expected 1 or -1");
  }
  // The layout, for what the config alone decides (the job's axis count is checked again below).
  try {
    const std::vector<AxisScaling> probe = cfg.axes.empty() ? std::vector<AxisScaling>(1) : cfg.axes;
    const RegisterCodec check(cfg.map, probe, cfg.word_order);
  } catch (const std::invalid_argument& e) {
    throw ModbusConfigError("registers", e.what());
  }
}

void validate(const ModbusConfig& cfg, const hal::BackendSetup& setup) {
  validate(cfg);
  if (setup.stream != hal::CommandKind::joints && setup.stream != hal::CommandKind::euler) {
    throw ModbusConfigError("stream",
                            "cannot stream " + std::string(hal::to_string(setup.stream)) + " (joints or euler)");
  }
  if (!(setup.period_s > 0.0) || !std::isfinite(setup.period_s)) {
    throw ModbusConfigError("rate_hz", "the control period must be positive");
  }
  const std::size_t n = setup.axis_names.size();
  if (setup.stream == hal::CommandKind::euler && n != 3) {
    throw ModbusConfigError("axes", "modbus: euler streaming needs 3 axes, got " + std::to_string(n));
  }
  if (!(setup.period_s > 0.0) || !std::isfinite(setup.period_s)) {
    throw ModbusConfigError("axes", "modbus: the control period must be positive");
  }
  if (!cfg.axes.empty() && cfg.axes.size() != n) {
    throw ModbusConfigError("axes", "modbus: " + std::to_string(cfg.axes.size()) +
                                        " axes configured but the job streams " + std::to_string(n) + " (" +
                                        std::string(hal::to_string(setup.stream)) + ")");
  }
  std::vector<AxisScaling> axes = cfg.axes.empty() ? std::vector<AxisScaling>(n) : cfg.axes;
  std::optional<RegisterCodec> built;
  try {
    built.emplace(cfg.map, axes, cfg.word_order);
  } catch (const std::invalid_argument& e) {
    throw ModbusConfigError("registers", std::string("register map: ") + e.what());
  }
  const RegisterCodec& codec = *built;
  if (cfg.transport == Transport::rtu) {
    const RtuCycleFrames fr =
        rtu_cycle_frames(codec.command_block().count, codec.feedback_block().count, cfg.write_and_read);
    const double t = rtu_cycle_time(cfg.serial, fr, cfg.turnaround_s);
    if (t > setup.period_s) {
      throw ModbusConfigError(
          "rate_hz",
          "modbus: " + detail::link_name(cfg) + " cannot carry " + fmt("%.6g Hz", 1.0 / setup.period_s) +
              ": one cycle (" + std::to_string(fr.transactions) +
              (fr.transactions == 1 ? " FC23 transaction, " : " transactions FC16 + FC0") +
              (fr.transactions == 1 ? "" : (cfg.feedback == FeedbackFunction::input ? "4, " : "3, ")) +
              std::to_string(fr.request_bytes) + " request + " + std::to_string(fr.response_bytes) + " response bytes" +
              fmt(" at %.4g us per character, %.4g ms silent interval per frame", rtu_char_time(cfg.serial) * 1e6,
                  rtu_silent_interval(cfg.serial) * 1e3) +
              fmt(", turnaround %.4g ms", cfg.turnaround_s * 1e3) +
              fmt(") takes %.4g ms but the period is %.4g ms", t * 1e3, setup.period_s * 1e3) +
              fmt("; the highest rate on this link is %.4g Hz (lower trajectory.rate_hz or raise the baud rate",
                  1.0 / t) +
              (cfg.write_and_read ? ")" : ", or use write_and_read (FC23) if the device supports it)"));
    }
  }
}

double rtu_cycle_time(const ModbusConfig& cfg, std::size_t axis_count) {
  std::vector<AxisScaling> axes(axis_count);
  const RegisterCodec codec(cfg.map, axes, cfg.word_order);
  const RtuCycleFrames frames =
      rtu_cycle_frames(codec.command_block().count, codec.feedback_block().count, cfg.write_and_read);
  return rtu_cycle_time(cfg.serial, frames, cfg.turnaround_s);
}

}  // namespace rotrax::modbus
