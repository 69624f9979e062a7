#include "rotrax/modbus/register_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <modbus/modbus.h>

namespace rotrax::modbus {
namespace {

std::uint16_t wire(std::uint32_t address, std::uint32_t base, const char* name) {
  if (address < base) {
    throw std::invalid_argument(std::string("register ") + name + " = " + std::to_string(address) +
                                " is below the address base " + std::to_string(base));
  }
  const std::uint32_t w = address - base;
  if (w > 0xFFFFu) {
    throw std::invalid_argument(std::string("register ") + name + " = " + std::to_string(address) +
                                " is beyond the 16-bit address space (base " + std::to_string(base) + ")");
  }
  return static_cast<std::uint16_t>(w);
}

struct Span {
  const char* name;
  std::uint32_t start;  // wire
  std::uint32_t count;
};

// Sorted ranges must neither overlap nor (for the command block) leave holes.
void check_layout(std::vector<Span> spans, bool contiguous, const char* block) {
  std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) { return a.start < b.start; });
  for (std::size_t i = 1; i < spans.size(); ++i) {
    const std::uint32_t end_prev = spans[i - 1].start + spans[i - 1].count;
    if (spans[i].start < end_prev) {
      throw std::invalid_argument(std::string(block) + " registers overlap: " + spans[i - 1].name + " (wire " +
                                  std::to_string(spans[i - 1].start) + ", " + std::to_string(spans[i - 1].count) +
                                  " registers) and " + spans[i].name + " (wire " + std::to_string(spans[i].start) +
                                  ")");
    }
    if (contiguous && spans[i].start != end_prev) {
      throw std::invalid_argument(std::string(block) +
                                  " registers must be contiguous (one FC16 per cycle): gap between " +
                                  spans[i - 1].name + " (ends at wire " + std::to_string(end_prev) + ") and " +
                                  spans[i].name + " (wire " + std::to_string(spans[i].start) + ")");
    }
  }
}

}  // namespace

std::int32_t to_counts(double value, double scale, bool& saturated) noexcept {
  const double c = std::round(value * scale);  // std::round: half away from zero
  constexpr double lo = static_cast<double>(std::numeric_limits<std::int32_t>::min());
  constexpr double hi = static_cast<double>(std::numeric_limits<std::int32_t>::max());
  if (!(c >= lo)) {  // also NaN
    saturated = true;
    return std::isnan(c) ? 0 : std::numeric_limits<std::int32_t>::min();
  }
  if (c > hi) {
    saturated = true;
    return std::numeric_limits<std::int32_t>::max();
  }
  return static_cast<std::int32_t>(c);
}

RegisterCodec::RegisterCodec(const RegisterMap& map, std::span<const AxisScaling> axes, WordOrder order)
    : axis_count_(axes.size()), order_(order) {
  if (axes.empty() || axes.size() > kMaxAxes) {
    throw std::invalid_argument("a Modbus device needs 1 to " + std::to_string(kMaxAxes) + " axes, got " +
                                std::to_string(axes.size()));
  }
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const AxisScaling& a = axes[i];
    if (!(a.scale != 0.0 && std::isfinite(a.scale)) || !(a.velocity_scale != 0.0 && std::isfinite(a.velocity_scale)) ||
        !std::isfinite(a.offset) || (a.sign != 1.0 && a.sign != -1.0)) {
      throw std::invalid_argument(
          "axis " + std::to_string(i) +
          ": scale and velocity_scale must be finite and non-zero, offset finite, sign +1 or -1");
    }
    scaling_[i] = a;
  }
  const auto n = static_cast<std::uint32_t>(axes.size());
  const std::uint16_t cw = wire(map.controlword, map.base, "controlword");
  const std::uint16_t md = wire(map.mode, map.base, "mode");
  const std::uint16_t sq = wire(map.sequence, map.base, "sequence");
  const std::uint16_t wd = wire(map.watchdog, map.base, "watchdog");
  const std::uint16_t ac = wire(map.axis_command, map.base, "axis_command");
  const std::uint16_t sw = wire(map.statusword, map.base, "statusword");
  const std::uint16_t mdd = wire(map.mode_display, map.base, "mode_display");
  const std::uint16_t ec = wire(map.echo, map.base, "echo");
  const std::uint16_t er = wire(map.error_code, map.base, "error_code");
  const std::uint16_t af = wire(map.axis_feedback, map.base, "axis_feedback");
  const std::uint32_t lim = af + 4 * n;

  check_layout(
      {{"controlword", cw, 1}, {"mode", md, 1}, {"sequence", sq, 1}, {"watchdog", wd, 1}, {"axis_command", ac, 4 * n}},
      true, "command");
  check_layout({{"statusword", sw, 1},
                {"mode_display", mdd, 1},
                {"echo", ec, 1},
                {"error_code", er, 1},
                {"axis_feedback", af, 4 * n + 1}},
               false, "feedback");

  const std::uint32_t c0 = std::min({cw, md, sq, wd, ac});
  const std::uint32_t c1 = std::max({cw + 1u, md + 1u, sq + 1u, wd + 1u, ac + 4 * n});
  const std::uint32_t f0 = std::min({sw, mdd, ec, er, af});
  const std::uint32_t f1 = std::max({sw + 1u, mdd + 1u, ec + 1u, er + 1u, lim + 1});
  if (c1 > 0x10000u || f1 > 0x10000u) {
    throw std::invalid_argument("a register block runs past wire address 65535");
  }
  if (c1 - c0 > MODBUS_MAX_WR_WRITE_REGISTERS) {
    // FC23 writes at most 121 registers, FC16 123: keep one limit so either works.
    throw std::invalid_argument("the command block has " + std::to_string(c1 - c0) + " registers; at most " +
                                std::to_string(MODBUS_MAX_WR_WRITE_REGISTERS) + " fit in one write");
  }
  if (f1 - f0 > MODBUS_MAX_READ_REGISTERS) {
    throw std::invalid_argument("the feedback block spans " + std::to_string(f1 - f0) + " registers (wire " +
                                std::to_string(f0) + ".." + std::to_string(f1 - 1) + "); at most " +
                                std::to_string(MODBUS_MAX_READ_REGISTERS) + " fit in one read");
  }
  if (c0 < f1 && f0 < c1) {
    throw std::invalid_argument("the command block (wire " + std::to_string(c0) + ".." + std::to_string(c1 - 1) +
                                ") overlaps the feedback block (wire " + std::to_string(f0) + ".." +
                                std::to_string(f1 - 1) + ")");
  }
  command_ = {static_cast<std::uint16_t>(c0), static_cast<std::uint16_t>(c1 - c0)};
  feedback_ = {static_cast<std::uint16_t>(f0), static_cast<std::uint16_t>(f1 - f0)};
  cmd_ = {static_cast<std::uint16_t>(cw - c0), static_cast<std::uint16_t>(md - c0), static_cast<std::uint16_t>(sq - c0),
          static_cast<std::uint16_t>(wd - c0), static_cast<std::uint16_t>(ac - c0)};
  fb_ = {static_cast<std::uint16_t>(sw - f0), static_cast<std::uint16_t>(mdd - f0), static_cast<std::uint16_t>(ec - f0),
         static_cast<std::uint16_t>(er - f0), static_cast<std::uint16_t>(af - f0)};
  limit_offset_ = static_cast<std::uint16_t>(lim - f0);
}

bool RegisterCodec::encode_axes(const std::array<double, kMaxAxes>& position,
                                const std::array<double, kMaxAxes>& velocity, std::uint16_t axes,
                                std::span<std::uint16_t> out) const noexcept {
  bool saturated = false;
  for (std::size_t i = 0; i < axis_count_; ++i) {
    const AxisScaling& s = scaling_[i];
    const auto p = encode_i32(to_counts(s.sign * position[i] + s.offset, s.scale, saturated), order_);
    const auto v = encode_i32(to_counts(s.sign * velocity[i], s.velocity_scale, saturated), order_);
    const std::size_t o = axes + 4 * i;
    out[o] = p[0];
    out[o + 1] = p[1];
    out[o + 2] = v[0];
    out[o + 3] = v[1];
  }
  return !saturated;
}

void RegisterCodec::decode_axes(std::span<const std::uint16_t> in, std::uint16_t axes,
                                std::array<double, kMaxAxes>& position,
                                std::array<double, kMaxAxes>& velocity) const noexcept {
  for (std::size_t i = 0; i < axis_count_; ++i) {
    const AxisScaling& s = scaling_[i];
    const std::size_t o = axes + 4 * i;
    // Inverse of device = sign * value + offset with sign = +-1: value = sign * (device - offset).
    const double p = static_cast<double>(decode_i32(in[o], in[o + 1], order_)) / s.scale;
    const double v = static_cast<double>(decode_i32(in[o + 2], in[o + 3], order_)) / s.velocity_scale;
    position[i] = s.sign * (p - s.offset);
    velocity[i] = s.sign * v;
  }
}

bool RegisterCodec::encode(const Command& cmd, std::span<std::uint16_t> out) const noexcept {
  if (out.size() < command_.count) return false;
  out[cmd_.w0] = cmd.controlword;
  out[cmd_.w1] = cmd.mode;
  out[cmd_.w2] = cmd.sequence;
  out[cmd_.w3] = cmd.watchdog_ms;
  return encode_axes(cmd.position, cmd.velocity, cmd_.axes, out);
}

DeviceState RegisterCodec::decode(std::span<const std::uint16_t> in) const noexcept {
  DeviceState st;
  if (in.size() < feedback_.count) return st;
  st.statusword = in[fb_.w0];
  st.mode_display = in[fb_.w1];
  st.echo = in[fb_.w2];
  st.error_code = in[fb_.w3];
  st.limit_flags = in[limit_offset_];
  decode_axes(in, fb_.axes, st.position, st.velocity);
  return st;
}

Command RegisterCodec::decode_command(std::span<const std::uint16_t> in) const noexcept {
  Command cmd;
  if (in.size() < command_.count) return cmd;
  cmd.controlword = in[cmd_.w0];
  cmd.mode = in[cmd_.w1];
  cmd.sequence = in[cmd_.w2];
  cmd.watchdog_ms = in[cmd_.w3];
  decode_axes(in, cmd_.axes, cmd.position, cmd.velocity);
  return cmd;
}

bool RegisterCodec::encode_state(const DeviceState& st, std::span<std::uint16_t> out) const noexcept {
  if (out.size() < feedback_.count) return false;
  out[fb_.w0] = st.statusword;
  out[fb_.w1] = st.mode_display;
  out[fb_.w2] = st.echo;
  out[fb_.w3] = st.error_code;
  out[limit_offset_] = st.limit_flags;
  return encode_axes(st.position, st.velocity, fb_.axes, out);
}

double rtu_char_time(const SerialFormat& f) noexcept {
  const unsigned bits = 1u + f.data_bits + (f.parity == 'N' ? 0u : 1u) + f.stop_bits;
  return static_cast<double>(bits) / static_cast<double>(f.baud);
}

double rtu_silent_interval(const SerialFormat& f) noexcept {
  // Spec 2.5.1.1: above 19200 baud the 3.5-character gap is fixed at 1.750 ms.
  return f.baud > 19200 ? 1.75e-3 : 3.5 * rtu_char_time(f);
}

RtuCycleFrames rtu_cycle_frames(std::uint16_t write_registers, std::uint16_t read_registers,
                                bool write_and_read) noexcept {
  // Frame = address (1) + function (1) + fields + CRC (2).
  if (write_and_read) {
    // FC23 request: read start, read qty, write start, write qty (8) + byte count (1) + data.
    // Response: byte count (1) + data.
    return {13u + 2u * write_registers, 5u + 2u * read_registers, 1};
  }
  // FC16 request: start, qty (4) + byte count (1) + data; response: start, qty (4).
  // FC03/FC04 request: start, qty (4); response: byte count (1) + data.
  return {9u + 2u * write_registers + 8u, 8u + 5u + 2u * read_registers, 2};
}

double rtu_cycle_time(const SerialFormat& f, const RtuCycleFrames& frames, double turnaround_s) noexcept {
  const double bytes = static_cast<double>(frames.request_bytes + frames.response_bytes);
  const double frames_on_wire = 2.0 * frames.transactions;  // a request and a response each
  return bytes * rtu_char_time(f) + frames_on_wire * rtu_silent_interval(f) +
         static_cast<double>(frames.transactions) * turnaround_s;
}

}  // namespace rotrax::modbus
