// Helpers shared by the benchmark families: the prepared input, thread control and counters.
#pragma once

#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <string>
#include <vector>

#include "packing.hpp"

namespace mdem::bench {

/// The prepared packing, or nullptr after state.SkipWithError (the packing file is missing).
inline const Prepared* prepared_or_skip(benchmark::State& state) {
  std::string error;
  const Prepared* p = prepared(error);
  if (!p) state.SkipWithError(("mdem packing not available: " + error).c_str());
  return p;
}

inline const Packing* packing_or_skip(benchmark::State& state) {
  std::string error;
  const Packing* p = packing(error);
  if (!p) state.SkipWithError(("mdem packing not available: " + error).c_str());
  return p;
}

/// Sets the OpenMP thread count for this benchmark and records it as a counter. threads = 0: as
/// many as the machine has cores, with the count chosen cycle by cycle from their speed
/// (SystemParams::adapt_threads); returns whether that is asked for.
inline bool use_threads(benchmark::State& state, int threads) {
  const bool adapt = threads == 0;
  omp_set_num_threads(adapt ? omp_get_num_procs() : threads);
  state.counters["omp_threads"] = adapt ? omp_get_num_procs() : threads;  // not "threads": Google Benchmark has its own
  if (adapt) state.counters["adapt"] = 1;
  return adapt;
}

/// After the timed loop of a system run with adapt_threads: the last measured time per cycle on
/// 1 and on all threads, and the count it ended on.
inline void governor_counters(benchmark::State& state, const System& sys) {
  if (!sys.params.adapt_threads) return;
  const ThreadGovernor& g = sys.governor();
  state.counters["gov_threads"] = g.threads();
  state.counters["gov_s_1"] = g.seconds_per_cycle(1);
  state.counters["gov_s_all"] = g.seconds_per_cycle(g.max_threads());
}

/// Rate (per second) of `n` items done per iteration.
inline benchmark::Counter per_second(double n) {
  return benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}
/// Seconds per item for `n` items per iteration (printed as e.g. "12.3n": 12.3 ns).
inline benchmark::Counter seconds_per(double n) {
  return benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate |
                                   benchmark::Counter::kInvert);
}

/// The counters of a contact-wise pass: candidate pairs and touching contacts per second and the
/// time per pair and per touching contact; discs per second (disc-cycles/s for one pass a cycle).
inline void contact_counters(benchmark::State& state, const Prepared& prep) {
  const auto pairs = static_cast<double>(prep.contacts.size());
  const auto touch = static_cast<double>(prep.touching);
  state.counters["pairs/s"] = per_second(pairs);
  state.counters["s/pair"] = seconds_per(pairs);
  state.counters["s/touch"] = seconds_per(touch);
  state.counters["discs/s"] = per_second(static_cast<double>(prep.particles.size()));
}

/// The counters of a full-cycle benchmark on `sys` after the timed loop: disc-cycles/s, s per disc
/// and per pair, the pair and touching counts, rebuilds per cycle since `rebuilds0`, and the bytes
/// the discs' and the contacts' arrays hold (B/disc, B/pair: what the N sweep's memory traffic is
/// made of). The touching count takes one compute_forces() (after the timing): step() does not
/// store the contacts' states.
inline void cycle_counters(benchmark::State& state, System& sys, std::uint64_t rebuilds0) {
  const auto n_disc = static_cast<double>(sys.particles.size());
  const auto n_pair = static_cast<double>(sys.contacts.size());
  state.counters["discs"] = n_disc;
  state.counters["pairs"] = n_pair;
  state.counters["discs/s"] = per_second(n_disc);  // disc-cycles per second
  state.counters["s/disc"] = seconds_per(n_disc);  // s per disc-cycle
  state.counters["s/pair"] = seconds_per(n_pair);
  state.counters["rebuilds/cycle"] = benchmark::Counter(static_cast<double>(sys.rebuilds - rebuilds0),
                                                        benchmark::Counter::kAvgIterations);
  state.counters["B/disc"] = static_cast<double>(sys.particles.bytes()) / n_disc;
  state.counters["B/pair"] = static_cast<double>(sys.contacts.bytes()) / n_pair;
  sys.compute_forces();
  state.counters["touching"] = static_cast<double>(sys.contacts.touching_count(0, sys.contacts.size()));
}

/// Times one System::step a benchmark iteration on packing `pk` with the Table 1 law (alpha), the
/// given kernel and, if `held`, its edge discs held in place after every step (bench_cycle.cpp
/// explains why); 10 untimed cycles first (the first builds the lists); `adapt`: the thread count
/// chosen by the system (use_threads(state, 0)). Sets cycle_counters and "held".
inline void time_cycles(benchmark::State& state, const Packing& pk, double alpha, Kernel kernel, bool held,
                        bool adapt = false) {
  constexpr int warmup_cycles = 10;
  System sys;
  sys.particles = pk.particles;
  sys.params = table1_system(alpha, kernel);
  sys.params.adapt_threads = adapt;
  const Frame frame = held ? edge_frame(pk, sys.params.skin) : Frame{};
  if (held) frame.restore(sys.particles);
  sys.invalidate();
  // adapted: long enough for the governor's first windows (its start-up probe)
  for (int k = 0; k < (adapt ? 30 * warmup_cycles : warmup_cycles); ++k) {
    sys.step();
    frame.restore(sys);
  }
  const std::uint64_t rebuilds0 = sys.rebuilds;
  for (auto _ : state) {
    sys.step();
    frame.restore(sys);
    benchmark::ClobberMemory();
  }
  cycle_counters(state, sys, rebuilds0);
  governor_counters(state, sys);
  state.counters["held"] = static_cast<double>(frame.ids.size());
}

/// Adds "min" and "max" to the repetition aggregates (mean, median, stddev, cv): the spread on a
/// noisy machine. Use as ->Apply(spread_statistics).
inline void spread_statistics(benchmark::internal::Benchmark* b) {
  b->ComputeStatistics("min", [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
  });
  b->ComputeStatistics("max", [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  });
}

}  // namespace mdem::bench
