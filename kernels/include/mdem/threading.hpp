// When the kernels use threads, and how a loop is split between them. Below parallel_threshold
// items per loop a parallel region costs more than it saves (and under load its barriers stall),
// so small systems run on one thread. Results do not depend on it: every threaded loop gives the
// same bits on any number of threads.
#pragma once

#include <algorithm>
#include <cstddef>

namespace mdem {

/// Loop items (discs or contacts) below which a loop runs on one thread. Tests set it to 0 to
/// thread small systems; nothing else should change it.
inline std::ptrdiff_t parallel_threshold = 4096;

/// Items [begin, end) of a loop.
struct Block {
  std::size_t begin = 0, end = 0;
};

/// Thread t's share of n items among nt threads: contiguous, in thread order, as even as a
/// multiple of `align` items allows (the last share takes the rest).
inline Block thread_block(std::size_t n, int t, int nt, std::size_t align = 1) {
  const std::size_t units = (n + align - 1) / align, tt = static_cast<std::size_t>(t);
  const std::size_t ntt = static_cast<std::size_t>(std::max(nt, 1));
  const std::size_t b = units * tt / ntt, e = units * (tt + 1) / ntt;
  return {std::min(n, b * align), std::min(n, e * align)};
}

}  // namespace mdem
