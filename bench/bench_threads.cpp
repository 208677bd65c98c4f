// What the host gives two threads: the round trip of one cache line between two cores. On a VM
// the two vCPUs may sit close (one die: ~80-110 ns on the Zen 5 host) or far apart (290-640 ns),
// and which one a run gets decides much of a 2-thread cycle (docs/performance.md): name it beside
// every 2-thread figure.
//
//   BM_line_round_trip  two threads, pinned to CPUs 0 and 1 where the affinity call allows, pass
//       one 64-byte-aligned atomic back and forth; one iteration is one round trip (the first
//       thread stores, waits for the other's answer). Skipped on one CPU.
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <thread>

#include "bench_common.hpp"

namespace mdem::bench {
namespace {

void pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  (void)pthread_setaffinity_np(pthread_self(), sizeof set, &set);  // not allowed: run unpinned
}

void BM_line_round_trip(benchmark::State& state) {
  if (std::thread::hardware_concurrency() < 2) {
    state.SkipWithError("one CPU: no second core to pass a line to");
    return;
  }
  struct alignas(64) Line {
    std::atomic<std::int64_t> value{0};
  };
  Line line;
  std::atomic<bool> stop{false};
  cpu_set_t before;  // this thread's CPUs, put back at the end (the process's other benchmarks)
  const bool known = pthread_getaffinity_np(pthread_self(), sizeof before, &before) == 0;
  std::thread echo([&] {
    pin_to(1);
    std::int64_t seen = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      const std::int64_t v = line.value.load(std::memory_order_acquire);
      if (v > seen && v % 2 == 1) {  // a ball from thread 0: send it back
        seen = v + 1;
        line.value.store(seen, std::memory_order_release);
      }
    }
  });
  pin_to(0);
  std::int64_t v = 0;
  for (auto _ : state) {
    line.value.store(++v, std::memory_order_release);
    while (line.value.load(std::memory_order_acquire) != v + 1) {
    }
    ++v;
  }
  stop.store(true);
  echo.join();
  if (known) (void)pthread_setaffinity_np(pthread_self(), sizeof before, &before);
}
BENCHMARK(BM_line_round_trip)->UseRealTime()->Apply(spread_statistics)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace mdem::bench
