// Cache-line aligned storage for structure-of-arrays particle and contact data.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace mdem {

inline constexpr std::size_t simd_alignment = 64;  // bytes: one cache line, one AVX-512 register
inline constexpr std::size_t huge_page = std::size_t{2} << 20;  // bytes: an x86-64 huge page

/// The alignment of an array of `bytes`: a huge page from two of them on (such arrays are asked
/// for huge pages, see AlignedAllocator), else a cache line.
constexpr std::size_t array_alignment(std::size_t bytes) { return bytes >= 2 * huge_page ? huge_page : simd_alignment; }

template <class T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() noexcept = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) noexcept {}
  /// Arrays of megabytes are laid on huge pages where the kernel gives them on request (Linux's
  /// transparent huge pages in "madvise" mode, Debian's default): the gathers of a large system
  /// reach across many pages, and with 4 KiB pages they miss the TLB.
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T), align = array_alignment(bytes);
    void* p = ::operator new(bytes, std::align_val_t{align});
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (align == huge_page) (void)madvise(p, bytes / huge_page * huge_page, MADV_HUGEPAGE);  // a hint
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept { ::operator delete(p, std::align_val_t{array_alignment(n * sizeof(T))}); }
  template <class U>
  bool operator==(const AlignedAllocator<U>&) const noexcept { return true; }
};

template <class T>
using aligned_vector = std::vector<T, AlignedAllocator<T>>;

/// v sized n (fit: the elements it had kept, the new ones value-initialised; refill: every one
/// `value`) in the buffer it has whenever that holds n, and a buffer too small replaced by one of
/// n + n / 8: the arrays a rebuild sizes by the pair count then keep their pages from one rebuild
/// to the next, where a buffer of exactly n (what std::vector::assign allocates) moves to fresh
/// pages each time the count grows by one. A fresh page costs a fault at its first touch: about
/// 9 us on the Zen 5 VM (a contact-list rebuild of 36.8k pairs took 0.85 ms with no fault and
/// 4.5 ms with 432, docs/performance.md).
template <class V>
void fit(V& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(n + n / 8);
  v.resize(n);
}
template <class V>
void refill(V& v, std::size_t n, const typename V::value_type& value) {
  if (v.capacity() < n) {
    v.clear();  // nothing to copy into the new buffer
    v.reserve(n + n / 8);
  }
  v.assign(n, value);
}

/// The bytes the arrays hold (their capacities), for the memory a system takes.
template <class... V>
std::size_t bytes_held(const V&... arrays) {
  return (std::size_t{0} + ... + (arrays.capacity() * sizeof(typename V::value_type)));
}

}  // namespace mdem
