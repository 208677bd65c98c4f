// The leapfrog step (integrate.hpp) over the 15840 discs: a pure streaming pass over 11 arrays.
#include "bench_common.hpp"
#include "mdem/integrate.hpp"

namespace mdem::bench {
namespace {

// arg 0 threads. The forces are those of the packing's first force pass (the positions drift by
// ~1e-10 m per call: irrelevant for the cost).
void BM_leapfrog(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  use_threads(state, static_cast<int>(state.range(0)));
  Particles p = prep->particles;
  gather_forces(p, prep->contacts);
  const double dt = table1_system(0.0, Kernel::fast).dt;
  for (auto _ : state) {
    leapfrog(p, dt, 0.0);
    benchmark::DoNotOptimize(p.x.data());
    benchmark::ClobberMemory();
  }
  state.counters["discs/s"] = per_second(static_cast<double>(p.size()));
  state.counters["s/disc"] = seconds_per(static_cast<double>(p.size()));
}
BENCHMARK(BM_leapfrog)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Apply(spread_statistics)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
