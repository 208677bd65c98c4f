// When the kernels use threads. Below this many items per loop a parallel region costs more than
// it saves (and under load its barriers stall), so small systems run on one thread. Results do
// not depend on it: every threaded loop gives the same bits on any number of threads.
#pragma once

#include <cstddef>

namespace mdem {

/// Loop items (discs or contacts) below which a loop runs on one thread. Tests set it to 0 to
/// thread small systems; nothing else should change it.
inline std::ptrdiff_t parallel_threshold = 4096;

}  // namespace mdem
