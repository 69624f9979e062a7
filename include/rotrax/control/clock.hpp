// The control loop's time source, injectable: the monotonic system clock with absolute-deadline
// sleeps for real runs, a manual clock for tests (sleeping jumps to the deadline, never waits).
#pragma once

#include <cstdint>

namespace rotrax {

class Clock {
 public:
  virtual ~Clock() = default;
  // [ns] monotonic time.
  [[nodiscard]] virtual std::int64_t now_ns() noexcept = 0;
  // Returns at or after `deadline_ns` [ns] (at once if it has passed).
  virtual void sleep_until(std::int64_t deadline_ns) noexcept = 0;
};

// CLOCK_MONOTONIC; sleep_until uses clock_nanosleep(TIMER_ABSTIME), retried on EINTR.
class MonotonicClock final : public Clock {
 public:
  [[nodiscard]] std::int64_t now_ns() noexcept override;
  void sleep_until(std::int64_t deadline_ns) noexcept override;
};

// Test clock: time moves only when told. sleep_until jumps to the deadline plus a fixed wake-up
// latency; advance() lets a test (or a test backend) spend time inside a cycle, e.g. an overrun.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t start_ns = 0) noexcept : now_(start_ns) {}
  [[nodiscard]] std::int64_t now_ns() noexcept override { return now_; }
  void sleep_until(std::int64_t deadline_ns) noexcept override {
    if (deadline_ns > now_) now_ = deadline_ns;
    now_ += wake_latency_ns_;
  }
  void advance(std::int64_t ns) noexcept { now_ += ns; }
  void set_wake_latency(std::int64_t ns) noexcept { wake_latency_ns_ = ns; }

 private:
  std::int64_t now_;
  std::int64_t wake_latency_ns_ = 0;
};

}  // namespace rotrax
