// A SocketCAN raw socket: non-blocking, bound to one interface by name, with receive filters,
// error frames (CAN_RAW_ERR_FILTER), kernel receive timestamps (SO_TIMESTAMPNS) and receive
// overflow counting (SO_RXQ_OVFL). Move-only owner of the file descriptor.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <system_error>

#include "rotrax/can/transport.hpp"

namespace rotrax::can {

// Accept frames whose id matches `id` on the bits of `mask` (standard ids unless extended).
struct RxFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

class SocketCan final : public Transport {
 public:
  SocketCan() noexcept = default;
  // Opens and binds to `interface`. errc::no_such_device when it does not exist, network_down when
  // it is not up, and the socket call's error otherwise.
  [[nodiscard]] static SocketCan open(const std::string& interface, std::error_code& ec) noexcept;
  // Same, throwing std::system_error with the interface name and what to do in the message.
  [[nodiscard]] static SocketCan open(const std::string& interface);

  SocketCan(SocketCan&& other) noexcept;
  SocketCan& operator=(SocketCan&& other) noexcept;
  ~SocketCan() override;

  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  // Replaces the receive filters (an empty span receives nothing but error frames).
  [[nodiscard]] std::error_code set_filters(std::span<const RxFilter> filters) noexcept;

  [[nodiscard]] std::error_code send(const Frame& frame) noexcept override;
  [[nodiscard]] std::error_code receive(Frame& out) noexcept override;
  [[nodiscard]] bool wait_readable(std::int64_t deadline_ns) noexcept override;
  void wait_writable(std::int64_t deadline_ns) noexcept override;
  [[nodiscard]] std::int64_t now_ns() const noexcept override;
  [[nodiscard]] std::int64_t realtime_offset_ns() const noexcept override;
  [[nodiscard]] std::uint64_t rx_overflows() const noexcept override { return overflows_; }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

 private:
  void close() noexcept;
  int fd_ = -1;
  std::string name_;
  std::uint32_t last_drop_count_ = 0;  // the kernel's cumulative SO_RXQ_OVFL counter
  std::uint64_t overflows_ = 0;
};

}  // namespace rotrax::can
