// A candump-format log of frames, one line each: "(seconds.micros) iface ID#DATA" (can-utils
// `candump -L`; python-can's CanutilsLogReader reads it too). Error frames are logged with the
// CAN_ERR_FLAG bit in an 8-digit id, remote frames as "ID#R".
//
// Nothing slow on the caller's thread (the control loop): write() copies the frame into a
// single-producer single-consumer ring of fixed capacity (allocated in the constructor) and
// returns; a drain thread owned by the log formats the lines and does the fwrite. When the ring is
// full the frame is dropped and counted (dropped()), never waited for. The same scheme as the run
// log (control/log_ring.hpp), over frames instead of cycle records.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "rotrax/can/frame.hpp"

namespace rotrax::can {

// Formats one line (no newline) into `out`, returns its length. `out` holds at least kCandumpLineMax chars.
inline constexpr std::size_t kCandumpLineMax = 96;
std::size_t format_candump(const Frame& f, std::int64_t realtime_ns, std::string_view iface, char* out) noexcept;

class CandumpLog {
 public:
  static constexpr std::size_t kDefaultCapacity = 8192;  // [frames] ~ 8 s of a busy 1 kHz, 2-drive bus
  // Opens `path` and starts the drain thread, which writes what is queued every `poll`.
  // `capacity` is rounded up to a power of two (>= 2). Throws std::system_error naming the path
  // when it cannot be created.
  CandumpLog(const std::string& path, std::string iface, std::size_t capacity = kDefaultCapacity,
             std::chrono::milliseconds poll = std::chrono::milliseconds(5));
  CandumpLog(const CandumpLog&) = delete;
  CandumpLog& operator=(const CandumpLog&) = delete;
  // Stops the drain thread, writes what is left and closes the file.
  ~CandumpLog();

  // Queues one line; `realtime_ns` is the frame's time (CLOCK_REALTIME [ns]). Lock-free, does not
  // allocate, never blocks: false (and counted) when the ring is full. One producer thread only.
  bool write(const Frame& f, std::int64_t realtime_ns) noexcept;
  // Waits until the drain thread has written every frame queued so far, then fflush. Not for the
  // real-time thread (lifecycle calls: activate, deactivate). Called by the producer thread.
  void flush() noexcept;

  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t queued() const noexcept { return head_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::size_t capacity() const noexcept { return slots_.size(); }
  // Failed writes (a short fwrite, or an fflush/stream error at flush()): non-zero means the log on
  // disk is incomplete. The CAN backend reports it as the counter can_log_write_errors, and
  // `rotrax run` then fails (exit 1) naming the log.
  [[nodiscard]] std::uint64_t write_errors() const noexcept { return write_errors_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    Frame frame;
    std::int64_t realtime_ns = 0;
  };
  void run();
  void drain() noexcept;

  std::FILE* file_ = nullptr;
  std::string iface_;
  std::string buffer_;  // stdio buffer, sized once
  std::vector<Slot> slots_;
  std::size_t mask_;
  std::chrono::milliseconds poll_;
  alignas(64) std::atomic<std::uint64_t> head_{0};     // next write (producer)
  alignas(64) std::atomic<std::uint64_t> tail_{0};     // next read (drain thread)
  alignas(64) std::atomic<std::uint64_t> written_{0};  // frames handed to fwrite (drain thread)
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  std::mutex wake_mutex_;  // only the drain thread's sleep and stop use it, never write()
  std::condition_variable wake_;
  bool stopping_ = false;         // under wake_mutex_
  bool flush_requested_ = false;  // under wake_mutex_
  std::thread thread_;
};

}  // namespace rotrax::can
