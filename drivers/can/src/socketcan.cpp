#include "rotrax/can/socketcan.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <utility>

namespace rotrax::can {
namespace {

std::error_code last_error() noexcept { return {errno, std::generic_category()}; }

std::int64_t clock_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

timespec until(std::int64_t now, std::int64_t deadline) noexcept {
  const std::int64_t wait = deadline > now ? deadline - now : 0;
  return {static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
}

}  // namespace

SocketCan SocketCan::open(const std::string& interface, std::error_code& ec) noexcept {
  SocketCan s;
  ec.clear();
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    ec = std::make_error_code(std::errc::invalid_argument);
    return s;
  }
  s.fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s.fd_ < 0) {
    ec = last_error();  // EAFNOSUPPORT: the kernel has no CAN (module can / can-raw not loaded)
    return s;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(s.fd_, SIOCGIFINDEX, &ifr) < 0) {
    ec = std::make_error_code(std::errc::no_such_device);
    s.close();
    return s;
  }
  const int index = ifr.ifr_ifindex;
  if (::ioctl(s.fd_, SIOCGIFFLAGS, &ifr) < 0 || !(ifr.ifr_flags & IFF_UP)) {
    ec = std::make_error_code(std::errc::network_down);
    s.close();
    return s;
  }
  const int on = 1;
  const can_err_mask_t err_mask = CAN_ERR_MASK;  // every error class
  if (::setsockopt(s.fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0 ||
      ::setsockopt(s.fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) < 0 ||
      ::setsockopt(s.fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    ec = last_error();
    s.close();
    return s;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = index;
  if (::bind(s.fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    ec = last_error();
    s.close();
    return s;
  }
  s.name_ = interface;
  return s;
}

SocketCan SocketCan::open(const std::string& interface) {
  std::error_code ec;
  SocketCan s = open(interface, ec);
  if (ec == std::errc::no_such_device) {
    throw std::system_error(ec, "CAN interface '" + interface + "' does not exist (create it: ip link add dev " +
                                    interface + " type vcan, or check the name)");
  }
  if (ec == std::errc::network_down) {
    throw std::system_error(ec, "CAN interface '" + interface + "' is down (ip link set " + interface + " up)");
  }
  if (ec == std::errc::address_family_not_supported) {
    throw std::system_error(ec, "this kernel has no SocketCAN (load the can and can-raw modules)");
  }
  if (ec) throw std::system_error(ec, "CAN interface '" + interface + "'");
  return s;
}

SocketCan::SocketCan(SocketCan&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)),
      name_(std::move(o.name_)),
      last_drop_count_(o.last_drop_count_),
      overflows_(o.overflows_) {}

SocketCan& SocketCan::operator=(SocketCan&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = std::exchange(o.fd_, -1);
    name_ = std::move(o.name_);
    last_drop_count_ = o.last_drop_count_;
    overflows_ = o.overflows_;
  }
  return *this;
}

SocketCan::~SocketCan() { close(); }

void SocketCan::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::error_code SocketCan::set_filters(std::span<const RxFilter> filters) noexcept {
  std::array<can_filter, 64> raw{};
  if (filters.size() > raw.size()) return std::make_error_code(std::errc::argument_list_too_long);
  for (std::size_t i = 0; i < filters.size(); ++i) {
    const auto& f = filters[i];
    raw[i].can_id = f.extended ? (f.id | CAN_EFF_FLAG) : f.id;
    // Match the frame format too, so an 11-bit filter never passes a 29-bit frame.
    raw[i].can_mask = f.mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
  }
  const auto bytes = static_cast<socklen_t>(filters.size() * sizeof(can_filter));
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : raw.data(), bytes) < 0) {
    return last_error();
  }
  return {};
}

std::error_code SocketCan::send(const Frame& f) noexcept {
  can_frame raw{};
  raw.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr) raw.can_id |= CAN_RTR_FLAG;
  raw.len = std::min<std::uint8_t>(f.len, CAN_MAX_DLEN);
  std::memcpy(raw.data, f.data.data(), raw.len);
  const ssize_t n = ::send(fd_, &raw, sizeof raw, MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof raw)) return {};
  if (n < 0) return last_error();
  return std::make_error_code(std::errc::io_error);
}

std::error_code SocketCan::receive(Frame& out) noexcept {
  can_frame raw{};
  iovec iov{&raw, sizeof raw};
  alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))> control{};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control.data();
  msg.msg_controllen = control.size();
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) return last_error();
  if (n != static_cast<ssize_t>(sizeof raw)) return std::make_error_code(std::errc::message_size);
  out = Frame{};
  out.error = (raw.can_id & CAN_ERR_FLAG) != 0;
  out.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
  out.rtr = (raw.can_id & CAN_RTR_FLAG) != 0;
  out.id = out.error      ? (raw.can_id & CAN_ERR_MASK)
           : out.extended ? (raw.can_id & CAN_EFF_MASK)
                          : (raw.can_id & CAN_SFF_MASK);
  out.len = std::min<std::uint8_t>(raw.len, CAN_MAX_DLEN);
  std::memcpy(out.data.data(), raw.data, out.len);
  out.stamp_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      out.stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
      overflows_ += static_cast<std::uint32_t>(drops - last_drop_count_);  // the kernel counter wraps at 2^32
      last_drop_count_ = drops;
    }
  }
  if (out.stamp_ns == 0) out.stamp_ns = clock_ns(CLOCK_REALTIME);  // no kernel stamp: ours
  return {};
}

bool SocketCan::wait_readable(std::int64_t deadline_ns) noexcept {
  for (;;) {
    pollfd p{fd_, POLLIN, 0};
    const timespec timeout = until(now_ns(), deadline_ns);
    const int r = ::ppoll(&p, 1, &timeout, nullptr);
    if (r > 0) return (p.revents & POLLIN) != 0;
    if (r == 0 || errno != EINTR) return false;
  }
}

void SocketCan::wait_writable(std::int64_t deadline_ns) noexcept {
  // A full qdisc (ENOBUFS) does not make the socket unwritable for poll(), so wait for the time:
  // the budget is short (a fraction of one cycle).
  timespec ts = until(now_ns(), deadline_ns);
  while (::nanosleep(&ts, &ts) < 0 && errno == EINTR) {
  }
}

std::int64_t SocketCan::now_ns() const noexcept { return clock_ns(CLOCK_MONOTONIC); }

std::int64_t SocketCan::realtime_offset_ns() const noexcept {
  return clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
}

}  // namespace rotrax::can
