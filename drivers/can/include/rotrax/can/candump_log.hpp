// A candump-format log of frames, one line each: "(seconds.micros) iface ID#DATA" (can-utils
// `candump -L`; python-can's CanutilsLogReader reads it too). Error frames are logged with the
// CAN_ERR_FLAG bit in an 8-digit id, remote frames as "ID#R". The file is opened at configure time
// with a fixed buffer, so write() does not allocate.
#pragma once

#include <cstdio>
#include <cstddef>
#include <string>
#include <string_view>

#include "rotrax/can/frame.hpp"

namespace rotrax::can {

// Formats one line (no newline) into `out`, returns its length. `out` holds at least kCandumpLineMax chars.
inline constexpr std::size_t kCandumpLineMax = 96;
std::size_t format_candump(const Frame& f, std::int64_t realtime_ns, std::string_view iface, char* out) noexcept;

class CandumpLog {
 public:
  CandumpLog() = default;
  // Throws std::system_error naming the path when it cannot be created.
  CandumpLog(const std::string& path, std::string iface);
  CandumpLog(CandumpLog&& other) noexcept;
  CandumpLog& operator=(CandumpLog&& other) noexcept;
  CandumpLog(const CandumpLog&) = delete;
  CandumpLog& operator=(const CandumpLog&) = delete;
  ~CandumpLog();

  [[nodiscard]] bool is_open() const noexcept { return file_ != nullptr; }
  // Appends one line; `realtime_ns` is the frame's time (CLOCK_REALTIME [ns]).
  void write(const Frame& f, std::int64_t realtime_ns) noexcept;
  void flush() noexcept;

 private:
  std::FILE* file_ = nullptr;
  std::string iface_;
  std::string buffer_;  // stdio buffer, sized once
};

}  // namespace rotrax::can
