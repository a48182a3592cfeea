// ZeroedAllocator: a std::vector allocator for the table's ring, whose
// memory comes zeroed from the kernel and whose value-initialisation writes
// nothing, so `ZeroedVector<float> v(n)` is all zeros as with
// std::allocator, but its pages are only mapped in when a slot is first
// written. A 1M-transition table of 72-value observations (600 MB) then
// starts in milliseconds and costs memory as it fills, instead of writing
// 600 MB of zeros at start (measured: 2.4 s and 805 MB resident before the
// replay server could serve).
// Blocks of kHugeBlockBytes or more are anonymous mappings advised for
// transparent huge pages (MADV_HUGEPAGE; used where
// /sys/kernel/mm/transparent_hugepage/enabled allows `madvise`): a filling
// table then takes one page fault per 2 MB instead of one per 4 KB. With
// 4 KB pages the faults of first touch held one writer's stored rate to a
// third of the wrapped table's (docs/BENCHMARKS.md, bench transport).
// Smaller blocks come from calloc.
// PrefaultZeroed maps in a range ahead of a writer in one call: in this
// machine's VM a page fault costs about 30 times what zeroing the page
// does (docs/BENCHMARKS.md), so a filling table that faulted page by page
// fell behind its DDS reader, whose queue then grew and slowed the receive
// thread further.
// Only for vectors sized once at construction: a resize that grows into
// capacity left by an earlier shrink would not zero those elements.
#ifndef DTD3_REPLAY_SERVER_ZEROED_ALLOCATOR_H_
#define DTD3_REPLAY_SERVER_ZEROED_ALLOCATOR_H_

#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace dtd3::replay {

template <typename T>
struct ZeroedAllocator {
  static_assert(std::is_trivial_v<T>, "ZeroedAllocator is for plain numbers: zero bytes must be a zero value");
  using value_type = T;

  ZeroedAllocator() = default;
  template <typename U>
  ZeroedAllocator(const ZeroedAllocator<U>&) noexcept {}

  static constexpr size_t kHugeBlockBytes = size_t{4} << 20;

  T* allocate(size_t n) {
    if (n > SIZE_MAX / sizeof(T)) throw std::bad_alloc();
    const size_t bytes = n * sizeof(T);
    if (bytes >= kHugeBlockBytes) {
      void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without THP the block keeps 4 KB pages
      return static_cast<T*>(p);
    }
    void* p = std::calloc(n, sizeof(T));
    if (p == nullptr) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) noexcept {
    if (n * sizeof(T) >= kHugeBlockBytes) {
      munmap(p, n * sizeof(T));
    } else {
      std::free(p);
    }
  }

  // Value-initialisation: the memory is already zero.
  template <typename U>
  void construct(U*) noexcept {}
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <typename U>
  bool operator==(const ZeroedAllocator<U>&) const noexcept {
    return true;
  }
  template <typename U>
  bool operator!=(const ZeroedAllocator<U>&) const noexcept {
    return false;
  }
};

template <typename T>
using ZeroedVector = std::vector<T, ZeroedAllocator<T>>;

// Maps in the zeroed pages holding elements [from, to) of `v` (a block of
// the mmap path; smaller blocks are left to fault as they are written):
// MADV_POPULATE_WRITE (Linux 5.14+), else one write per page of the value
// already there. Contents are unchanged. The caller excludes other writers.
// False if the kernel could not back the range (ENOMEM).
template <typename T>
bool PrefaultZeroed(ZeroedVector<T>& v, size_t from, size_t to) {
  to = std::min(to, v.size());
  if (from >= to || v.size() * sizeof(T) < ZeroedAllocator<T>::kHugeBlockBytes) return true;
  const uintptr_t page = 4096;
  const uintptr_t begin = reinterpret_cast<uintptr_t>(v.data() + from) & ~(page - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(v.data() + to) + page - 1) & ~(page - 1);
#ifdef MADV_POPULATE_WRITE
  if (madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE) == 0) return true;
  if (errno == ENOMEM || errno == EFAULT) return false;
#endif
  for (uintptr_t a = begin; a < end; a += page) {
    volatile char* c = reinterpret_cast<volatile char*>(a);
    *c = *c;
  }
  return true;
}

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_ZEROED_ALLOCATOR_H_
