// What the CANopen master needs from a bus: non-blocking send and receive, a wait with a deadline
// and a clock. Implemented by SocketCan (a raw socket) and VirtualBus ports (in-process, for tests).
// All calls are noexcept and allocation-free; errors are std::error_code (std::errc values).
#pragma once

#include <cstdint>
#include <string_view>
#include <system_error>

#include "rotrax/can/frame.hpp"

namespace rotrax::can {

class Transport {
 public:
  virtual ~Transport() = default;
  Transport() = default;
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;

  // Queues one frame for sending now. errc::no_buffer_space or resource_unavailable_try_again when
  // the queue is full (also how a dead or bus-off bus looks), network_down when the link is down.
  [[nodiscard]] virtual std::error_code send(const Frame& frame) noexcept = 0;
  // Takes one received frame (error frames included, with Frame::error set);
  // errc::resource_unavailable_try_again when none is waiting.
  [[nodiscard]] virtual std::error_code receive(Frame& out) noexcept = 0;
  // Returns true once a frame can be received, false at `deadline_ns` (on now_ns()'s clock).
  [[nodiscard]] virtual bool wait_readable(std::int64_t deadline_ns) noexcept = 0;
  // Returns once sending may succeed again or at `deadline_ns`, whichever is first.
  virtual void wait_writable(std::int64_t deadline_ns) noexcept = 0;
  // [ns] this transport's monotonic clock (the system's, or the virtual bus's manual time).
  [[nodiscard]] virtual std::int64_t now_ns() const noexcept = 0;
  // [ns] CLOCK_REALTIME - now_ns(): converts receive stamps to now_ns()'s clock.
  [[nodiscard]] virtual std::int64_t realtime_offset_ns() const noexcept = 0;
  // Frames the receive queue dropped because it was full (SO_RXQ_OVFL), cumulative. SocketCAN
  // reports drops with the next frame queued after them, so the count can lag by one frame.
  [[nodiscard]] virtual std::uint64_t rx_overflows() const noexcept = 0;
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;
};

// Sends `frame`, retrying a full queue (ENOBUFS / EAGAIN) until `deadline_ns`, at most
// `max_attempts` times. Never queues it for later: on failure the frame is dropped and the
// last error returned, so the caller counts it and the next cycle sends fresh data.
[[nodiscard]] std::error_code send_within(Transport& bus, const Frame& frame, std::int64_t deadline_ns,
                                          int max_attempts = 8) noexcept;

}  // namespace rotrax::can
