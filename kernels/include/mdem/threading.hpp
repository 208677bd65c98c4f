// When the kernels use threads. Below this many items per loop a parallel region costs more than
// it saves (and under load its barriers stall), so small systems run on one thread. Results do
// not depend on it: every threaded loop gives the same bits on any number of threads.
#pragma once

#include <cstddef>
#include <cstdlib>

namespace mdem {

/// Loop items (discs or contacts) below which a loop runs on one thread: 4096, or
/// $MDEM_PARALLEL_THRESHOLD as the process starts (tests set 0 to thread small systems). A
/// constant for the life of the process.
inline const std::ptrdiff_t parallel_threshold = [] {
  const char* v = std::getenv("MDEM_PARALLEL_THRESHOLD");
  return v && *v ? static_cast<std::ptrdiff_t>(std::strtoll(v, nullptr, 10)) : std::ptrdiff_t{4096};
}();

}  // namespace mdem
