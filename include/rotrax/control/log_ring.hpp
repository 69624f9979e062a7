// Per-cycle log without blocking the loop: a single-producer single-consumer ring of fixed
// records (capacity fixed at construction; push drops and counts when full) and a drain thread
// that hands records to a non-real-time sink (e.g. the CSV writer of `rotrax run --log`).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "rotrax/hal/command.hpp"

namespace rotrax {

enum class LoopPhase : std::uint8_t { motion, goal, stop };

// One control cycle: the setpoint due at this cycle (written one cycle earlier) and the feedback
// measured at it.
struct LogRecord {
  std::uint64_t cycle = 0;
  double time = 0.0;  // [s] loop time since the first cycle
  LoopPhase phase = LoopPhase::motion;
  bool fresh = false;  // feedback was fresh this cycle
  std::uint8_t axes = 0;
  Setpoint setpoint;                        // what the axes should be at now
  std::array<double, kMaxAxes> command{};   // [rad] streamed axis values of `setpoint`
  std::array<double, kMaxAxes> position{};  // [rad] measured
  std::array<double, kMaxAxes> velocity{};  // [rad/s] measured
  std::array<double, kMaxAxes> error{};     // [rad] command - position
};

class LogRing {
 public:
  explicit LogRing(std::size_t capacity);  // rounded up to a power of two, >= 2

  // Producer (the loop): false when full (the record is dropped and counted).
  bool push(const LogRecord& record) noexcept;
  // Consumer: false when empty.
  bool pop(LogRecord& out) noexcept;

  [[nodiscard]] std::size_t capacity() const noexcept { return slots_.size(); }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<LogRecord> slots_;
  std::size_t mask_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next write (producer)
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next read (consumer)
  std::atomic<std::uint64_t> dropped_{0};
};

// Drains a ring on its own thread every `poll` until stopped; stop() drains what is left.
class LogDrain {
 public:
  using Sink = std::function<void(const LogRecord&)>;
  LogDrain(LogRing& ring, Sink sink, std::chrono::milliseconds poll = std::chrono::milliseconds(5));
  ~LogDrain();
  LogDrain(const LogDrain&) = delete;
  LogDrain& operator=(const LogDrain&) = delete;
  void stop();

 private:
  void drain();
  LogRing& ring_;
  Sink sink_;
  std::chrono::milliseconds poll_;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

}  // namespace rotrax
