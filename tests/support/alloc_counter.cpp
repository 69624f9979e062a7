// Counting replacements of the global operator new and delete (see alloc_counter.hpp).
#include "alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {

std::atomic<std::size_t> g_allocations{0};
thread_local std::size_t t_allocations = 0;

void* counted(std::size_t size, std::size_t align) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
  if (size == 0) size = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(size);
  return std::aligned_alloc(align, (size + align - 1) / align * align);  // a multiple of align
}

void* counted_or_throw(std::size_t size, std::size_t align) {
  if (void* p = counted(size, align)) return p;
  throw std::bad_alloc();
}

}  // namespace

namespace rotrax::test {
std::size_t allocations() noexcept { return g_allocations.load(std::memory_order_relaxed); }
std::size_t thread_allocations() noexcept { return t_allocations; }
}  // namespace rotrax::test

// Not inlined, so that GCC does not see malloc and free behind new and delete
// (-Wmismatched-new-delete).
#define ROTRAX_REPLACED [[gnu::noinline]]
ROTRAX_REPLACED void* operator new(std::size_t n) { return counted_or_throw(n, 0); }
ROTRAX_REPLACED void* operator new[](std::size_t n) { return counted_or_throw(n, 0); }
ROTRAX_REPLACED void* operator new(std::size_t n, std::align_val_t a) {
  return counted_or_throw(n, static_cast<std::size_t>(a));
}
ROTRAX_REPLACED void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_or_throw(n, static_cast<std::size_t>(a));
}
ROTRAX_REPLACED void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n, 0); }
ROTRAX_REPLACED void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n, 0); }
ROTRAX_REPLACED void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted(n, static_cast<std::size_t>(a));
}
ROTRAX_REPLACED void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted(n, static_cast<std::size_t>(a));
}
ROTRAX_REPLACED void operator delete(void* p) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete[](void* p) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete(void* p, std::size_t) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
ROTRAX_REPLACED void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
#undef ROTRAX_REPLACED
