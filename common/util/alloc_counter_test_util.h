// Counts every global operator new of a test binary, for tests of the "no
// allocation per step" contracts.
//
// Include this header in exactly ONE source file of a test binary (it
// defines the replaceable global operator new / delete, which must be
// defined once per program, and cannot be inline); give such a test its own
// binary so other tests' allocations are not counted.
#ifndef DTD3_COMMON_UTIL_ALLOC_COUNTER_TEST_UTIL_H_
#define DTD3_COMMON_UTIL_ALLOC_COUNTER_TEST_UTIL_H_

#include <atomic>
#include <cstdlib>
#include <new>

namespace dtd3::testing {
// Allocations since the program started.
inline std::atomic<long> g_allocations{0};
inline long Allocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace dtd3::testing

// The replacements pair malloc with free; GCC cannot see that and warns.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t size) {
  dtd3::testing::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

#endif  // DTD3_COMMON_UTIL_ALLOC_COUNTER_TEST_UTIL_H_
