#include "rotrax/can/candump_log.hpp"

#include <linux/can.h>

#include <bit>
#include <cerrno>
#include <system_error>
#include <utility>

namespace rotrax::can {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

char* put_hex(char* p, std::uint32_t v, int digits) noexcept {
  for (int i = digits - 1; i >= 0; --i) *p++ = kHex[(v >> (4 * i)) & 0xF];
  return p;
}

char* put_decimal(char* p, std::uint64_t v, int min_digits) noexcept {
  char tmp[24];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 || n < min_digits);
  while (n > 0) *p++ = tmp[--n];
  return p;
}

}  // namespace

std::size_t format_candump(const Frame& f, std::int64_t realtime_ns, std::string_view iface, char* out) noexcept {
  char* p = out;
  const std::uint64_t us = realtime_ns > 0 ? static_cast<std::uint64_t>(realtime_ns) / 1000 : 0;
  *p++ = '(';
  p = put_decimal(p, us / 1'000'000, 1);
  *p++ = '.';
  p = put_decimal(p, us % 1'000'000, 6);
  *p++ = ')';
  *p++ = ' ';
  const std::size_t name_len = iface.size() < 16 ? iface.size() : 16;
  for (std::size_t i = 0; i < name_len; ++i) *p++ = iface[i];
  *p++ = ' ';
  // candump -L: 3 hex digits for standard ids, 8 for extended ids and error frames.
  if (f.error) {
    p = put_hex(p, (f.id & CAN_ERR_MASK) | CAN_ERR_FLAG, 8);
  } else if (f.extended) {
    p = put_hex(p, f.id & CAN_EFF_MASK, 8);
  } else {
    p = put_hex(p, f.id & CAN_SFF_MASK, 3);
  }
  *p++ = '#';
  if (f.rtr) {
    *p++ = 'R';
  } else {
    const std::uint8_t len = f.len <= 8 ? f.len : 8;
    for (std::uint8_t i = 0; i < len; ++i) p = put_hex(p, f.data[i], 2);
  }
  return static_cast<std::size_t>(p - out);
}

CandumpLog::CandumpLog(const std::string& path, std::string iface, std::size_t capacity, std::chrono::milliseconds poll)
    : iface_(std::move(iface)),
      slots_(std::bit_ceil(capacity < 2 ? std::size_t{2} : capacity)),
      mask_(slots_.size() - 1),
      poll_(poll) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::system_error(errno, std::generic_category(), "cannot create the CAN log '" + path + "'");
  }
  buffer_.resize(1 << 16);
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
  thread_ = std::thread([this] { run(); });
}

CandumpLog::~CandumpLog() {
  {
    const std::lock_guard<std::mutex> lock(wake_mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
  drain();
  std::fclose(file_);
}

// The drain thread: sleeps first (so that a long `poll` lets a test fill the ring), then writes.
void CandumpLog::run() {
  std::unique_lock<std::mutex> lock(wake_mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, poll_, [this] { return stopping_ || flush_requested_; });
    flush_requested_ = false;
    lock.unlock();
    drain();
    lock.lock();
  }
}

void CandumpLog::drain() noexcept {
  char line[kCandumpLineMax + 1];
  auto tail = tail_.load(std::memory_order_relaxed);
  const auto head = head_.load(std::memory_order_acquire);
  for (; tail != head; ++tail) {
    const Slot& s = slots_[tail & mask_];
    const std::size_t n = format_candump(s.frame, s.realtime_ns, iface_, line);
    tail_.store(tail + 1, std::memory_order_release);  // the slot is copied out into `line`
    line[n] = '\n';
    if (std::fwrite(line, 1, n + 1, file_) != n + 1) write_errors_.fetch_add(1, std::memory_order_relaxed);
    written_.fetch_add(1, std::memory_order_release);
  }
}

bool CandumpLog::write(const Frame& f, std::int64_t realtime_ns) noexcept {
  const auto head = head_.load(std::memory_order_relaxed);
  // Full when the producer is a whole ring ahead of the drain thread.
  if (head - tail_.load(std::memory_order_acquire) >= slots_.size()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  Slot& s = slots_[head & mask_];
  s.frame = f;
  s.realtime_ns = realtime_ns;
  head_.store(head + 1, std::memory_order_release);
  return true;
}

void CandumpLog::flush() noexcept {
  const auto target = head_.load(std::memory_order_relaxed);
  while (written_.load(std::memory_order_acquire) < target) {
    {
      const std::lock_guard<std::mutex> lock(wake_mutex_);
      flush_requested_ = true;
    }
    wake_.notify_one();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // stdio locks the FILE against the drain thread's fwrite. A full device shows here at the latest.
  if (std::fflush(file_) != 0 || std::ferror(file_) != 0) write_errors_.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace rotrax::can
