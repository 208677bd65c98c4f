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

/// The bytes the arrays hold (their capacities), for the memory a system takes.
template <class... V>
std::size_t bytes_held(const V&... arrays) {
  return (std::size_t{0} + ... + (arrays.capacity() * sizeof(typename V::value_type)));
}

}  // namespace mdem
