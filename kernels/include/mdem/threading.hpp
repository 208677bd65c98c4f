// When the kernels use threads, and how a loop is split between them. Below parallel_threshold
// items per loop a parallel region costs more than it saves (and under load its barriers stall),
// so small systems run on one thread. Results do not depend on it: every threaded loop gives the
// same bits on any number of threads.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>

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

/// Picks the number of threads for a system's cycles from how long they take, so that a run on a
/// machine that other work keeps busy does not pay for threads that wait for each other (with one
/// other busy process on a 2-core machine, 2 threads that meet at a barrier twice a cycle are
/// slower than 1). It runs the cycles on `max_threads` threads, times them, and now and then tries
/// the other count (1 against max_threads) for a short window, then keeps whichever was faster.
/// Results do not depend on the thread count, so switching between cycles changes no bit. Only the
/// time spent in the cycles counts (the caller times them), not what it does in between.
class ThreadGovernor {
 public:
  /// A window of the count in use: this many cycles, or fewer if they took keep_seconds.
  static constexpr std::int64_t keep_cycles = 1024;
  static constexpr double keep_seconds = 0.5;
  /// A window of the other count, after every probe_every windows of the count in use (and at the
  /// start, after one window as short as a probe): probe_cycles cycles, or fewer (at least
  /// min_cycles) if they took probe_seconds.
  static constexpr std::int64_t probe_cycles = 64;
  static constexpr double probe_seconds = 0.025;
  static constexpr std::int64_t probe_every = 8;
  static constexpr std::int64_t min_cycles = 8;

  explicit ThreadGovernor(int max_threads = 1);
  [[nodiscard]] int max_threads() const { return max_; }
  /// Threads for the next cycle.
  [[nodiscard]] int threads() const { return current_; }
  /// One cycle took `seconds` on threads() threads.
  void measured(double seconds);
  /// Seconds per cycle last measured with 1 and with max_threads threads (0: not yet).
  [[nodiscard]] double seconds_per_cycle(int threads) const;

 private:
  int max_ = 1, current_ = 1;
  bool probing_ = false;      // this window runs the other count
  bool short_ = true;         // this window is as short as a probe (the first one)
  std::int64_t cycles_ = 0;   // cycles timed in the current window
  double seconds_ = 0.0;      // their time
  std::int64_t windows_ = 0;  // windows of the count in use since the last probe
  double per_cycle_[2] = {0.0, 0.0};  // s, with 1 thread and with max_ threads
};

}  // namespace mdem
