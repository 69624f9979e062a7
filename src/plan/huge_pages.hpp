// Large per-plan arrays (the c2 planner's, tens of MB at 100 000 waypoints): advised to
// transparent huge pages on Linux, so that first touching fresh memory takes one page fault per
// 2 MB instead of one per 4 KB. Measured on the project's 2-core VM (scratch test, 20 MB touched
// once per allocation): 146 ms per allocation without the advice (~28 us per 4 KB fault), 1.9 ms
// with it. Advice only: the memory is ordinary heap memory either way (elsewhere a no-op).
// Private to src/plan.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace rotrax::plan_detail {

// Advises the 2 MB-aligned pages inside [p, p + bytes) (none when it spans less than one).
inline void advise_huge_pages(const void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

// n default-initialized elements (not zero-filled: the caller writes each before reading it).
template <class T>
std::unique_ptr<T[]> big_array(std::size_t n) {
  std::unique_ptr<T[]> a(new T[n]);
  advise_huge_pages(a.get(), n * sizeof(T));
  return a;
}

// An empty vector with room for n elements, advised before anything touches it.
template <class T>
std::vector<T> big_vector(std::size_t n) {
  std::vector<T> v;
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
  return v;
}

}  // namespace rotrax::plan_detail
