// The fast contact-wise kernel: the MDEM law of contact_law.hpp written out as one basic block
// over the contact arrays, so that g++ 12 and clang 14 vectorise it. Private to contacts.cpp.
//
// It must give the same results as the scalar reference kernel (contact_law<V>() +
// disc_disc_geometry() in a plain loop); tests/test_contacts.cpp checks that on a loaded,
// flowing packing. Why it is written this way (measured with bench/bench_proto_kernel.cpp):
//  1. raw __restrict pointers for every array, taken inside the parallel region: the uint8_t
//     `state` store otherwise may alias the vectors' data pointers (char aliases everything);
//  2. parameters hoisted into locals (sqrt(k_n), sqrt(k_s) once per call; the slip limits keep
//     their division, limit / k, so that the results stay bitwise equal);
//  3. no early return and no if/else on the contact state: every branch of the law is computed
//     and chosen with a select, so the loop body is one basic block;
//  4. the rolling lever as loop-invariant 0/1 weights (exact) instead of a switch;
//  5. the body written in the loop (the compilers would not inline the law into the OpenMP loop);
//  6. `omp parallel` with a static block per thread computed by hand and `omp simd` on it;
//  7. the state bits built with bitwise operations on the bools;
//  8. no division or square root that a contact does not need: the discs' masses 1/inv_mass are
//     computed once per disc (cl.disc_mass, same bits), and r_eff = r_i r_j/(r_i + r_j) with its
//     square root only for the levers that use it (ReffLever), chosen once per call.
#pragma once

#include <omp.h>

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "mdem/contact_law.hpp"
#include "mdem/contacts.hpp"
#include "mdem/particles.hpp"
#include "mdem/threading.hpp"

namespace mdem::detail {

template <LawVariant V, bool ReffLever>
void fast_pass_simd(const ContactParams& p, const Particles& s, ContactList& cl, std::size_t begin,
                     std::size_t end, double dt) {
  const auto b0 = static_cast<std::ptrdiff_t>(begin), b1 = static_cast<std::ptrdiff_t>(end);
  const auto np = static_cast<std::ptrdiff_t>(s.size());
  // m = 1/inv_mass of every disc a contact of [begin, end) touches: all discs for a large range
  // (in the parallel region below), only those referenced for a small one (here)
  cl.disc_mass.resize(s.size());
  const bool all_masses = 2 * (b1 - b0) >= np;
  if (!all_masses)
    for (std::ptrdiff_t c = b0; c < b1; ++c) {
      cl.disc_mass[cl.i[c]] = 1.0 / s.inv_mass[cl.i[c]];
      cl.disc_mass[cl.j[c]] = 1.0 / s.inv_mass[cl.j[c]];
    }
#pragma omp parallel firstprivate(dt, b0, b1, np, all_masses) if (b1 - b0 > parallel_threshold)
  {
  // every pointer and parameter is a local of the parallel region: shared (captured) variables
  // are read through memory that the uint8_t store may alias, and clang then cannot vectorise
  const std::uint32_t* __restrict ci = cl.i.data();
  const std::uint32_t* __restrict cj = cl.j.data();
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict vx = s.vx.data();
  const double* __restrict vy = s.vy.data();
  const double* __restrict w = s.omega.data();
  const double* __restrict rad = s.radius.data();
  const double* __restrict im = s.inv_mass.data();
  double* __restrict mass = cl.disc_mass.data();
  double* __restrict us_ = cl.u_s.data();
  double* __restrict tr_ = cl.theta_r.data();
  double* __restrict fx_ = cl.fx.data();
  double* __restrict fy_ = cl.fy.data();
  double* __restrict fn_ = cl.fn.data();
  double* __restrict ft_ = cl.ft.data();
  double* __restrict mo_ = cl.moment.data();
  double* __restrict ti_ = cl.torque_i.data();
  double* __restrict tj_ = cl.torque_j.data();
  std::uint8_t* __restrict st_ = cl.state.data();

  const double kn = p.kn, ks = p.ks, kr = p.kr, mu = p.mu, eta_r = p.eta_r, alpha = p.alpha;
  const double coh = p.cohesion, mcoh = p.moment_cohesion;
  const double two_zeta = 2.0 * p.damping_ratio;
  const double sqrt_kn = std::sqrt(kn), sqrt_ks = std::sqrt(ks);
  // the lever kind as loop-invariant 0/1 weights: a select on a loop-invariant bool makes g++
  // unswitch the loop, and some of the versions then fail to vectorise
  const double lever_mean = p.lever == RollingLever::mean_radius ? 1.0 : 0.0;
  const double lever_min = p.lever == RollingLever::min_radius ? 1.0 : 0.0;
  const double lever_width = p.lever == RollingLever::contact_width ? 1.0 : 0.0;
  const double lever_eff = p.lever == RollingLever::effective_radius ? 1.0 : 0.0;
  const double lever_chord = p.lever == RollingLever::contact_chord ? 1.0 : 0.0;
  const double lever_fixed = p.lever == RollingLever::fixed ? p.rolling_length : 0.0;

  // static blocks computed by hand into locals: with `omp parallel for simd` the loop bounds live
  // in memory that the uint8_t store may alias, and clang then gives up ("could not determine
  // number of loop iterations")
  if (all_masses) {
#pragma omp for simd schedule(static)
    for (std::ptrdiff_t k = 0; k < np; ++k) mass[k] = 1.0 / im[k];
  }  // (the implicit barrier of the omp for: every mass is written before any contact reads it)
  const std::ptrdiff_t nt = omp_get_num_threads(), t = omp_get_thread_num();
  const std::ptrdiff_t chunk = (b1 - b0 + nt - 1) / nt;
  const std::ptrdiff_t lo = b0 + t * chunk;
  const std::ptrdiff_t hi = lo + chunk < b1 ? lo + chunk : b1;
#pragma omp simd
  for (std::ptrdiff_t c = lo; c < hi; ++c) {
    const std::uint32_t a = ci[c], b = cj[c];
    // geometry (disc_disc_geometry)
    const double ri = rad[a], rj = rad[b];
    const double dx = x[b] - x[a], dy = y[b] - y[a];
    const double dist = std::sqrt(dx * dx + dy * dy);
    const double inv = 1.0 / dist;
    const double nx = dx * inv, ny = dy * inv;
    const double delta = ri + rj - dist;
    const double arm_i = ri - 0.5 * delta, arm_j = rj - 0.5 * delta;
    const double dvx = vx[b] - vx[a], dvy = vy[b] - vy[a];
    const double wi = w[a], wj = w[b];
    const double mi = mass[a], mj = mass[b];
    // effective_mass(): a body of infinite mass (inv_mass = 0) acts like a wall
    const bool inf_i = std::isinf(mi), inf_j = std::isinf(mj);
    const double m_eff = inf_i ? (inf_j ? 0.0 : mj) : (inf_j ? mi : mi * mj / (mi + mj));
    const bool touching = delta > 0.0;

    const double tx = -ny, ty = nx;
    const double vn = dvx * nx + dvy * ny;
    const double vt = dvx * tx + dvy * ty - (wi * arm_i + wj * arm_j);

    // normal
    const double en = kn * delta;
    double fn = en, cs = 0.0;
    if constexpr (V.damping) {
      const double crit = two_zeta * std::sqrt(m_eff);
      const double cn = crit * sqrt_kn;
      cs = crit * sqrt_ks;
      fn = minus_product(fn, cn, vn);
    }
    fn = fn > 0.0 ? fn : 0.0;

    // shear (stick/slip); without friction (mu = c = 0) the contact always slides and carries no
    // shear force
    double us = 0.0, ft = 0.0;
    bool sliding = true;
    if constexpr (V.friction) {
      us = us_[c] + vt * dt;
      double shear_limit = mu * en;
      if constexpr (V.cohesion) shear_limit += coh;
      const double ft_spring = -ks * us;
      sliding = std::abs(ft_spring) >= shear_limit;
      const double us_slip = std::copysign(shear_limit / ks, us);
      double ft_stick = ft_spring;
      if constexpr (V.damping) ft_stick -= cs * vt;
      us = sliding ? us_slip : us;
      ft = sliding ? -ks * us_slip : ft_stick;
    } else {
      (void)vt;
      (void)cs;
    }

    // rolling
    double tr = 0.0, mom = 0.0;
    bool rslip = false;
    if constexpr (V.rolling) {
      double lever = lever_mean * (0.5 * (ri + rj)) + lever_min * (ri < rj ? ri : rj) + lever_fixed;
      if constexpr (ReffLever) {
        const double r_eff = ri * rj / (ri + rj);
        const double d_pos = delta > 0.0 ? delta : 0.0;
        const double width = delta > 0.0 ? 2.0 * std::sqrt(r_eff * d_pos) : 0.0;
        const double chord = delta > 0.0 ? 2.0 * std::sqrt(2.0 * r_eff * d_pos) : 0.0;
        lever = lever + lever_width * width + lever_eff * r_eff + lever_chord * chord;
      }  // exact: the other terms are +0
      const double wr = wi - wj;
      tr = tr_[c] + wr * dt;
      double moment_limit = alpha * lever * en;
      if constexpr (V.cohesion) moment_limit += mcoh;
      const double m_spring = -kr * tr;
      rslip = std::abs(m_spring) >= moment_limit;
      const double tr_slip = std::copysign(moment_limit / kr, tr);
      double m_stick = m_spring;
      if constexpr (V.damping) m_stick -= eta_r * wr;
      tr = rslip ? tr_slip : tr;
      mom = rslip ? -kr * tr_slip : m_stick;
      // no rolling element when the limit is 0 (alpha = M_c = 0): free rolling
      const bool element = moment_limit > 0.0;
      rslip = element & rslip;
      tr = element ? tr : 0.0;
      mom = element ? mom : 0.0;
    }

    // an open contact carries nothing and forgets
    fn = touching ? fn : 0.0;
    ft = touching ? ft : 0.0;
    mom = touching ? mom : 0.0;
    us_[c] = touching ? us : 0.0;
    tr_[c] = touching ? tr : 0.0;
    fn_[c] = fn;
    ft_[c] = ft;
    mo_[c] = mom;
    fx_[c] = fn * nx - ft * ny;
    fy_[c] = fn * ny + ft * nx;
    ti_[c] = touching ? -arm_i * ft + mom : 0.0;
    tj_[c] = touching ? -arm_j * ft - mom : 0.0;
    // bitwise, not &&/?: : clang otherwise fails on the rolling variants ("cannot identify array
    // bounds")
    st_[c] = static_cast<std::uint8_t>(static_cast<int>(touching) |
                                       (static_cast<int>(touching & sliding) << 1) |
                                       (static_cast<int>(touching & rslip) << 2));
  }
  }
}

}  // namespace mdem::detail
