#include "mdem/contacts.hpp"

#include "pair_kernel_fast.hpp"

#include "mdem/threading.hpp"

#include <algorithm>
#include <numeric>

namespace mdem {

PairClass classify_pair(const Particles& p, std::uint32_t i, std::uint32_t j) {
  const auto gi = p.group[i], gj = p.group[j];
  const auto inner = static_cast<std::uint8_t>(Group::inner);
  if (gi == inner && gj == inner) return PairClass::specimen;
  if (gi == gj && gi != inner) {
    const int d = p.chain[i] - p.chain[j];
    if (d == 1 || d == -1) return PairClass::excluded;
  }
  return PairClass::boundary;
}

void ContactList::rebuild(const Particles& p, const std::vector<PairIndex>& pairs) {
  // old history, sorted by key
  std::vector<std::uint32_t> old_order(key.size());
  std::iota(old_order.begin(), old_order.end(), 0u);
  std::sort(old_order.begin(), old_order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  const auto old_key = key;
  const auto old_us = u_s;
  const auto old_tr = theta_r;

  // new pairs: specimen class first, then boundary class, each in candidate order
  std::vector<PairIndex> spec, bound;
  spec.reserve(pairs.size());
  for (const auto& pr : pairs) {
    switch (classify_pair(p, pr.i, pr.j)) {
      case PairClass::specimen: spec.push_back(pr); break;
      case PairClass::boundary: bound.push_back(pr); break;
      case PairClass::excluded: break;
    }
  }
  n_specimen = spec.size();
  const std::size_t n = spec.size() + bound.size();
  i.resize(n);
  j.resize(n);
  key.resize(n);
  for (std::size_t c = 0; c < n; ++c) {
    const PairIndex& pr = c < n_specimen ? spec[c] : bound[c - n_specimen];
    i[c] = pr.i;
    j[c] = pr.j;
    key[c] = contact_key(p.id[pr.i], p.id[pr.j]);
  }
  u_s.assign(n, 0.0);
  theta_r.assign(n, 0.0);

  // merge: one pass over both key-sorted sequences
  std::vector<std::uint32_t> new_order(n);
  std::iota(new_order.begin(), new_order.end(), 0u);
  std::sort(new_order.begin(), new_order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
  std::size_t a = 0;
  for (const std::uint32_t c : new_order) {
    while (a < old_order.size() && old_key[old_order[a]] < key[c]) ++a;
    if (a < old_order.size() && old_key[old_order[a]] == key[c]) {
      u_s[c] = old_us[old_order[a]];
      theta_r[c] = old_tr[old_order[a]];
    }
  }

  rebuild_gather(p);
}

void ContactList::rebuild_gather(const Particles& p) {
  const std::size_t n = size();
  for (auto* v : {&fx, &fy, &fn, &ft, &moment, &torque_i, &torque_j}) v->assign(n, 0.0);
  state.assign(n, 0);

  // gather: per disc, its contacts ordered by partner id
  const std::size_t np = p.size();
  gather_start.assign(np + 1, 0);
  for (std::size_t c = 0; c < n; ++c) {
    ++gather_start[i[c] + 1];
    ++gather_start[j[c] + 1];
  }
  for (std::size_t k = 0; k < np; ++k) gather_start[k + 1] += gather_start[k];
  gather_entry.resize(2 * n);
  std::vector<std::uint32_t> fill(gather_start.begin(), gather_start.end() - 1);
  for (std::size_t c = 0; c < n; ++c) {
    gather_entry[fill[i[c]]++] = static_cast<std::uint32_t>(c << 1);
    gather_entry[fill[j[c]]++] = static_cast<std::uint32_t>((c << 1) | 1u);
  }
  auto partner_id = [&](std::uint32_t e) { return p.id[(e & 1u) ? i[e >> 1] : j[e >> 1]]; };
  for (std::size_t k = 0; k < np; ++k)
    std::sort(gather_entry.begin() + gather_start[k], gather_entry.begin() + gather_start[k + 1],
              [&](std::uint32_t x, std::uint32_t y) { return partner_id(x) < partner_id(y); });
}

std::size_t ContactList::touching_count(std::size_t begin, std::size_t end) const {
  std::size_t n = 0;
  for (std::size_t c = begin; c < end; ++c) n += (state[c] & ContactState::touching) ? 1 : 0;
  return n;
}

namespace {

template <LawVariant V>
inline void one_contact(const ContactParams& p, const Particles& s, ContactList& cl, std::size_t c,
                        double dt) {
  const std::uint32_t a = cl.i[c], b = cl.j[c];
  const ContactGeometry g = disc_disc_geometry(
      s.x[a], s.y[a], s.vx[a], s.vy[a], s.omega[a], s.radius[a], 1.0 / s.inv_mass[a], s.x[b],
      s.y[b], s.vx[b], s.vy[b], s.omega[b], s.radius[b], 1.0 / s.inv_mass[b], p.lever);
  ContactHistory h{cl.u_s[c], cl.theta_r[c]};
  const ContactResult r = contact_law<V>(p, g, h, dt);
  cl.u_s[c] = h.u_s;
  cl.theta_r[c] = h.theta_r;
  cl.fn[c] = r.fn;
  cl.ft[c] = r.ft;
  cl.moment[c] = r.moment;
  // force on j: N n + T t, t = (-n_y, n_x); zero for an open contact
  cl.fx[c] = r.fn * g.nx - r.ft * g.ny;
  cl.fy[c] = r.fn * g.ny + r.ft * g.nx;
  cl.torque_i[c] = r.torque_i;
  cl.torque_j[c] = r.torque_j;
  cl.state[c] = static_cast<std::uint8_t>((r.touching ? ContactState::touching : 0) |
                                          (r.sliding ? ContactState::sliding : 0) |
                                          (r.rolling_slip ? ContactState::rolling_slip : 0));
}

template <LawVariant V>
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-vectorize")))
#endif
void reference_pass(const ContactParams& p, const Particles& s, ContactList& cl, std::size_t begin,
                    std::size_t end, double dt) {
#if defined(__clang__)
#pragma clang loop vectorize(disable)
#endif
  for (std::size_t c = begin; c < end; ++c) one_contact<V>(p, s, cl, c, dt);
}

template <LawVariant V>
void fast_pass(const ContactParams& p, const Particles& s, ContactList& cl, std::size_t begin,
               std::size_t end, double dt) {
  detail::fast_pass_simd<V>(p, s, cl, begin, end, dt);
}

}  // namespace

void pair_forces(const ContactParams& p, LawVariant v, const Particles& parts, ContactList& cl,
                 std::size_t begin, std::size_t end, double dt, Kernel kernel) {
  if (begin >= end) return;
  dispatch_variant(v, [&]<LawVariant V>() {
    if (kernel == Kernel::reference) reference_pass<V>(p, parts, cl, begin, end, dt);
    else fast_pass<V>(p, parts, cl, begin, end, dt);
  });
}

void gather_forces(Particles& parts, const ContactList& cl) {
  const auto np = static_cast<std::ptrdiff_t>(parts.size());
#pragma omp parallel if (np > parallel_threshold)
  {
    const std::uint32_t* __restrict start = cl.gather_start.data();
    const std::uint32_t* __restrict entry = cl.gather_entry.data();
    const double* __restrict cfx = cl.fx.data();
    const double* __restrict cfy = cl.fy.data();
    const double* __restrict cti = cl.torque_i.data();
    const double* __restrict ctj = cl.torque_j.data();
    double* __restrict pfx = parts.fx.data();
    double* __restrict pfy = parts.fy.data();
    double* __restrict ptq = parts.torque.data();
    // the side of the disc as a sign and a select, not a branch (it is unpredictable: half the
    // entries are each side); x + (-1) v == x - v, so the sums are the same bits
#pragma omp for schedule(static)
    for (std::ptrdiff_t k = 0; k < np; ++k) {
      double fx = 0.0, fy = 0.0, tq = 0.0;
      const std::uint32_t e1 = start[k + 1];
      for (std::uint32_t e = start[k]; e < e1; ++e) {
        const std::uint32_t c = entry[e] >> 1;
        const bool is_j = (entry[e] & 1u) != 0;
        const double sign = is_j ? 1.0 : -1.0;
        fx += sign * cfx[c];
        fy += sign * cfy[c];
        tq += is_j ? ctj[c] : cti[c];
      }
      pfx[k] = fx;
      pfy[k] = fy;
      ptq[k] = tq;
    }
  }
}

}  // namespace mdem
