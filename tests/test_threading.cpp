// Tests of the thread count chooser (kernels/include/mdem/threading.hpp) with made-up cycle times:
// it keeps the faster count, finds a change within a few windows, and spends the share of cycles
// on the slower count that its probe windows make; of thread_block's shares; and of BlockQueue:
// every block taken exactly once, a late thread's blocks taken by the others.
#include <gtest/gtest.h>

#include <omp.h>

#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include "mdem/threading.hpp"

namespace mdem {
namespace {

// Runs `cycles` cycles in which a cycle takes t1 on 1 thread and t2 on more; returns how many ran
// on 1 thread.
std::int64_t run(ThreadGovernor& g, std::int64_t cycles, double t1, double t2) {
  std::int64_t on_one = 0;
  for (std::int64_t c = 0; c < cycles; ++c) {
    on_one += g.threads() == 1 ? 1 : 0;
    g.measured(g.threads() == 1 ? t1 : t2);
  }
  return on_one;
}

TEST(ThreadGovernor, KeepsTheFasterCountAndFollowsAChange) {
  ThreadGovernor g(2);
  EXPECT_EQ(g.threads(), 2);
  // a probe's cycles on the other count (its untimed start included), and the cycles between
  // probes (the window after a probe starts untimed too)
  const std::int64_t window = ThreadGovernor::keep_cycles, settle = ThreadGovernor::settle_cycles;
  const std::int64_t probe = ThreadGovernor::probe_cycles + settle;
  const std::int64_t period = ThreadGovernor::probe_every * window + probe + settle;
  // cycle times of 0x1p-13 s (122 us) and multiples: their sums and means are exact
  const double t = 0x1p-13;
  // an idle machine: 2 threads twice as fast; 1 thread only in the probe windows
  const std::int64_t n = 50 * period;
  std::int64_t on_one = run(g, n, 2 * t, t);
  EXPECT_EQ(g.threads(), 2);
  EXPECT_LE(on_one, 51 * probe);
  EXPECT_EQ(g.seconds_per_cycle(1), 2 * t);
  EXPECT_EQ(g.seconds_per_cycle(2), t);
  // another process starts: now 2 threads are 3x slower; within two probe periods it is on 1
  run(g, 2 * period, t, 3 * t);
  EXPECT_EQ(g.threads(), 1);
  // and stays there, trying 2 threads only in the probe windows
  on_one = run(g, n, t, 3 * t);
  EXPECT_GE(on_one, n - 51 * probe);
  EXPECT_EQ(g.threads(), 1);
  // the machine is idle again: back to 2 within two probe periods
  run(g, 2 * period, 2 * t, t);
  EXPECT_EQ(g.threads(), 2);
}

TEST(ThreadGovernor, ProbesLessOftenWhileAllThreadsAreClearlyFaster) {
  const std::int64_t window = ThreadGovernor::keep_cycles;
  const std::int64_t probe = ThreadGovernor::probe_cycles + ThreadGovernor::settle_cycles;  // untimed start included
  const double t = 0x1p-13;
  const std::int64_t n = 40 * ThreadGovernor::max_probe_every * window;
  {
    // 2 threads twice as fast: after the interval has doubled up to max_probe_every windows, about
    // one probe in max_probe_every windows (at the shortest interval: one in probe_every)
    ThreadGovernor g(2);
    const std::int64_t on_one = run(g, n, 2 * t, t);
    EXPECT_EQ(g.threads(), 2);
    EXPECT_LE(on_one, (40 + 8) * probe);
    EXPECT_GE(on_one, 40 * probe);
    // the machine gets busy: 2 threads 3x slower; the first slower window brings a probe
    run(g, 3 * window, t, 3 * t);
    EXPECT_EQ(g.threads(), 1);
  }
  {
    // 1 thread only 1.1x slower: not clear, the probes stay every probe_every windows
    ThreadGovernor g(2);
    const std::int64_t on_one = run(g, n, 1.125 * t, t);
    EXPECT_EQ(g.threads(), 2);
    EXPECT_GE(on_one, n / (ThreadGovernor::probe_every * window + probe) * probe - probe);
  }
}

TEST(ThreadGovernor, TheCyclesRightAfterAChangeOfCountDoNotDecide) {
  // A busy machine: 1 thread 3x as fast as 2, but the first cycles after each change of the count
  // take 10x as long (the threads moving: a worker still spinning, the OS placing the busy thread
  // on the other process's core). Timed from its first cycle, the start-up probe of 1 thread
  // (probe_cycles, half of them slow) would average 5.5x and lose to 2 threads' 3x.
  ThreadGovernor g(2);
  const double t = 0x1p-13;
  const std::int64_t slow = ThreadGovernor::settle_cycles;
  int last = g.threads();
  std::int64_t since_change = slow;  // the first window: no change before it
  for (int c = 0; c < 4 * ThreadGovernor::keep_cycles; ++c) {
    if (g.threads() != last) last = g.threads(), since_change = 0;
    const double steady = g.threads() == 1 ? t : 3 * t;
    g.measured(since_change++ < slow ? 10 * t : steady);
  }
  EXPECT_EQ(g.threads(), 1);
  EXPECT_EQ(g.seconds_per_cycle(1), t) << "the untimed cycles are not in its measure";
  EXPECT_GT(g.cycles_on(1), 3 * ThreadGovernor::keep_cycles);
}

TEST(ThreadGovernor, OneThreadAtMostIsOneThread) {
  ThreadGovernor g(1);
  for (int c = 0; c < 10000; ++c) {
    ASSERT_EQ(g.threads(), 1);
    g.measured(1e-4);
  }
}

TEST(ThreadBlock, SharesAreContiguousAlignedAndCoverAll) {
  for (const std::size_t n : {0u, 1u, 7u, 8u, 9u, 1000u, 1001u})
    for (const int nt : {1, 2, 3, 5})
      for (const std::size_t align : {1u, 8u}) {
        std::size_t next = 0;
        for (int t = 0; t < nt; ++t) {
          const Block b = thread_block(n, t, nt, align);
          EXPECT_EQ(b.begin, next) << n << " " << nt << " " << align;
          EXPECT_LE(b.begin, b.end);
          if (b.end < n) {
            EXPECT_EQ(b.end % align, 0u);
          }
          next = b.end;
        }
        EXPECT_EQ(next, n);
      }
}

TEST(BlockQueue, EveryBlockOnceAndALateThreadsBlocksGoToTheOthers) {
  for (const int nt : {1, 2, 3}) {
    const std::size_t n = 200;
    std::vector<int> taken(n, 0), by(n, -1);
    BlockQueue q(n, nt);
#pragma omp parallel num_threads(nt)
    {
      const int t = omp_get_thread_num();
      if (t == 0 && nt > 1) std::this_thread::sleep_for(std::chrono::milliseconds(50));  // late
      std::size_t b = 0;
      while (q.next(t, b)) {
#pragma omp atomic
        ++taken[b];
        by[b] = t;
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
    }
    for (std::size_t b = 0; b < n; ++b) EXPECT_EQ(taken[b], 1) << nt << " threads, block " << b;
    if (nt > 1) {
      // the late thread 0 found most of its share taken (from its back) by the others
      std::size_t own_by_others = 0;
      const Block own = thread_block(n, 0, nt);
      for (std::size_t b = own.begin; b < own.end; ++b) own_by_others += by[b] != 0 ? 1 : 0;
      EXPECT_GT(own_by_others, (own.end - own.begin) / 4) << nt << " threads";
    }
  }
}

TEST(BlockQueue, AThreadALittleLateKeepsItsBlocks) {
  // thread 0 starts 1 ms after thread 1, whose share takes 100 x 200 us: thread 1 waits (up to
  // half its share's time) rather than take blocks thread 0 will soon reach
  const std::size_t n = 200;
  std::vector<int> by(n, -1);
  BlockQueue q(n, 2);
#pragma omp parallel num_threads(2)
  {
    const int t = omp_get_thread_num();
    if (t == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::size_t b = 0;
    while (q.next(t, b)) {
      by[b] = t;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  if (omp_get_max_threads() < 2) GTEST_SKIP() << "one thread";
  std::size_t own_by_others = 0;
  for (std::size_t b = 0; b < n / 2; ++b) own_by_others += by[b] == 1 ? 1 : 0;
  EXPECT_LT(own_by_others, n / 8) << "(a machine busy enough to stall thread 0 for 10 ms could take more)";
}

}  // namespace
}  // namespace mdem
