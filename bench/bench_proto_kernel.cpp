// The prototype fast kernel (proto_kernel.hpp) against the library's kernels, on the same contact
// list as BM_pair_forces. Before timing, each configuration checks the prototype against the
// reference kernel over every contact and every output array; counter "mismatch" is the number
// of doubles that differ in any bit, "max_rel" the largest relative difference (0: bitwise).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "bench_common.hpp"
#include "proto_kernel.hpp"

namespace mdem::bench {
namespace {

struct Agreement {
  double mismatch = 0;
  double max_rel = 0;
};

Agreement compare(const ContactList& a, const ContactList& b) {
  Agreement r;
  auto cmp = [&](const aligned_vector<double>& u, const aligned_vector<double>& v) {
    for (std::size_t c = 0; c < u.size(); ++c) {
      if (std::memcmp(&u[c], &v[c], sizeof(double)) == 0) continue;
      r.mismatch += 1;
      const double scale = std::max({std::abs(u[c]), std::abs(v[c]), 1e-300});
      r.max_rel = std::max(r.max_rel, std::abs(u[c] - v[c]) / scale);
    }
  };
  for (auto m : {&ContactList::u_s, &ContactList::theta_r, &ContactList::fx, &ContactList::fy,
                 &ContactList::fn, &ContactList::ft, &ContactList::moment, &ContactList::torque_i,
                 &ContactList::torque_j})
    cmp(a.*m, b.*m);
  for (std::size_t c = 0; c < a.size(); ++c) r.mismatch += a.state[c] != b.state[c] ? 1 : 0;
  return r;
}

// arg 0 alpha (-), arg 1 threads
void BM_proto_pair_forces(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  const double alpha = static_cast<double>(state.range(0));
  use_threads(state, static_cast<int>(state.range(1)));
  const SystemParams sp = table1_system(alpha, Kernel::fast);
  const LawVariant v = variant_for(sp.specimen);

  // agreement with the reference kernel: three passes each, so that the history feeds back
  ContactList ref = prep->contacts, pro = prep->contacts;
  for (int k = 0; k < 3; ++k) {
    pair_forces(sp.specimen, v, prep->particles, ref, 0, ref.size(), sp.dt, Kernel::reference);
    proto_pair_forces(sp.specimen, v, prep->particles, pro, 0, pro.size(), sp.dt);
  }
  const Agreement agree = compare(ref, pro);

  ContactList cl = prep->contacts;
  for (auto _ : state) {
    proto_pair_forces(sp.specimen, v, prep->particles, cl, 0, cl.size(), sp.dt);
    benchmark::DoNotOptimize(cl.fx.data());
    benchmark::ClobberMemory();
  }
  contact_counters(state, *prep);
  state.counters["rolling"] = v.rolling ? 1 : 0;
  state.counters["mismatch"] = agree.mismatch;
  state.counters["max_rel"] = agree.max_rel;
}
BENCHMARK(BM_proto_pair_forces)
    ->ArgNames({"alpha", "threads"})
    ->ArgsProduct({{0, 5}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
