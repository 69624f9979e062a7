// The bezier warp's working arrays (time_warp.cpp, warp_passes.cpp). Private to src/plan.
//
// A plan of N waypoints needs about 200 bytes of scratch per grid interval, 64 N intervals: 1.3 GB
// for 100 000 waypoints, fresh memory on every such call. First touching fresh memory costs a page
// fault per 4 KiB page, and on this project's virtual machines a fault costs microseconds: writing
// 256 MB of fresh memory took 780-1030 ms with 4 KiB pages and 25-430 ms with 2 MiB pages
// (measured in session 10). That is much of why planning grew faster than linearly in N.
// HugeAlloc therefore hands out blocks of 2 MiB and more 2 MiB-aligned and advises them as
// transparent huge pages (Linux madvise MADV_HUGEPAGE; only advice: where the kernel declines,
// or elsewhere, the memory is ordinary). Smaller blocks come from std::allocator.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace rotrax::warp {

template <class T>
struct HugeAlloc {
  using value_type = T;
  static constexpr std::size_t kHuge = std::size_t{2} << 20;  // a huge page [bytes]

  HugeAlloc() noexcept = default;
  template <class U>
  HugeAlloc(const HugeAlloc<U>& /*unused*/) noexcept {}  // implicit: the rebind of allocators

  [[nodiscard]] T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T) - kHuge) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHuge) return std::allocator<T>{}.allocate(n);
    const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = nullptr;
    if (posix_memalign(&p, kHuge, rounded) != 0) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: its failure leaves ordinary pages
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHuge) {
      std::allocator<T>{}.deallocate(p, n);
    } else {
      std::free(p);  // from posix_memalign
    }
  }
  friend bool operator==(const HugeAlloc& /*unused*/, const HugeAlloc& /*unused*/) noexcept { return true; }
  friend bool operator!=(const HugeAlloc& /*unused*/, const HugeAlloc& /*unused*/) noexcept { return false; }
};

// A vector in such memory.
template <class T>
using Buf = std::vector<T, HugeAlloc<T>>;

}  // namespace rotrax::warp
