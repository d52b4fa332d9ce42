#pragma once
// An allocator that starts each array at a different offset within a 4 KiB page. Large arrays
// come from mmap and would otherwise all start at the same page offset; in structure-of-arrays
// loops that read and write fifteen such arrays at the same index, every access would then map to
// the same L1 cache set and alias in the store buffer (4K aliasing). Staggering the starts by
// multiples of 128 bytes spreads them over the sets.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>

namespace sandbridge::dem {

namespace detail {
inline std::atomic<unsigned>& stagger_counter() {
  static std::atomic<unsigned> counter{0};
  return counter;
}
}  // namespace detail

template <class T>
struct StaggeredAllocator {
  using value_type = T;
  StaggeredAllocator() = default;
  template <class U>
  StaggeredAllocator(const StaggeredAllocator<U>&) {}

  T* allocate(std::size_t n) {
    const std::size_t offset = (detail::stagger_counter()++ % 32u) * 128u;
    const std::size_t bytes = n * sizeof(T) + 4096 + 64;
    char* raw = static_cast<char*>(::operator new(bytes));
    const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(raw) + 64;
    const std::uintptr_t delta = (offset + 4096 - base % 4096) % 4096;
    char* p = raw + 64 + delta;
    reinterpret_cast<char**>(p)[-1] = raw;
    return reinterpret_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) { ::operator delete(reinterpret_cast<char**>(p)[-1]); }
  template <class U>
  bool operator==(const StaggeredAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const StaggeredAllocator<U>&) const {
    return false;
  }
};

}  // namespace sandbridge::dem
