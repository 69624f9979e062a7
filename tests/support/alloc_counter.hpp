// The one allocation counter of the tests: alloc_counter.cpp replaces every form of the global
// operator new and delete (plain, array, aligned, nothrow, sized) of the binary that links the
// `rotrax_test_alloc_counter` object library, and counts each operator new call. The replacements
// call malloc / aligned_alloc and free, which AddressSanitizer and ThreadSanitizer intercept, so
// the count is right in sanitized builds too (the allocation tests run there; ASan's own
// new/delete mismatch check is what a sanitized run gives up in these binaries).
// Allocations through malloc directly (stdio buffers, libmodbus) are not counted.
#pragma once

#include <cstddef>

namespace rotrax::test {

// Calls of operator new since the start of the program, all threads.
[[nodiscard]] std::size_t allocations() noexcept;
// Calls of operator new by the calling thread (a peer's or a drain thread's own are not counted).
[[nodiscard]] std::size_t thread_allocations() noexcept;

}  // namespace rotrax::test
