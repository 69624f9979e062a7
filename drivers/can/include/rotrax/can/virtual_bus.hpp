// An in-process CAN bus for tests: ports that behave like SocketCan (non-blocking, no own echo),
// simulated nodes called on every frame, and a manual clock that only moves when a port waits.
// Single-threaded. Fault hooks: full transmit queues (ENOBUFS storms), bus-off, a link that is down.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "rotrax/can/transport.hpp"

namespace rotrax::can {

class VirtualBus;

// A device on the bus (e.g. a simulated drive): sees every frame, may send through `bus` at once,
// and gets timer calls as the manual clock moves.
class VirtualNode {
 public:
  virtual ~VirtualNode() = default;
  virtual void on_frame(const Frame& frame, VirtualBus& bus) = 0;
  // Earliest time [ns] the node wants on_time() (INT64_MAX for never).
  [[nodiscard]] virtual std::int64_t next_event_ns() const noexcept = 0;
  virtual void on_time(std::int64_t now_ns, VirtualBus& bus) = 0;
};

class VirtualBus {
 public:
  class Port;
  explicit VirtualBus(std::string name = "vbus0", std::int64_t start_ns = 1'000'000'000);
  ~VirtualBus();
  VirtualBus(const VirtualBus&) = delete;
  VirtualBus& operator=(const VirtualBus&) = delete;

  // A transport on this bus (sized receive queue; frames beyond it are dropped and counted).
  // errc::network_down while set_down(true).
  [[nodiscard]] std::unique_ptr<Port> open_port(std::error_code& ec, std::size_t rx_capacity = 4096);
  void attach(VirtualNode& node);
  void detach(VirtualNode& node) noexcept;

  // Sends from a node (or the test): delivered to every port and every other node.
  void send_from(const VirtualNode* sender, const Frame& frame);

  [[nodiscard]] std::int64_t now_ns() const noexcept { return now_; }
  // Moves the clock to `t_ns`, firing node timers in time order.
  void advance_to(std::int64_t t_ns);
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

  // Fault hooks.
  void fail_sends(std::size_t count, std::errc error = std::errc::no_buffer_space) noexcept;
  void set_bus_off(bool off);         // error frame to every port; sends fail with no_buffer_space
  void set_down(bool down) noexcept;  // new ports fail; sends fail with network_down
  [[nodiscard]] std::size_t frames_on_bus() const noexcept { return frames_on_bus_; }

 private:
  friend class Port;
  void deliver(const Frame& frame, const Port* from_port, const VirtualNode* from_node);
  std::string name_;
  std::int64_t now_;
  std::vector<Port*> ports_;
  std::vector<VirtualNode*> nodes_;
  std::vector<std::pair<Frame, const void*>> pending_;  // FIFO of frames sent while delivering (reserved)
  bool delivering_ = false;
  std::size_t failing_sends_ = 0;
  std::errc fail_error_ = std::errc::no_buffer_space;
  bool bus_off_ = false;
  bool down_ = false;
  std::size_t frames_on_bus_ = 0;
};

class VirtualBus::Port final : public Transport {
 public:
  Port(VirtualBus& bus, std::size_t rx_capacity);
  ~Port() override;
  [[nodiscard]] std::error_code send(const Frame& frame) noexcept override;
  [[nodiscard]] std::error_code receive(Frame& out) noexcept override;
  // Advances the bus clock until a frame arrives here or the deadline passes.
  [[nodiscard]] bool wait_readable(std::int64_t deadline_ns) noexcept override;
  void wait_writable(std::int64_t deadline_ns) noexcept override;
  [[nodiscard]] std::int64_t now_ns() const noexcept override { return bus_.now_; }
  [[nodiscard]] std::int64_t realtime_offset_ns() const noexcept override { return 0; }
  [[nodiscard]] std::uint64_t rx_overflows() const noexcept override { return overflows_; }
  [[nodiscard]] std::string_view name() const noexcept override { return bus_.name_; }

 private:
  friend class VirtualBus;
  void push(const Frame& frame) noexcept;
  VirtualBus& bus_;
  std::vector<Frame> ring_;  // fixed-capacity receive queue
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t overflows_ = 0;
};

}  // namespace rotrax::can
