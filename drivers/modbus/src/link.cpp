// The Modbus backend's link: the transactions of a cycle, what an error means for the link
// (exception, timeout, CRC), resynchronisation after a timeout or a bad reply, and reconnecting
// with an exponential backoff of our own (never libmodbus' MODBUS_ERROR_RECOVERY_LINK). Nothing
// here waits for a TCP connection inside a cycle: a reconnect, and the fresh connection a resync
// makes, is a non-blocking connect polled for writability once per cycle (at most
// max(enable_timeout_s, the response timeout) in all, on the loop's clock), then the transactions,
// each bounded by the cycle's response timeout.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include "backend_private.hpp"
#include "rotrax/modbus/errors.hpp"

namespace rotrax::modbus {

using detail::link_name;

void ModbusBackend::open_link() {
  if (modbus_connect(ctx_->mb) != 0) {
    throw hal::BackendError("modbus: cannot connect to " + link_name(cfg_) + ": " + describe_error(errno));
  }
  link_ = Link::up;
}

void ModbusBackend::close_link() noexcept {
  if (link_ == Link::up) modbus_close(ctx_->mb);
  abandon_connect();  // a resync's connect in flight
  link_ = Link::down;
}

// A TCP reply may still be in flight after a timeout or a mismatched reply; flushing races with it
// and would shift every later reply by one, so a fresh connection leaves it behind. The connect is
// only started here (Link::resyncing); poll_resync() finishes it in a later cycle. RTU has no
// transaction ids: drop what arrived (a late tail fails its CRC).
bool ModbusBackend::resync() noexcept {
  if (cfg_.transport == Transport::rtu) {
    modbus_flush(ctx_->mb);
    return true;
  }
  ++counts_.resyncs;
  modbus_close(ctx_->mb);
  abandon_connect();
  link_ = Link::resyncing;
  const int c = poll_connect(0.0);
  if (c < 0) return false;
  if (c > 0) link_ = Link::up;  // loopback often connects at once
  return true;
}

// Link::resyncing, once per cycle (stop() may wait `wait_s`): ok once connected (the cycle
// transacts), timeout while the connect is in flight (it counts toward timeouts_before_disconnect
// like the timeout that started it), disconnected when it failed or passed its deadline.
hal::Status ModbusBackend::poll_resync(double wait_s) noexcept {
  const int c = poll_connect(wait_s);
  if (c > 0) {
    link_ = Link::up;
    return hal::Status::ok;
  }
  if (c < 0) return lose_link(errno, "resync: reconnecting");
  ++counts_.connect_pending;
  if (++timeout_run_ >= cfg_.timeouts_before_disconnect && cfg_.timeouts_before_disconnect > 0) {
    return lose_link(ETIMEDOUT, "resync: reconnecting");
  }
  error_ = {hal::Status::timeout, ETIMEDOUT, 0, "resync: reconnecting"};
  return hal::Status::timeout;
}

// The link is lost: close it, schedule the first reconnect after the initial backoff.
hal::Status ModbusBackend::lose_link(int errnum, const char* op) noexcept {
  ++counts_.disconnects;
  close_link();
  timeout_run_ = 0;
  backoff_s_ = cfg_.reconnect_initial_s;
  next_reconnect_ns_ = now_ns() + static_cast<std::int64_t>(backoff_s_ * 1e9);
  error_ = {hal::Status::disconnected, errnum, 0, op};
  return hal::Status::disconnected;
}

hal::Status ModbusBackend::fail(int errnum, const char* op) noexcept {
  hal::Status s = classify_error(errnum);
  std::uint32_t fault = 0;
  switch (s) {
    case hal::Status::device_fault:
      fault = kFaultExceptionBase + exception_code(errnum);
      ++counts_.exceptions;
      break;
    case hal::Status::timeout:
      ++counts_.timeouts;
      if (++timeout_run_ >= cfg_.timeouts_before_disconnect && cfg_.timeouts_before_disconnect > 0) {
        s = hal::Status::disconnected;
      } else if (!resync()) {
        s = hal::Status::disconnected;
      }
      break;
    case hal::Status::comm_error:
      if (errnum == EMBBADCRC) ++counts_.crc_errors;
      ++counts_.comm_errors;
      if (!resync()) s = hal::Status::disconnected;
      break;
    default: break;
  }
  if (s == hal::Status::disconnected) return lose_link(errnum, op);
  error_ = {s, errnum, fault, op};
  return s;
}

hal::Status ModbusBackend::transact_write(bool with_read) noexcept {
  const Block cb = codec_->command_block();
  const std::int64_t t0 = wall_ns();
  int rc = 0;
  if (with_read) {
    const Block fb = codec_->feedback_block();
    rc = modbus_write_and_read_registers(ctx_->mb, cb.start, cb.count, tx_.data(), fb.start, fb.count, rx_.data());
  } else {
    rc = modbus_write_registers(ctx_->mb, cb.start, cb.count, tx_.data());
  }
  const int err = errno;
  const std::int64_t t1 = wall_ns();  // a transaction's duration is wall time, whatever the loop's clock
  counts_.max_transaction_us = std::max(counts_.max_transaction_us, static_cast<double>(t1 - t0) * 1e-3);
  if (rc < 0) return fail(err, with_read ? "FC23 write-and-read" : "FC16 write");
  timeout_run_ = 0;
  wrote_since_read_ = true;
  ++counts_.cycles_written;
  if (with_read) {
    rx_fresh_ = true;
    rx_stamp_ns_ = now_ns();
  }
  return hal::Status::ok;
}

hal::Status ModbusBackend::transact_read() noexcept {
  const Block fb = codec_->feedback_block();
  const std::int64_t t0 = wall_ns();
  const int rc = cfg_.feedback == FeedbackFunction::input
                     ? modbus_read_input_registers(ctx_->mb, fb.start, fb.count, rx_.data())
                     : modbus_read_registers(ctx_->mb, fb.start, fb.count, rx_.data());
  const int err = errno;
  const std::int64_t t1 = wall_ns();  // a transaction's duration is wall time, whatever the loop's clock
  counts_.max_transaction_us = std::max(counts_.max_transaction_us, static_cast<double>(t1 - t0) * 1e-3);
  if (rc < 0) return fail(err, cfg_.feedback == FeedbackFunction::input ? "FC04 read" : "FC03 read");
  timeout_run_ = 0;
  rx_stamp_ns_ = now_ns();
  ++counts_.feedback_reads;
  return hal::Status::ok;
}

void ModbusBackend::abandon_connect() noexcept {
  if (connect_fd_ >= 0) ::close(connect_fd_);
  connect_fd_ = -1;
}

// TCP: a non-blocking connect, polled for writability once per call (so across cycles), then
// the descriptor is handed to libmodbus (modbus_set_socket: libmodbus itself connects with a
// non-blocking socket, and modbus_close closes a socket set this way). 1: connected, 0: still
// connecting, -1: failed (errno). `wait_s` bounds a wait for the connect (stop() only).
int ModbusBackend::poll_connect(double wait_s) noexcept {
  if (connect_fd_ < 0) {
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(cfg_.port);
    if (inet_pton(AF_INET, cfg_.host.c_str(), &sa.sin_addr) != 1) return -1;  // validate() refused it already
    connect_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (connect_fd_ < 0) return -1;
    const int one = 1;
    ::setsockopt(connect_fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    connect_deadline_ns_ =
        now_ns() + static_cast<std::int64_t>(std::max(cfg_.enable_timeout_s, response_timeout_s_) * 1e9);
    if (::connect(connect_fd_, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0 && errno != EINPROGRESS) {
      const int err = errno;
      abandon_connect();
      errno = err;
      return -1;
    }
  }
  pollfd p{connect_fd_, POLLOUT, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(std::max(0.0, wait_s) * 1e3));
  if (ready == 0) {
    if (now_ns() <= connect_deadline_ns_) return 0;
    abandon_connect();
    errno = ETIMEDOUT;
    return -1;
  }
  int err = 0;
  socklen_t len = sizeof err;
  if (ready < 0 || ::getsockopt(connect_fd_, SOL_SOCKET, SO_ERROR, &err, &len) != 0 || err != 0) {
    abandon_connect();
    errno = err != 0 ? err : ECONNREFUSED;
    return -1;
  }
  modbus_set_socket(ctx_->mb, connect_fd_);
  connect_fd_ = -1;
  return 1;
}

hal::Status ModbusBackend::try_reconnect(double wait_s) noexcept {
  if (connect_fd_ < 0 && now_ns() < next_reconnect_ns_) return hal::Status::disconnected;
  if (connect_fd_ < 0) ++counts_.reconnect_attempts;
  const double backoff = backoff_s_;
  auto retry_later = [this, backoff](int err, const char* op) {
    close_link();
    abandon_connect();
    backoff_s_ = std::min(2.0 * backoff, cfg_.reconnect_max_s);
    next_reconnect_ns_ = now_ns() + static_cast<std::int64_t>(backoff_s_ * 1e9);
    error_ = {hal::Status::disconnected, err, 0, op};
    return hal::Status::disconnected;
  };
  if (cfg_.transport == Transport::tcp) {
    const int c = poll_connect(wait_s);
    if (c < 0) return retry_later(errno, "reconnect");
    if (c == 0) {
      ++counts_.connect_pending;
      error_ = {hal::Status::disconnected, 0, 0, "reconnect: connecting"};
      return hal::Status::disconnected;
    }
  } else if (modbus_connect(ctx_->mb) != 0) {  // opening a serial device does not wait for a peer
    return retry_later(errno, "reconnect");
  }
  link_ = Link::up;
  modbus_flush(ctx_->mb);
  if (transact_read() != hal::Status::ok) return retry_later(error_.errnum, "reconnect: feedback read");
  state_ = codec_->decode({rx_.data(), codec_->feedback_block().count});
  if ((state_.statusword & kStatusFault) != 0) {  // e.g. the watchdog tripped while we were away
    hold_at_measured();
    cmd_.controlword = kControlFaultReset;
    (void)codec_->encode(cmd_, tx_);
    if (transact_write(false) != hal::Status::ok) return retry_later(error_.errnum, "reconnect: fault reset");
  }
  const bool resume = mode_ == Mode::following && cfg_.resume_after_reconnect;
  hold_at_measured();
  if (resume) {
    cmd_.controlword = kControlEnable;
    (void)codec_->encode(cmd_, tx_);
  }
  if (transact_write(false) != hal::Status::ok) return retry_later(error_.errnum, "reconnect: enable/hold");
  if (mode_ == Mode::following && !resume) mode_ = Mode::held_after_reconnect;
  ++counts_.reconnects;
  backoff_s_ = cfg_.reconnect_initial_s;
  rx_fresh_ = false;
  wrote_since_read_ = false;
  stall_count_ = 0;
  frozen_since_ns_ = 0;
  if (transact_read() != hal::Status::ok) return error_.status;
  return hal::Status::ok;
}

}  // namespace rotrax::modbus
