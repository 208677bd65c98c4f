// Family (c): the contact-wise force pass pair_forces() over the packing's contact list (every
// candidate pair, ~29k of them touching), for the law without rolling (alpha = 0) and with
// rolling (alpha = 5), the scalar reference kernel and the fast (OpenMP + SIMD) kernel.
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
  state.counters["rolling"] = v.rolling ? 1 : 0;
}
// The reference kernel is a serial loop: it runs at one thread only.
BENCHMARK(BM_pair_forces)
    ->ArgNames({"alpha", "fast", "threads"})
    ->Args({0, 0, 1})
    ->Args({5, 0, 1})
    ->ArgsProduct({{0, 5}, {1}, {1, 2}})
    ->UseRealTime()->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
