#include "rotrax/can/candump_log.hpp"

#include <linux/can.h>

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

CandumpLog::CandumpLog(const std::string& path, std::string iface) : iface_(std::move(iface)) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::system_error(errno, std::generic_category(), "cannot create the CAN log '" + path + "'");
  }
  buffer_.resize(1 << 16);
  std::setvbuf(file_, buffer_.data(), _IOFBF, buffer_.size());
}

CandumpLog::CandumpLog(CandumpLog&& o) noexcept
    : file_(std::exchange(o.file_, nullptr)), iface_(std::move(o.iface_)), buffer_(std::move(o.buffer_)) {}

CandumpLog& CandumpLog::operator=(CandumpLog&& o) noexcept {
  if (this != &o) {
    if (file_ != nullptr) std::fclose(file_);
    file_ = std::exchange(o.file_, nullptr);
    iface_ = std::move(o.iface_);
    buffer_ = std::move(o.buffer_);
  }
  return *this;
}

CandumpLog::~CandumpLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void CandumpLog::write(const Frame& f, std::int64_t realtime_ns) noexcept {
  if (file_ == nullptr) return;
  char line[kCandumpLineMax + 1];
  const std::size_t n = format_candump(f, realtime_ns, iface_, line);
  line[n] = '\n';
  std::fwrite(line, 1, n + 1, file_);
}

void CandumpLog::flush() noexcept {
  if (file_ != nullptr) std::fflush(file_);
}

}  // namespace rotrax::can
