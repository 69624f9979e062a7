// A classic CAN frame (11- or 29-bit id, 0..8 data bytes), the bus states SocketCAN error frames
// report, and the decoding of those error frames (linux/can/error.h).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace rotrax::can {

struct Frame {
  std::uint32_t id = 0;   // 11-bit (or 29-bit when extended) identifier, no flag bits
  std::uint8_t len = 0;   // data length 0..8
  bool extended = false;  // 29-bit identifier
  bool rtr = false;       // remote request
  bool error = false;     // SocketCAN error frame (id holds the CAN_ERR_* class bits)
  std::array<std::uint8_t, 8> data{};
  std::int64_t stamp_ns = 0;  // [ns] receive time, CLOCK_REALTIME (kernel stamp on SocketCAN)
};

// Controller state, worst first: what a node may still do on the bus.
enum class BusState : std::uint8_t {
  active,   // error active: normal
  warning,  // an error counter passed 96
  passive,  // an error counter passed 127: may only send passive error flags
  bus_off,  // transmit error counter passed 255: the controller left the bus
};
[[nodiscard]] constexpr std::string_view to_string(BusState s) noexcept {
  switch (s) {
    case BusState::active: return "error-active";
    case BusState::warning: return "error-warning";
    case BusState::passive: return "error-passive";
    case BusState::bus_off: return "bus-off";
  }
  return "unknown";
}

// The state an error frame reports: bus_off for CAN_ERR_BUSOFF, passive/warning from the
// controller-problem byte (data[1] with CAN_ERR_CRTL), active for CAN_ERR_RESTARTED or
// CAN_ERR_CRTL_ACTIVE; `current` when the frame says nothing about the state (e.g. a lost arbitration).
[[nodiscard]] BusState bus_state_after(const Frame& error_frame, BusState current) noexcept;

// A SocketCAN error frame with the given class bits and controller byte (for tests and the virtual bus).
[[nodiscard]] Frame make_error_frame(std::uint32_t class_bits, std::uint8_t controller_byte = 0) noexcept;

}  // namespace rotrax::can
