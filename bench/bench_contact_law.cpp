// Family (c): the contact-wise force pass pair_forces() over the packing's contact list (every
// candidate pair, ~29k of them touching), for the law without rolling (alpha = 0) and with
// rolling (alpha = 5), the scalar reference kernel and the fast (OpenMP + SIMD) kernel; and what
// each compile-time variant saves: the fast kernel of the variant a scene picks against the fast
// kernel of the general law on the same scene (same numbers, tests/test_stability.cpp).
#include "bench_common.hpp"
#include "mdem/contacts.hpp"

namespace mdem::bench {
namespace {

// arg 0 alpha (-), arg 1 kernel (0 reference, 1 fast), arg 2 threads
void BM_pair_forces(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  const double alpha = static_cast<double>(state.range(0));
  const Kernel kernel = state.range(1) ? Kernel::fast : Kernel::reference;
  use_threads(state, static_cast<int>(state.range(2)));
  const SystemParams sp = table1_system(alpha, kernel);
  const LawVariant v = variant_for(sp.specimen);
  ContactList cl = prep->contacts;  // the history evolves from call to call, as in a run
  for (auto _ : state) {
    pair_forces(sp.specimen, v, prep->particles, cl, 0, cl.size(), sp.dt, kernel);
    benchmark::DoNotOptimize(cl.fx.data());
    benchmark::ClobberMemory();
  }
  contact_counters(state, *prep);
  state.counters["rolling"] = v == LawVariant::full ? 1 : 0;
}
// The reference kernel is a serial loop: it runs at one thread only.
BENCHMARK(BM_pair_forces)
    ->ArgNames({"alpha", "fast", "threads"})
    ->Args({0, 0, 1})
    ->Args({5, 0, 1})
    ->ArgsProduct({{0, 5}, {1}, {1, 2}})
    ->UseRealTime()->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

// The scene's law: Table 1 with, by bit of `scene`, no friction (8: mu = 0, as while compacting
// and at membrane contacts), rolling (4: alpha = 5, else 0), cohesion (2: c = 50 N, and M_c =
// 1e-3 N m with rolling) and dashpots (1: Table 1's, else none).
ContactParams scene_law(int scene) {
  ContactParams law = table1_law((scene & 4) ? 5.0 : 0.0);
  if (scene & 8) law.mu = 0.0;
  if (scene & 2) {
    law.cohesion = 50.0;
    law.moment_cohesion = (scene & 4) ? 1e-3 : 0.0;
  }
  if (!(scene & 1)) {
    law.damping_ratio = 0.0;
    law.eta_r = 0.0;
  }
  return law;
}

// arg 0 scene (above), arg 1 law (0: the variant the scene picks, 1: the general law), arg 2 threads
void BM_pair_forces_variant(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  const int scene = static_cast<int>(state.range(0));
  const bool general = state.range(1) != 0;
  use_threads(state, static_cast<int>(state.range(2)));
  const ContactParams law = scene_law(scene);
  const LawVariant v = general ? LawVariant::full : variant_for(law);
  ContactList cl = prep->contacts;
  const double dt = table1_system(0.0, Kernel::fast).dt;
  for (auto _ : state) {
    pair_forces(law, v, prep->particles, cl, 0, cl.size(), dt, Kernel::fast);
    benchmark::DoNotOptimize(cl.fx.data());
    benchmark::ClobberMemory();
  }
  contact_counters(state, *prep);
  state.counters["variant"] = static_cast<int>(v);  // 0 full, 1 no_rolling, 2 frictionless
}
// The scenes: the paper's alpha = 0 and alpha = 5 (Table 1: dashpots, no cohesion), the same
// without dashpots, with cohesion, and frictionless (with and without dashpots).
BENCHMARK(BM_pair_forces_variant)
    ->ArgNames({"scene", "general", "threads"})
    ->ArgsProduct({{1, 5, 0, 4, 3, 7, 9, 8}, {0, 1}, {1}})
    ->UseRealTime()->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
