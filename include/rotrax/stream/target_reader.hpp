// The reader of a target stream (`rotrax run --targets SOURCE`): a thread of its own, off the
// real-time path, reads lines from standard input ("-") or datagrams from a UDP socket
// ("udp:ADDRESS:PORT", an IPv4 literal, port 0 = any free one), parses each (target_line.hpp) and
// hands the valid ones to the loop through a bounded SPSC queue (spsc_queue.hpp). When the queue is
// full the reader waits for room (a recorded stream replayed at once is not dropped; the loop never
// waits for the reader, except on simulated time, see StreamInput). Bad lines are counted by error
// and the first is kept with its line number; nothing else happens to them.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <thread>

#include "rotrax/stream/plan_store.hpp"
#include "rotrax/stream/spsc_queue.hpp"
#include "rotrax/stream/target_line.hpp"

namespace rotrax::stream {

enum class ReaderState : std::uint8_t {
  reading,  // has more to read now, or waits for room in the queue
  idle,     // standard input: everything written so far has been read (a pipe with nothing in it)
  ended,    // end of file, a read error, or stopped
};

struct ReaderCounts {
  std::uint64_t lines = 0;                   // lines / datagrams read (ignored ones included)
  std::uint64_t ignored = 0;                 // empty or '#' comment
  std::uint64_t valid = 0;                   // handed to the loop
  std::uint64_t rejected = 0;                // bad lines
  std::array<std::uint64_t, 16> by_error{};  // rejected, indexed by LineError
  std::uint64_t first_error_line = 0;        // 1-based; 0: none
  LineError first_error = LineError::none;
  std::size_t first_error_column = 0;
  std::string read_error;  // why reading ended early (empty: end of file / stopped)
};

class TargetReader {
 public:
  // Parses the source and opens it (binds the socket): std::invalid_argument naming the source and
  // what was expected, std::system_error when the socket cannot be bound.
  explicit TargetReader(std::string_view source, std::size_t capacity = 1024);
  ~TargetReader();  // stop() and join
  TargetReader(const TargetReader&) = delete;
  TargetReader& operator=(const TargetReader&) = delete;

  // `plan,` lines are loaded into `plans` on the reader's thread before they are queued (their
  // TargetLine::plan_slot names the slot; -1 when refused). Without it they pass as they are (and
  // the loop refuses them). Before start().
  void set_plans(PlanStore* plans) noexcept { plans_ = plans; }
  void start();          // starts the thread (once)
  void stop() noexcept;  // wakes the thread and joins it

  [[nodiscard]] SpscQueue<TargetLine>& queue() noexcept { return queue_; }
  [[nodiscard]] ReaderState state() const noexcept { return state_.load(std::memory_order_acquire); }
  // The largest @T handed to the loop so far [s] (-1: none; infinite once a `stop` was queued).
  [[nodiscard]] double horizon() const noexcept { return horizon_.load(std::memory_order_acquire); }
  [[nodiscard]] bool udp() const noexcept { return udp_; }
  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }  // the bound UDP port
  // Valid after stop().
  [[nodiscard]] const ReaderCounts& counts() const noexcept { return counts_; }

 private:
  void run() noexcept;
  void handle(std::string_view line) noexcept;
  void read_stdin() noexcept;
  void read_udp() noexcept;

  SpscQueue<TargetLine> queue_;
  PlanStore* plans_ = nullptr;
  bool udp_ = false;
  int fd_ = -1;
  int wake_[2] = {-1, -1};  // a pipe: stop() writes to wake the thread
  std::uint16_t port_ = 0;
  std::atomic<ReaderState> state_{ReaderState::reading};
  std::atomic<double> horizon_{-1.0};
  std::atomic<bool> stopping_{false};
  ReaderCounts counts_;
  std::thread thread_;
};

}  // namespace rotrax::stream
