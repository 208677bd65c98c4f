// Prototypes for the fast kernels, measured against the kernels in bench_proto_kernel.cpp before
// they are folded into kernels/. The pair kernel prototype is folded (kernels/src/
// pair_kernel_fast.hpp); the branch-free and packed gathers below are still prototypes.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include <omp.h>

#include "mdem/contact_law.hpp"
#include "mdem/contacts.hpp"
#include "mdem/particles.hpp"

namespace mdem::bench {

/// The prototype pair kernel has been folded into kernels/src/pair_kernel_fast.hpp (the rules that
/// make it vectorise are written there); this entry point now runs that kernel, so the prototype
/// cycle below measures it together with the prototype gather.
inline void proto_pair_forces(const ContactParams& p, LawVariant v, const Particles& parts,
                              ContactList& cl, std::size_t begin, std::size_t end, double dt) {
  pair_forces(p, v, parts, cl, begin, end, dt, Kernel::fast);
}

}  // namespace mdem::bench

namespace mdem::bench {

// (Gather prototype 1, the branch-free gather, is gather_forces() itself since 4d32cb3.)

/// Gather prototype 2: the contact pass also writes, per contact, one 32-byte record
/// {fx, fy, torque_i, torque_j} (here copied from the ContactList's arrays outside the timed
/// region), so that each gather entry touches one half cache line instead of three arrays.
struct alignas(32) GatherRecord {
  double fx, fy, ti, tj;  // N, N, N m, N m
};

inline void pack_gather_records(const ContactList& cl, aligned_vector<GatherRecord>& rec) {
  rec.resize(cl.size());
  for (std::size_t c = 0; c < cl.size(); ++c)
    rec[c] = GatherRecord{cl.fx[c], cl.fy[c], cl.torque_i[c], cl.torque_j[c]};
}

inline void proto_gather_packed(Particles& parts, const ContactList& cl,
                                const aligned_vector<GatherRecord>& rec) {
  const auto np = static_cast<std::ptrdiff_t>(parts.size());
#pragma omp parallel
  {
    const std::uint32_t* __restrict start = cl.gather_start.data();
    const std::uint32_t* __restrict entry = cl.gather_entry.data();
    const GatherRecord* __restrict r = rec.data();
    double* __restrict pfx = parts.fx.data();
    double* __restrict pfy = parts.fy.data();
    double* __restrict ptq = parts.torque.data();
#pragma omp for schedule(static)
    for (std::ptrdiff_t k = 0; k < np; ++k) {
      double fx = 0.0, fy = 0.0, tq = 0.0;
      const std::uint32_t e1 = start[k + 1];
      for (std::uint32_t e = start[k]; e < e1; ++e) {
        const GatherRecord& g = r[entry[e] >> 1];
        const bool is_j = (entry[e] & 1u) != 0;
        const double sign = is_j ? 1.0 : -1.0;
        fx += sign * g.fx;
        fy += sign * g.fy;
        tq += is_j ? g.tj : g.ti;
      }
      pfx[k] = fx;
      pfy[k] = fy;
      ptq[k] = tq;
    }
  }
}

}  // namespace mdem::bench
