// The prototype fast kernel (proto_kernel.hpp) against the library's kernels, on the same contact
// list as BM_pair_forces. Before timing, each configuration checks the prototype against the
// reference kernel over every contact and every output array; counter "mismatch" is the number
// of doubles (and state bytes) that differ in any bit, "max_rel" the largest relative difference
// (0: bitwise), from the packing's zero history; "mismatch_slip"/"max_rel_slip" the same from a
// random history under which "sliding_slip" contacts slide and "rolling_slip" roll-slip.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "bench_common.hpp"
#include "mdem/integrate.hpp"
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

  // agreement with the reference kernel: three passes each, so that the history feeds back;
  // once from the packing's zero history (every contact sticks), once from a seeded random
  // history large enough that many contacts slide and roll-slip (both branches exercised)
  auto agreement = [&](const ContactList& start, double& slid, double& rolled) {
    ContactList ref = start, pro = start;
    for (int k = 0; k < 3; ++k) {
      pair_forces(sp.specimen, v, prep->particles, ref, 0, ref.size(), sp.dt, Kernel::reference);
      proto_pair_forces(sp.specimen, v, prep->particles, pro, 0, pro.size(), sp.dt);
    }
    slid = rolled = 0;
    for (std::size_t c = 0; c < ref.size(); ++c) {
      slid += (ref.state[c] & ContactState::sliding) ? 1 : 0;
      rolled += (ref.state[c] & ContactState::rolling_slip) ? 1 : 0;
    }
    return compare(ref, pro);
  };
  double slid0 = 0, rolled0 = 0, slid1 = 0, rolled1 = 0;
  const Agreement agree = agreement(prep->contacts, slid0, rolled0);
  ContactList hot = prep->contacts;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> us(-2e-4, 2e-4), tr(-0.1, 0.1);  // m, rad
  for (std::size_t c = 0; c < hot.size(); ++c) {
    hot.u_s[c] = us(rng);
    hot.theta_r[c] = tr(rng);
  }
  const Agreement agree_slip = agreement(hot, slid1, rolled1);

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
  state.counters["mismatch_slip"] = agree_slip.mismatch;
  state.counters["max_rel_slip"] = agree_slip.max_rel;
  state.counters["sliding_slip"] = slid1;       // contacts sliding in the random-history check
  state.counters["rolling_slip"] = rolled1;     // contacts at the rolling limit there
}
BENCHMARK(BM_proto_pair_forces)
    ->ArgNames({"alpha", "threads"})
    ->ArgsProduct({{0, 5}, {1, 2}})
    ->UseRealTime()->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

// Gather prototypes against gather_forces(). arg 0 variant (0 library gather_forces, which is the
// branch-free prototype since 4d32cb3; 2 packed records), arg 1 threads. "mismatch": doubles of
// fx, fy, torque differing in any bit from gather_forces().
void BM_proto_gather(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  const int variant = static_cast<int>(state.range(0));
  use_threads(state, static_cast<int>(state.range(1)));
  const ContactList& cl = prep->contacts;
  aligned_vector<GatherRecord> rec;
  pack_gather_records(cl, rec);
  auto run = [&](Particles& p) {
    switch (variant) {
      case 2: proto_gather_packed(p, cl, rec); break;
      default: gather_forces(p, cl); break;
    }
  };
  Particles ref = prep->particles, p = prep->particles;
  gather_forces(ref, cl);
  run(p);
  double mismatch = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    mismatch += (std::memcmp(&p.fx[k], &ref.fx[k], sizeof(double)) != 0) +
                (std::memcmp(&p.fy[k], &ref.fy[k], sizeof(double)) != 0) +
                (std::memcmp(&p.torque[k], &ref.torque[k], sizeof(double)) != 0);
  for (auto _ : state) {
    run(p);
    benchmark::DoNotOptimize(p.fx.data());
    benchmark::ClobberMemory();
  }
  contact_counters(state, *prep);
  state.counters["mismatch"] = mismatch;
}
BENCHMARK(BM_proto_gather)
    ->ArgNames({"variant", "threads"})
    ->ArgsProduct({{0, 2}, {1, 2}})
    ->UseRealTime()->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

// What a cycle costs with both prototypes: the neighbour check (the max displacement since the
// build, as System does), proto_pair_forces, proto_gather_branchless, leapfrog, and the held
// edge frame of BM_system_step/frame:1. It never rebuilds: System rebuilds twice in these 1000
// cycles (the tangential history starts at zero, so the packing relaxes a little; "max_move" is
// the largest displacement, against skin/2 = 5e-4 m), which costs it ~2 x 8 ms / 1000 = 16 us a
// cycle on average, not included here.
// Compare with BM_system_step/alpha:A/fast:1/threads:T/frame:1. arg 0 alpha, arg 1 threads.
void BM_proto_cycle(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  const Packing* pk = packing_or_skip(state);
  if (!prep || !pk) return;
  const double alpha = static_cast<double>(state.range(0));
  use_threads(state, static_cast<int>(state.range(1)));
  const SystemParams sp = table1_system(alpha, Kernel::fast);
  const LawVariant v = variant_for(sp.specimen);
  Particles p = prep->particles;
  ContactList cl = prep->contacts;
  const Frame frame = edge_frame(*pk, sp.skin);
  frame.restore(p);
  const aligned_vector<double> xb(p.x), yb(p.y);
  const auto n = static_cast<std::ptrdiff_t>(p.size());
  double moved = 0;
  for (auto _ : state) {
    const double* __restrict x = p.x.data();
    const double* __restrict y = p.y.data();
    double d2 = 0.0;
#pragma omp parallel for simd reduction(max : d2) schedule(static)
    for (std::ptrdiff_t k = 0; k < n; ++k) {
      const double dx = x[k] - xb[static_cast<std::size_t>(k)], dy = y[k] - yb[static_cast<std::size_t>(k)];
      d2 = std::max(d2, dx * dx + dy * dy);
    }
    moved = std::max(moved, d2);
    proto_pair_forces(sp.specimen, v, p, cl, 0, cl.size(), sp.dt);
    gather_forces(p, cl);  // the branch-free prototype, folded in
    leapfrog(p, sp.dt, 0.0);
    frame.restore(p);
    benchmark::ClobberMemory();
  }
  contact_counters(state, *prep);
  state.counters["max_move"] = std::sqrt(moved);  // m
  state.counters["touching"] = static_cast<double>(cl.touching_count(0, cl.size()));
}
BENCHMARK(BM_proto_cycle)
    ->ArgNames({"alpha", "threads"})
    ->ArgsProduct({{0, 5}, {1, 2}})
    ->Iterations(1000)
    ->UseRealTime()
    ->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
