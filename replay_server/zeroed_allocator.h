// ZeroedAllocator: a std::vector allocator for the table's ring, whose
// memory comes from calloc and whose value-initialisation writes nothing.
// calloc hands back zeroed memory (for a block this large, fresh pages of
// the kernel, zero until first touched), so `ZeroedVector<float> v(n)` is
// all zeros as with std::allocator, but its pages are only mapped in when a
// slot is first written. A 1M-transition table of 72-value observations
// (600 MB) then starts in milliseconds and costs memory as it fills,
// instead of writing 600 MB of zeros at start (measured: 2.4 s and 805 MB
// resident before the replay server could serve).
// Only for vectors sized once at construction: a resize that grows into
// capacity left by an earlier shrink would not zero those elements.
#ifndef DTD3_REPLAY_SERVER_ZEROED_ALLOCATOR_H_
#define DTD3_REPLAY_SERVER_ZEROED_ALLOCATOR_H_

#include <cstddef>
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

  T* allocate(size_t n) {
    void* p = std::calloc(n, sizeof(T));
    if (p == nullptr) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t) noexcept { std::free(p); }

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

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_ZEROED_ALLOCATOR_H_
