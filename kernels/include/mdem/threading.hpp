// When the kernels use threads. Below this many items per loop a parallel region costs more than
// it saves (and under load its barriers stall), so small systems run on one thread. Results do
// not depend on it: every threaded loop gives the same bits on any number of threads.
#pragma once

#include <cstddef>

namespace mdem {

inline constexpr std::ptrdiff_t parallel_threshold = 4096;  // loop items (discs or contacts)

}  // namespace mdem
