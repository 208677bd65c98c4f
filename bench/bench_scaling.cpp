// Family (e'): the full cycle of bench_cycle.cpp (System::step, rolling alpha 5, fast kernel,
// held frame) against the number of discs N, to see that its cost is linear in N.
//
// The packings are built from the LAMMPS peer's periodic 15840-disc packing (packing.hpp):
//   tiles:0  the discs within the centred window of a quarter of the box area   (~3.96k discs)
//   tiles:1  the packing itself                                                  (15840)
//   tiles:k  k x k copies, shifted by the box lengths (k = 2, 4, 8: 63k, 253k, 1.01M discs);
//            the copies meet as the periodic images did, so only the outer edges are new
// Each is built once, on first use, outside the timed region, and kept for the other thread
// count. As in bench_cycle.cpp the discs within 2 r_max + skin of the edges are put back at
// their initial position, at rest, after every step (inside the timed region), so the interior
// keeps the packing's static state; each repetition starts again from the packing, does 10
// untimed cycles (the first builds the contact list), then a fixed number of timed cycles, so
// that every repetition does the same work: 200, and 80 for 1M discs (a repetition of ~10 s on
// 1 thread, plus ~2-3 s to build). MDEM_SCALING_CYCLES=n in the environment sets every timed
// count to n (smoke tests). Counters: discs, pairs (candidate pairs), s/disc (time per
// disc-cycle, shown in ns), discs/s (disc-cycles per second), threads, touching contacts and
// held discs at the end, rebuilds per cycle. Memory: ~530 MB peak for the 1M-disc case.
//   mdem_bench --benchmark_filter=BM_system_step_scaled --benchmark_repetitions=3
//       --benchmark_out=build/bench-results/scaling-DATE.json --benchmark_out_format=json
//   bench/plot_scaling.py build/bench-results/scaling-DATE.json     (log-log PNG, fitted slope)
#include <cstdlib>
#include <map>
#include <string>

#include "bench_common.hpp"
#include "mdem/system.hpp"

namespace mdem::bench {
namespace {

constexpr double alpha = 5.0;      // -, rolling on: the cycle compared with LAMMPS's model b2

struct Size {
  int tiles;   // 0: the quarter-area crop; k: k x k copies
  int cycles;  // timed cycles per repetition
};
constexpr Size sizes[] = {{0, 200}, {1, 200}, {2, 200}, {4, 200}, {8, 80}};

/// The packing of `tiles` (see the top of the file), built once. nullptr and `error` set if the
/// LAMMPS packing cannot be read.
const Packing* scaled_packing(int tiles, std::string& error) {
  static std::map<int, Packing> cache;
  if (auto it = cache.find(tiles); it != cache.end()) return &it->second;
  const Packing* pk = packing(error);
  if (!pk || tiles == 1) return pk;
  Packing made = tiles == 0 ? cropped_packing(*pk, 0.25) : tiled_packing(*pk, tiles);
  return &cache.emplace(tiles, std::move(made)).first->second;
}

// arg 0 tiles (0 crop, k k x k copies), arg 1 threads
void BM_system_step_scaled(benchmark::State& state) {
  std::string error;
  const Packing* pk = scaled_packing(static_cast<int>(state.range(0)), error);
  if (!pk) {
    state.SkipWithError(("mdem packing not available: " + error).c_str());
    return;
  }
  use_threads(state, static_cast<int>(state.range(1)));
  time_cycles(state, *pk, alpha, Kernel::fast, true);
}

// The memory floor beside the sweep: how fast this host streams arrays far larger than its caches
// (3 x 256 MB), on 1 and 2 threads. arg 0: 0 read (the sum of one array), 1 triad (a = b + 3 c:
// two arrays read, one written). "B/s": the bytes the loop names (8 and 24 an element), without
// the triad's write-allocate reads (8 more). The 1M-disc cycle moves about 540-610 bytes a disc
// (docs/performance.md, N sweep): its floor is that over this rate.
void BM_memory_stream(benchmark::State& state) {
  constexpr std::size_t n = std::size_t{32} << 20;  // doubles an array
  static aligned_vector<double> a(n, 1.0), b(n, 2.0), c(n, 0.5);
  const bool triad = state.range(0) == 1;
  use_threads(state, static_cast<int>(state.range(1)));
  const auto count = static_cast<std::ptrdiff_t>(n);
  double sum = 0.0;
  for (auto _ : state) {
    if (triad) {
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t k = 0; k < count; ++k) a[k] = b[k] + 3.0 * c[k];
    } else {
#pragma omp parallel for simd schedule(static) reduction(+ : sum)
      for (std::ptrdiff_t k = 0; k < count; ++k) sum += a[k];
    }
    benchmark::DoNotOptimize(sum);
    benchmark::ClobberMemory();
  }
  state.counters["B/s"] = benchmark::Counter(static_cast<double>(n * (triad ? 24 : 8)),
                                             benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_memory_stream)
    ->ArgNames({"triad", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// Registered by hand: the timed cycle count differs per N (Iterations() is per registration).
[[maybe_unused]] const bool registered = [] {
  const char* env = std::getenv("MDEM_SCALING_CYCLES");
  const long cycles_override = env ? std::atol(env) : 0;
  for (const Size& s : sizes) {
    for (const int threads : {1, 2}) {
      benchmark::RegisterBenchmark("BM_system_step_scaled", BM_system_step_scaled)
          ->ArgNames({"tiles", "threads"})
          ->Args({s.tiles, threads})
          ->Iterations(cycles_override > 0 ? cycles_override : s.cycles)
          ->UseRealTime()
          ->Apply(spread_statistics)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  return true;
}();

}  // namespace
}  // namespace mdem::bench
