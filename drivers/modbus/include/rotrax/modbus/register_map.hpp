// The Modbus register map of a rotrax gimbal or drive, and its encoding as pure functions: a
// cyclic command block written with one FC16 (or the write half of an FC23), a read-only
// feedback block read with FC03/FC04 (or the read half of the FC23). int32 values span two
// registers; which one holds the high word is configurable (libmodbus' own macros put it first).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "rotrax/hal/command.hpp"

namespace rotrax::modbus {

// ---- the protocol of the default map (what the simulated gimbal implements) ----------------
// controlword values written by the host.
inline constexpr std::uint16_t kControlDisable = 0x0000;     // outputs off
inline constexpr std::uint16_t kControlEnable = 0x0001;      // follow the targets
inline constexpr std::uint16_t kControlHold = 0x0002;        // quick stop: hold the measured position
inline constexpr std::uint16_t kControlFaultReset = 0x0080;  // clear a latched fault (then disabled)
// mode: the only one defined is cyclic position with velocity feed-forward.
inline constexpr std::uint16_t kModePosition = 1;
// statusword bits reported by the device.
inline constexpr std::uint16_t kStatusEnabled = 1u << 0;    // outputs on
inline constexpr std::uint16_t kStatusFollowing = 1u << 1;  // enabled and tracking the targets
inline constexpr std::uint16_t kStatusHolding = 1u << 2;    // enabled and holding (quick stop)
inline constexpr std::uint16_t kStatusFault = 1u << 3;      // fault latched (error code register)
inline constexpr std::uint16_t kStatusWatchdog = 1u << 4;   // the watchdog tripped (latched fault)
inline constexpr std::uint16_t kStatusLimit = 1u << 5;      // some target was clamped at a limit
// error codes reported by the device.
inline constexpr std::uint16_t kErrorNone = 0;
inline constexpr std::uint16_t kErrorWatchdog = 0x0001;  // no command within the watchdog time
inline constexpr std::uint16_t kErrorBadMode = 0x0002;   // enable requested in an unknown mode
// Limit flags register: bit 2i = axis i clamped at its lower limit, bit 2i+1 = at its upper.

enum class WordOrder : std::uint8_t { high_first, low_first };

// Register addresses as the user writes them (for example in the device manual); the wire
// address is `address - base` (base 0 for 0-based maps, 1 for 1-based, 40001 for "4xxxx").
struct RegisterMap {
  std::uint32_t base = 0;
  // command block (holding registers, written every cycle; must be contiguous)
  std::uint32_t controlword = 0;
  std::uint32_t mode = 1;
  std::uint32_t sequence = 2;
  std::uint32_t watchdog = 3;      // [ms]
  std::uint32_t axis_command = 4;  // axis i: int32 target at +4i, int32 velocity ff at +4i+2
  // feedback block (read-only)
  std::uint32_t statusword = 100;
  std::uint32_t mode_display = 101;
  std::uint32_t echo = 102;  // the last command sequence the device applied
  std::uint32_t error_code = 103;
  std::uint32_t axis_feedback = 104;  // axis i: int32 position at +4i, int32 velocity at +4i+2
  // limit flags: at axis_feedback + 4 * axis_count (one register)
};

// Device units per axis: device = sign * value + offset; counts = round(device * scale).
struct AxisScaling {
  double scale = 1e4;           // [counts/rad] (default map: 1e-4 rad per count)
  double velocity_scale = 1e4;  // [counts/(rad/s)]
  double offset = 0.0;          // [rad] added after the sign
  double sign = 1.0;            // +1 or -1
};

// A contiguous register range on the wire (0-based).
struct Block {
  std::uint16_t start = 0;
  std::uint16_t count = 0;
};

// What the host writes in one cycle, in rotrax units (before scaling).
struct Command {
  std::uint16_t controlword = kControlDisable;
  std::uint16_t mode = kModePosition;
  std::uint16_t sequence = 0;
  std::uint16_t watchdog_ms = 0;            // [ms]
  std::array<double, kMaxAxes> position{};  // [rad]
  std::array<double, kMaxAxes> velocity{};  // [rad/s]
};

// What the device reports, in rotrax units (after scaling).
struct DeviceState {
  std::uint16_t statusword = 0;
  std::uint16_t mode_display = 0;
  std::uint16_t echo = 0;
  std::uint16_t error_code = 0;
  std::uint16_t limit_flags = 0;
  std::array<double, kMaxAxes> position{};  // [rad]
  std::array<double, kMaxAxes> velocity{};  // [rad/s]
};

// Two's-complement int32 across two registers.
[[nodiscard]] constexpr std::array<std::uint16_t, 2> encode_i32(std::int32_t v, WordOrder order) noexcept {
  const auto u = static_cast<std::uint32_t>(v);
  const auto hi = static_cast<std::uint16_t>(u >> 16);
  const auto lo = static_cast<std::uint16_t>(u & 0xFFFFu);
  return order == WordOrder::high_first ? std::array<std::uint16_t, 2>{hi, lo} : std::array<std::uint16_t, 2>{lo, hi};
}
[[nodiscard]] constexpr std::int32_t decode_i32(std::uint16_t r0, std::uint16_t r1, WordOrder order) noexcept {
  const std::uint32_t hi = order == WordOrder::high_first ? r0 : r1;
  const std::uint32_t lo = order == WordOrder::high_first ? r1 : r0;
  return static_cast<std::int32_t>((hi << 16) | lo);
}

// Rounds half away from zero; values beyond the int32 range saturate and set `saturated`.
[[nodiscard]] std::int32_t to_counts(double value, double scale, bool& saturated) noexcept;

// The command and feedback blocks of one map for `axis_count` axes. Throws std::invalid_argument
// (with the offending addresses) when an address is below the base, the command registers are not
// one contiguous range without overlap, a block exceeds the FC16/FC03 limits or the two overlap.
class RegisterCodec {
 public:
  RegisterCodec(const RegisterMap& map, std::span<const AxisScaling> axes, WordOrder order);

  [[nodiscard]] Block command_block() const noexcept { return command_; }
  [[nodiscard]] Block feedback_block() const noexcept { return feedback_; }
  [[nodiscard]] std::size_t axis_count() const noexcept { return axis_count_; }
  [[nodiscard]] WordOrder word_order() const noexcept { return order_; }

  // Fills out[0 .. command_block().count). Returns false if a value saturated (still written,
  // clamped to the int32 range).
  [[nodiscard]] bool encode(const Command& cmd, std::span<std::uint16_t> out) const noexcept;
  // Reads in[0 .. feedback_block().count).
  [[nodiscard]] DeviceState decode(std::span<const std::uint16_t> in) const noexcept;
  // The inverse pair, for devices (the simulated gimbal) and tests.
  [[nodiscard]] Command decode_command(std::span<const std::uint16_t> in) const noexcept;
  [[nodiscard]] bool encode_state(const DeviceState& st, std::span<std::uint16_t> out) const noexcept;

 private:
  struct Offsets {  // offsets inside a block
    std::uint16_t w0 = 0, w1 = 0, w2 = 0, w3 = 0, axes = 0;
  };
  // The axes' position and velocity pairs at `axes` (4 registers an axis): written from values in
  // rad and rad/s (false if one saturated), or read back into them.
  [[nodiscard]] bool encode_axes(const std::array<double, kMaxAxes>& position,
                                 const std::array<double, kMaxAxes>& velocity, std::uint16_t axes,
                                 std::span<std::uint16_t> out) const noexcept;
  void decode_axes(std::span<const std::uint16_t> in, std::uint16_t axes, std::array<double, kMaxAxes>& position,
                   std::array<double, kMaxAxes>& velocity) const noexcept;

  std::size_t axis_count_ = 0;
  std::array<AxisScaling, kMaxAxes> scaling_{};
  WordOrder order_ = WordOrder::high_first;
  Block command_{}, feedback_{};
  Offsets cmd_{}, fb_{};
  std::uint16_t limit_offset_ = 0;
};

// ---- RTU link budget (Modbus over serial line V1.02, 2.5.1 and 2.5.1.1) ----------------------
struct SerialFormat {
  std::uint32_t baud = 115200;  // [bit/s]
  char parity = 'N';            // 'N', 'E' or 'O'
  std::uint8_t data_bits = 8;
  std::uint8_t stop_bits = 1;  // 1 or 2
};

// [s] one character: start bit + data bits + parity bit (if any) + stop bits, over the baud rate.
[[nodiscard]] double rtu_char_time(const SerialFormat& f) noexcept;
// [s] the silent interval after a frame: 3.5 characters, fixed at 1.75 ms above 19200 baud.
[[nodiscard]] double rtu_silent_interval(const SerialFormat& f) noexcept;

// Bytes of the RTU frames of one cycle (address + PDU + CRC).
struct RtuCycleFrames {
  std::uint32_t request_bytes = 0;
  std::uint32_t response_bytes = 0;
  std::uint32_t transactions = 0;
};
// FC16 (9 + 2n request, 8 response) plus FC03/FC04 (8 request, 5 + 2m response), or one FC23
// (13 + 2n request, 5 + 2m response).
[[nodiscard]] RtuCycleFrames rtu_cycle_frames(std::uint16_t write_registers, std::uint16_t read_registers,
                                              bool write_and_read) noexcept;
// [s] wire time of one cycle: all bytes plus one silent interval after each frame, plus the
// device's turnaround per transaction.
[[nodiscard]] double rtu_cycle_time(const SerialFormat& f, const RtuCycleFrames& frames, double turnaround_s) noexcept;

}  // namespace rotrax::modbus
