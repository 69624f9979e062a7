#include "rotrax/can/frame.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

#include "rotrax/can/transport.hpp"

namespace rotrax::can {

BusState bus_state_after(const Frame& f, BusState current) noexcept {
  if (!f.error) return current;
  if (f.id & CAN_ERR_BUSOFF) return BusState::bus_off;
  if (f.id & CAN_ERR_RESTARTED) return BusState::active;
  if (f.id & CAN_ERR_CRTL) {
    const std::uint8_t c = f.data[1];
    // The worst condition the byte reports wins (passive bits before warning bits).
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) return BusState::passive;
    if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) return BusState::warning;
    if (c == CAN_ERR_CRTL_ACTIVE) return BusState::active;
  }
  return current;
}

Frame make_error_frame(std::uint32_t class_bits, std::uint8_t controller_byte) noexcept {
  Frame f;
  f.error = true;
  f.id = class_bits;
  f.len = CAN_ERR_DLC;
  f.data[1] = controller_byte;
  return f;
}

std::error_code send_within(Transport& bus, const Frame& frame, std::int64_t deadline_ns, int max_attempts) noexcept {
  std::error_code ec;
  for (int attempt = 0; attempt < max_attempts; ++attempt) {
    ec = bus.send(frame);
    if (!ec) return ec;
    const bool queue_full = ec == std::errc::no_buffer_space || ec == std::errc::resource_unavailable_try_again;
    if (!queue_full) return ec;
    const std::int64_t now = bus.now_ns();
    if (now >= deadline_ns) return ec;
    // Spread the remaining attempts over the remaining budget.
    const std::int64_t step = (deadline_ns - now) / (max_attempts - attempt);
    bus.wait_writable(now + (step > 0 ? step : 1));
  }
  return ec;
}

}  // namespace rotrax::can
