// A bounded single-producer single-consumer queue (Lamport's ring with acquire/release indices):
// the target reader's thread pushes, the control loop pops. Storage is sized in the constructor;
// push() and pop() never allocate, lock or block. T is a fixed-size aggregate (no heap member).
// Invariant: 0 <= tail - head <= capacity; head_ is written only by the consumer, tail_ only by the
// producer; a slot is written before tail_ is published (release) and read after it is seen (acquire).
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>

namespace rotrax::stream {

template <class T>
class SpscQueue {
  static_assert(std::is_copy_assignable_v<T> && std::is_default_constructible_v<T>,
                "SpscQueue holds fixed-size items copied without allocation");

 public:
  explicit SpscQueue(std::size_t capacity) : capacity_(capacity), slots_(new T[capacity]) {
    if (capacity == 0) throw std::invalid_argument("SpscQueue: capacity must be >= 1");
  }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer: false when full (nothing is written).
  bool push(const T& item) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) >= capacity_) return false;
    slots_[tail % capacity_] = item;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  // Consumer: the oldest item without removing it; nullptr when empty.
  [[nodiscard]] const T* front() const noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[head % capacity_];
  }
  // Consumer: removes the oldest item (after front() returned it).
  void pop_front() noexcept { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  bool pop(T& out) noexcept {
    const T* f = front();
    if (f == nullptr) return false;
    out = *f;
    pop_front();
    return true;
  }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::size_t size() const noexcept {
    return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
  }

 private:
  std::size_t capacity_;
  std::unique_ptr<T[]> slots_;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace rotrax::stream
