#include "rotrax/control/log_ring.hpp"

#include <bit>
#include <chrono>

namespace rotrax {

LogRing::LogRing(std::size_t capacity)
    : slots_(std::bit_ceil(capacity < 2 ? std::size_t{2} : capacity)), mask_(slots_.size() - 1) {}

bool LogRing::push(const LogRecord& record) noexcept {
  const auto head = head_.load(std::memory_order_relaxed);
  // Full when the producer is a whole ring ahead of the consumer.
  if (head - tail_.load(std::memory_order_acquire) >= slots_.size()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  slots_[head & mask_] = record;
  head_.store(head + 1, std::memory_order_release);
  return true;
}

bool LogRing::pop(LogRecord& out) noexcept {
  const auto tail = tail_.load(std::memory_order_relaxed);
  if (tail == head_.load(std::memory_order_acquire)) return false;
  out = slots_[tail & mask_];
  tail_.store(tail + 1, std::memory_order_release);
  return true;
}

LogDrain::LogDrain(LogRing& ring, Sink sink, std::chrono::milliseconds poll)
    : ring_(ring), sink_(std::move(sink)), poll_(poll), thread_([this] {
        while (running_.load(std::memory_order_acquire)) {
          drain();
          std::this_thread::sleep_for(poll_);
        }
      }) {}

LogDrain::~LogDrain() { stop(); }

void LogDrain::stop() {
  if (thread_.joinable()) {
    running_.store(false, std::memory_order_release);
    thread_.join();
  }
  drain();
}

void LogDrain::drain() {
  LogRecord record;
  while (ring_.pop(record)) sink_(record);
}

}  // namespace rotrax
