// Families (b) ContactList::rebuild with the history merge, (d) gather_forces, and (f) the gather
// floor: the least memory traffic any contact-wise pass plus per-disc gather must do.
#include <random>

#include "bench_common.hpp"
#include "mdem/contacts.hpp"

namespace mdem::bench {
namespace {

// (b) Replace the pairs by the same candidate set, carrying every contact's history over (the
// merge finds all of them). History set to seeded random values so that the merge copies data.
void BM_contact_list_rebuild(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  use_threads(state, 1);  // rebuild is serial
  ContactList cl = prep->contacts;
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> us(-1e-6, 1e-6);
  for (std::size_t c = 0; c < cl.size(); ++c) {
    cl.u_s[c] = us(rng);
    cl.theta_r[c] = us(rng);
  }
  for (auto _ : state) {
    cl.rebuild(prep->particles, prep->pairs);
    benchmark::DoNotOptimize(cl.u_s.data());
    benchmark::ClobberMemory();
  }
  state.counters["pairs/s"] = per_second(static_cast<double>(prep->pairs.size()));
  state.counters["s/pair"] = seconds_per(static_cast<double>(prep->pairs.size()));
}
BENCHMARK(BM_contact_list_rebuild)->UseRealTime()->Apply(spread_statistics)->Unit(benchmark::kMicrosecond);

// (d) The per-disc CSR gather of fx, fy, torque (3 doubles per entry, ~4.7 entries per disc).
void BM_gather_forces(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  use_threads(state, static_cast<int>(state.range(0)));
  Particles p = prep->particles;
  for (auto _ : state) {
    gather_forces(p, prep->contacts);
    benchmark::DoNotOptimize(p.fx.data());
    benchmark::ClobberMemory();
  }
  contact_counters(state, *prep);
}
BENCHMARK(BM_gather_forces)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Apply(spread_statistics)->Unit(benchmark::kMicrosecond);

// (f) Floor, contact part: stream (i, j), read x, y, vx, vy, omega, radius of both discs, write
// one double per contact. All twelve loads feed the result, so none can be dropped.
void floor_contacts(const ContactList& cl, const Particles& s, double* __restrict out) {
  const auto n = static_cast<std::ptrdiff_t>(cl.size());
  const std::uint32_t* __restrict ci = cl.i.data();
  const std::uint32_t* __restrict cj = cl.j.data();
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict w = s.omega.data();
  const double* __restrict r = s.radius.data();
#pragma omp parallel for simd schedule(static)
  for (std::ptrdiff_t c = 0; c < n; ++c) {
    const std::uint32_t a = ci[c], b = cj[c];
    out[c] = (x[b] - x[a]) + (y[b] - y[a]) + (vx[b] - vx[a]) + (vy[b] - vy[a]) +
             (w[b] + w[a]) + (r[b] + r[a]);
  }
}

// (f) Floor, contact part with the disc state packed per disc into one 64-byte record (x, y, vx,
// vy, omega, radius, inv_mass, pad): one cache line per disc instead of one per array.
struct alignas(64) DiscRecord {
  double x, y, vx, vy, w, r, im, pad;
};
void pack_records(const Particles& s, DiscRecord* __restrict rec) {
  const auto n = static_cast<std::ptrdiff_t>(s.size());
  // no `simd`: a struct store per disc, which clang cannot vectorise (and warns)
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k)
    rec[k] = DiscRecord{s.x[k], s.y[k], s.vx[k], s.vy[k], s.omega[k], s.radius[k], s.inv_mass[k], 0.0};
}
void floor_contacts_records(const ContactList& cl, const DiscRecord* __restrict rec,
                            double* __restrict out, bool vector) {
  const auto n = static_cast<std::ptrdiff_t>(cl.size());
  const std::uint32_t* __restrict ci = cl.i.data();
  const std::uint32_t* __restrict cj = cl.j.data();
  if (vector) {
#pragma omp parallel for simd schedule(static)
    for (std::ptrdiff_t c = 0; c < n; ++c) {
      const DiscRecord& a = rec[ci[c]];
      const DiscRecord& b = rec[cj[c]];
      out[c] = (b.x - a.x) + (b.y - a.y) + (b.vx - a.vx) + (b.vy - a.vy) + (b.w + a.w) + (b.r + a.r);
    }
  } else {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t c = 0; c < n; ++c) {
      const DiscRecord& a = rec[ci[c]];
      const DiscRecord& b = rec[cj[c]];
      out[c] = (b.x - a.x) + (b.y - a.y) + (b.vx - a.vx) + (b.vy - a.vy) + (b.w + a.w) + (b.r + a.r);
    }
  }
}

// (f) Floor, disc part: the CSR gather of one double per entry, signed by the side of the disc.
void floor_gather(const ContactList& cl, const double* __restrict val, double* __restrict out,
                  std::size_t np) {
  const std::uint32_t* __restrict start = cl.gather_start.data();
  const std::uint32_t* __restrict entry = cl.gather_entry.data();
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(np); ++k) {
    double acc = 0.0;
    for (std::uint32_t e = start[k]; e < start[k + 1]; ++e) {
      const double v = val[entry[e] >> 1];
      acc += (entry[e] & 1u) ? v : -v;
    }
    out[k] = acc;
  }
}

// arg 0 threads, arg 1: 0 contact part only, 1 disc part only, 2 both (the floor of a force pass
// plus gather)
void BM_gather_floor(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  use_threads(state, static_cast<int>(state.range(0)));
  const int part = static_cast<int>(state.range(1));
  const ContactList& cl = prep->contacts;
  const Particles& s = prep->particles;
  aligned_vector<double> per_contact(cl.size(), 1.0), per_disc(s.size(), 0.0);
  std::vector<DiscRecord, AlignedAllocator<DiscRecord>> rec(s.size());
  pack_records(s, rec.data());
  for (auto _ : state) {
    if (part == 3 || part == 4) {
      floor_contacts_records(cl, rec.data(), per_contact.data(), part == 3);
      continue;
    }
    if (part != 1) floor_contacts(cl, s, per_contact.data());
    if (part != 0) floor_gather(cl, per_contact.data(), per_disc.data(), s.size());
    benchmark::DoNotOptimize(per_contact.data());
    benchmark::DoNotOptimize(per_disc.data());
    benchmark::ClobberMemory();
  }
  contact_counters(state, *prep);
}
BENCHMARK(BM_gather_floor)
    ->ArgNames({"threads", "part"})
    ->ArgsProduct({{1, 2}, {0, 1, 2, 3, 4}})
    ->UseRealTime()->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
