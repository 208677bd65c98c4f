// Family (a): the sorted cell list and the candidate pairs it yields, on the LAMMPS packing.
#include <algorithm>

#include "bench_common.hpp"
#include "mdem/cell_list.hpp"

namespace mdem::bench {
namespace {

// Counting sort of the 15840 discs into cells (serial in mdem).
void BM_cell_list_build(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  use_threads(state, 1);
  CellList cells;
  for (auto _ : state) {
    cells.build(prep->particles, prep->cell_size);
    benchmark::DoNotOptimize(cells.sorted.data());
    benchmark::ClobberMemory();
  }
  state.counters["discs/s"] = per_second(static_cast<double>(prep->particles.size()));
}
BENCHMARK(BM_cell_list_build)->UseRealTime()->Apply(spread_statistics)->Unit(benchmark::kMicrosecond);

// Candidate pairs from a built cell list (discs already in cell order), threads = arg 0.
void BM_candidate_pairs(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  use_threads(state, static_cast<int>(state.range(0)));
  const double skin = table1_system(0.0, Kernel::fast).skin;
  std::size_t n = 0;
  for (auto _ : state) {
    auto pairs = candidate_pairs(prep->particles, prep->cells, skin);
    n = pairs.size();
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["pairs"] = static_cast<double>(n);
  state.counters["pairs/s"] = per_second(static_cast<double>(n));
  state.counters["s/pair"] = seconds_per(static_cast<double>(n));
  state.counters["discs/s"] = per_second(static_cast<double>(prep->particles.size()));
}
BENCHMARK(BM_candidate_pairs)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Apply(spread_statistics)->Unit(benchmark::kMicrosecond);

// Cell-list build plus candidate pairs: the neighbour search of one rebuild, threads = arg 0.
void BM_cell_list_and_pairs(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  use_threads(state, static_cast<int>(state.range(0)));
  const double skin = table1_system(0.0, Kernel::fast).skin;
  CellList cells;
  std::size_t n = 0;
  for (auto _ : state) {
    cells.build(prep->particles, prep->cell_size);
    auto pairs = candidate_pairs(prep->particles, cells, skin);
    n = pairs.size();
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["pairs/s"] = per_second(static_cast<double>(n));
  state.counters["discs/s"] = per_second(static_cast<double>(prep->particles.size()));
}
BENCHMARK(BM_cell_list_and_pairs)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Apply(spread_statistics)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
