// When the kernels use threads, and how a loop is split between them. Below parallel_threshold
// items per loop a parallel region costs more than it saves (and under load its barriers stall),
// so small systems run on one thread. Results do not depend on it: every threaded loop gives the
// same bits on any number of threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>

namespace mdem {

/// Loop items (discs or contacts) below which a loop runs on one thread: 4096, or
/// $MDEM_PARALLEL_THRESHOLD as the process starts (tests set 0 to thread small systems). A
/// constant for the life of the process.
inline const std::ptrdiff_t parallel_threshold = [] {
  const char* v = std::getenv("MDEM_PARALLEL_THRESHOLD");
  return v && *v ? static_cast<std::ptrdiff_t>(std::strtoll(v, nullptr, 10)) : std::ptrdiff_t{4096};
}();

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

/// Blocks [0, n) of a loop whose blocks are independent, shared out among nt threads: each takes
/// the blocks of its own contiguous share (thread_block) from the front, then helps the others
/// from the back of theirs, but only a thread that is late: one whose blocks are still there
/// after the helper has waited as long as 16 of its own blocks took (at most half its share's
/// time). So a thread that the machine descheduled, or that starts long after the others, leaves
/// its blocks to them, and otherwise each thread keeps to its own share (the data it touched in
/// the pass before: on a host whose cores are far apart, a block another thread takes costs both
/// the cache lines it moves, more than a short wait). One atomic operation per block.
class BlockQueue {
 public:
  BlockQueue(std::size_t n, int nt) : nt_(std::max(nt, 1)), share_(new Share[static_cast<std::size_t>(nt_)]) {
    for (int t = 0; t < nt_; ++t) {
      const Block b = thread_block(n, t, nt_);
      share_[static_cast<std::size_t>(t)].range.store((static_cast<std::uint64_t>(b.begin) << 32) | b.end);
    }
  }
  /// The next block for thread t into `block`; false once every block is taken.
  bool next(int t, std::size_t& block) {
    Share& own = share_[static_cast<std::size_t>(t)];
    if (own.started.time_since_epoch().count() == 0) own.started = clock::now();
    if (take(t, true, block)) {
      ++own.taken;
      return true;
    }
    if (own.help_from.time_since_epoch().count() == 0) {
      const clock::time_point done = clock::now();
      const clock::duration share = done - own.started;
      own.help_from = done + std::min(share / 2, 16 * share / std::max<std::int64_t>(own.taken, 1));
    }
    while (true) {
      bool left = false;  // blocks of others not yet taken
      for (int u = 1; u < nt_; ++u) {
        const std::size_t other = static_cast<std::size_t>((t + u) % nt_);
        const std::uint64_t v = share_[other].range.load(std::memory_order_relaxed);
        left = left || (v >> 32) < (v & 0xffffffffu);
      }
      if (!left) return false;
      if (clock::now() >= own.help_from) break;
    }
    for (int u = 1; u < nt_; ++u)
      if (take((t + u) % nt_, false, block)) return true;
    return false;
  }

 private:
  using clock = std::chrono::steady_clock;
  struct alignas(64) Share {
    std::atomic<std::uint64_t> range{0};  // (first << 32) | end of the blocks not yet taken
    clock::time_point started{};          // the owner's first call of next()
    clock::time_point help_from{};        // when it may help the others (set once its share is done)
    std::int64_t taken = 0;               // blocks of its own share it took
  };
  bool take(int t, bool front, std::size_t& block) {
    std::atomic<std::uint64_t>& r = share_[static_cast<std::size_t>(t)].range;
    std::uint64_t v = r.load(std::memory_order_relaxed);
    while (true) {
      const std::uint64_t lo = v >> 32, hi = v & 0xffffffffu;
      if (lo >= hi) return false;
      const std::uint64_t next = front ? ((lo + 1) << 32) | hi : (lo << 32) | (hi - 1);
      if (r.compare_exchange_weak(v, next, std::memory_order_relaxed)) {
        block = front ? lo : hi - 1;
        return true;
      }
    }
  }
  int nt_;
  std::unique_ptr<Share[]> share_;
};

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
  /// min_cycles) if they took probe_seconds. While the count in use is max_threads and each probe
  /// finds one thread slower by more than `clear_margin`, the probes come at twice the interval
  /// each time, up to every max_probe_every windows (on an idle machine the probes cost 0.6 % of
  /// the cycles at the shortest interval); a window of the count in use that is slower than the
  /// one before by more than clear_margin (the machine got busy) brings the next probe at once
  /// and the interval back to probe_every. On one thread the interval stays probe_every, so that
  /// a machine that becomes idle again is noticed as soon as before.
  static constexpr std::int64_t probe_cycles = 64;
  static constexpr double probe_seconds = 0.025;
  static constexpr std::int64_t probe_every = 8;
  static constexpr std::int64_t max_probe_every = 64;
  static constexpr double clear_margin = 1.25;
  static constexpr std::int64_t min_cycles = 8;
  /// After each change of the count, this many cycles run untimed: the change itself moves the
  /// threads (the idle ones go to sleep or wake, the OS places the busy ones anew), and on a busy
  /// machine a one-thread probe timed from its first cycle ran for a few milliseconds on the
  /// core of the other process (measured on the Zen 5 host with one spinning process: 13 % of a
  /// 64-cycle probe without a core, the probe 1.2-1.5x its steady time, and two threads kept).
  static constexpr std::int64_t settle_cycles = 32;

  explicit ThreadGovernor(int max_threads = 1);
  [[nodiscard]] int max_threads() const { return max_; }
  /// Threads for the next cycle.
  [[nodiscard]] int threads() const { return current_; }
  /// One cycle took `seconds` on threads() threads.
  void measured(double seconds);
  /// Seconds per cycle last measured with 1 and with max_threads threads (0: not yet).
  [[nodiscard]] double seconds_per_cycle(int threads) const;
  /// Cycles timed on 1 and on max_threads threads so far (what the count was, cycle by cycle).
  [[nodiscard]] std::int64_t cycles_on(int threads) const { return cycles_on_[threads == 1 ? 0 : 1]; }

 private:
  int max_ = 1, current_ = 1;
  bool probing_ = false;      // this window runs the other count
  bool short_ = true;         // this window is as short as a probe (the first one)
  std::int64_t settle_ = 0;   // cycles still untimed after the last change of the count
  /// To the other count (1 against max_), its first settle_cycles cycles untimed.
  void change_count();
  std::int64_t cycles_ = 0;   // cycles timed in the current window
  double seconds_ = 0.0;      // their time
  std::int64_t windows_ = 0;  // windows of the count in use since the last probe
  std::int64_t interval_ = probe_every;  // windows between probes now
  double per_cycle_[2] = {0.0, 0.0};  // s, with 1 thread and with max_ threads
  std::int64_t cycles_on_[2] = {0, 0};  // cycles timed with 1 thread and with max_ threads
};

}  // namespace mdem
