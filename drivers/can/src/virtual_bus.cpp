#include "rotrax/can/virtual_bus.hpp"

#include <linux/can/error.h>

#include <algorithm>
#include <limits>

namespace rotrax::can {

VirtualBus::VirtualBus(std::string name, std::int64_t start_ns) : name_(std::move(name)), now_(start_ns) {
  pending_.reserve(1024);
}

VirtualBus::~VirtualBus() = default;

std::unique_ptr<VirtualBus::Port> VirtualBus::open_port(std::error_code& ec, std::size_t rx_capacity) {
  ec.clear();
  if (down_) {
    ec = std::make_error_code(std::errc::network_down);
    return nullptr;
  }
  return std::make_unique<Port>(*this, rx_capacity);
}

void VirtualBus::attach(VirtualNode& node) { nodes_.push_back(&node); }

void VirtualBus::detach(VirtualNode& node) noexcept { std::erase(nodes_, &node); }

void VirtualBus::send_from(const VirtualNode* sender, const Frame& frame) { deliver(frame, nullptr, sender); }

void VirtualBus::deliver(const Frame& frame, const Port* from_port, const VirtualNode* from_node) {
  const void* origin = from_port != nullptr ? static_cast<const void*>(from_port) : from_node;
  pending_.emplace_back(frame, origin);
  if (delivering_) return;  // the outer call delivers it, in order
  delivering_ = true;
  // Frames nodes send while reacting are appended and delivered after the current one (FIFO).
  for (std::size_t i = 0; i < pending_.size(); ++i) {
    Frame f = pending_[i].first;
    const void* from = pending_[i].second;
    f.stamp_ns = now_;
    ++frames_on_bus_;
    for (Port* p : ports_) {
      if (p != from) p->push(f);
    }
    for (std::size_t n = 0; n < nodes_.size(); ++n) {
      if (nodes_[n] != from) nodes_[n]->on_frame(f, *this);
    }
  }
  pending_.clear();
  delivering_ = false;
}

void VirtualBus::advance_to(std::int64_t t_ns) {
  for (;;) {
    std::int64_t next = std::numeric_limits<std::int64_t>::max();
    VirtualNode* due = nullptr;
    for (VirtualNode* n : nodes_) {
      const std::int64_t e = n->next_event_ns();
      if (e < next) {
        next = e;
        due = n;
      }
    }
    if (due == nullptr || next > t_ns) break;
    now_ = std::max(now_, next);
    due->on_time(now_, *this);
  }
  now_ = std::max(now_, t_ns);
}

void VirtualBus::fail_sends(std::size_t count, std::errc error) noexcept {
  failing_sends_ = count;
  fail_error_ = error;
}

void VirtualBus::set_bus_off(bool off) {
  bus_off_ = off;
  const Frame e = off ? make_error_frame(CAN_ERR_BUSOFF) : make_error_frame(CAN_ERR_RESTARTED);
  for (Port* p : ports_) p->push(e);
}

void VirtualBus::set_down(bool down) noexcept { down_ = down; }

VirtualBus::Port::Port(VirtualBus& bus, std::size_t rx_capacity)
    : bus_(bus), ring_(std::max<std::size_t>(rx_capacity, 1)) {
  bus_.ports_.push_back(this);
}

VirtualBus::Port::~Port() { std::erase(bus_.ports_, this); }

void VirtualBus::Port::push(const Frame& frame) noexcept {
  if (count_ == ring_.size()) {
    ++overflows_;
    return;
  }
  ring_[(head_ + count_) % ring_.size()] = frame;
  ++count_;
}

std::error_code VirtualBus::Port::send(const Frame& frame) noexcept {
  if (bus_.down_) return std::make_error_code(std::errc::network_down);
  if (bus_.bus_off_) return std::make_error_code(std::errc::no_buffer_space);
  if (bus_.failing_sends_ > 0) {
    --bus_.failing_sends_;
    return std::make_error_code(bus_.fail_error_);
  }
  bus_.deliver(frame, this, nullptr);
  return {};
}

std::error_code VirtualBus::Port::receive(Frame& out) noexcept {
  if (count_ == 0) return std::make_error_code(std::errc::resource_unavailable_try_again);
  out = ring_[head_];
  head_ = (head_ + 1) % ring_.size();
  --count_;
  return {};
}

bool VirtualBus::Port::wait_readable(std::int64_t deadline_ns) noexcept {
  // Step through node events one at a time so that the wait ends at the first frame.
  while (count_ == 0) {
    std::int64_t next = std::numeric_limits<std::int64_t>::max();
    for (VirtualNode* n : bus_.nodes_) next = std::min(next, n->next_event_ns());
    if (next > deadline_ns) {
      bus_.advance_to(deadline_ns);
      return count_ > 0;
    }
    bus_.advance_to(next);
  }
  return true;
}

void VirtualBus::Port::wait_writable(std::int64_t deadline_ns) noexcept { bus_.advance_to(deadline_ns); }

}  // namespace rotrax::can
