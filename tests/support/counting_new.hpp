// A counting replacement of the global operator new for allocation tests: include it in exactly
// one source file of a test binary (it defines the replaceable functions); read the count with
// rotrax::test::allocations(). Not for sanitizer builds (ASan replaces operator new itself).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace rotrax::test {
inline std::atomic<std::size_t>& allocation_counter() noexcept {
  static std::atomic<std::size_t> n{0};
  return n;
}
inline std::size_t allocations() noexcept { return allocation_counter().load(std::memory_order_relaxed); }
}  // namespace rotrax::test

void* operator new(std::size_t size) {
  rotrax::test::allocation_counter().fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  rotrax::test::allocation_counter().fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return ::operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
