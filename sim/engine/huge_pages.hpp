#pragma once
// Large per-particle and per-contact arrays on transparent huge pages (Linux, where THP is in
// `madvise` mode as on Debian): with ~20 arrays of N doubles, every neighbour visited in the force
// loop touches ~16 pages, and at N = 1e6 the 4 KB pages overflow the TLB. Reallocates the vector
// with room for `capacity` elements and asks the kernel for huge pages before the memory is touched.

#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace mm::sim {

// Arrays below this size stay as they are: huge pages only pay for big systems.
inline constexpr std::size_t kHugePageMinBytes = std::size_t{4} << 20;

template <class T> void back_with_huge_pages(std::vector<T>& v, std::size_t capacity) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (capacity * sizeof(T) < kHugePageMinBytes || capacity < v.size()) return;
  std::vector<T> fresh;
  fresh.reserve(capacity);
  constexpr std::uintptr_t huge = std::uintptr_t{2} << 20;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(fresh.data()) + huge - 1) & ~(huge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(fresh.data() + capacity)) & ~(huge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // a hint: failure is harmless
  fresh.assign(v.begin(), v.end());
  v.swap(fresh);
#else
  (void)v;
  (void)capacity;
#endif
}

// For arrays rebuilt in place (the neighbour list): moves them to huge pages, with 25 % room to
// grow, the first time they are big, and again only when they outgrow that room.
template <class T> void keep_on_huge_pages(std::vector<T>& v) {
  if (v.capacity() < v.size() + v.size() / 10) back_with_huge_pages(v, v.size() + v.size() / 4);
}

}  // namespace mm::sim
