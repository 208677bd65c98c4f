// The MDEM contact law of contact_law.hpp written once, on Google Highway vectors: one contact per
// lane. The same templates serve the fast pass over the contact arrays (full vectors), the scalar
// reference pass and contact_law() for disc-wall contacts and the tests (one lane,
// hn::CappedTag<double, 1>), so the two passes give the same bits by construction and
// tests/test_contacts.cpp checks that they do.
//
// A per-target header: contact_law.cpp and contacts.cpp include it once per SIMD target through
// hwy/foreach_target.h (runtime dispatch picks the target the CPU supports). Rules it keeps:
//  - every fused multiply-add is written out (hn::MulAdd and relatives); the project builds with
//    -ffp-contract=off, so no compiler fuses anything else and g++ and clang give the same bits;
//  - only correctly rounded operations (+ - * / sqrt, fma, selects, sign copies): no reciprocal
//    or square-root approximations, whose bits differ between AVX2 and AVX-512;
//  - no branch on a contact's state: both sides of the stick/slip and roll/slip logic are
//    computed and selected per lane.
// Targets without FMA (SSE4 and older) round a MulAdd twice: their last bits differ from AVX2's
// and AVX-512's, which agree.
// The vectors travel in small structs (LawConstants, Frame, Forces): fine for x86's fixed-size
// vectors, not for Arm SVE's or RISC-V V's sizeless ones (not built for).
#if defined(MDEM_CONTACT_LAW_INL_HPP_) == defined(HWY_TARGET_TOGGLE)
#ifdef MDEM_CONTACT_LAW_INL_HPP_
#undef MDEM_CONTACT_LAW_INL_HPP_
#else
#define MDEM_CONTACT_LAW_INL_HPP_
#endif

#include <hwy/highway.h>

#include <cstdint>

#include "mdem/contact_law.hpp"

HWY_BEFORE_NAMESPACE();
namespace mdem::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class D>
using Vec = hn::Vec<D>;
template <class D>
using Mask = hn::Mask<D>;
using OneLane = hn::CappedTag<double, 1>;

/// A law's parameters, broadcast once per pass (units as in ContactParams).
template <class D>
struct LawConstants {
  Vec<D> kn, neg_ks, inv_ks, neg_kr, inv_kr, mu, cohesion, alpha, moment_cohesion, eta_r;
  Vec<D> cn_unit, cs_unit;  // 2 zeta sqrt(k_n), 2 zeta sqrt(k_s): the dashpots over sqrt(m_eff)
  Vec<D> dt;                // s
  LawConstants(D d, const ContactParams& p, double step)
      : kn(hn::Set(d, p.kn)), neg_ks(hn::Set(d, -p.ks)), inv_ks(hn::Set(d, 1.0 / p.ks)),
        neg_kr(hn::Set(d, -p.kr)), inv_kr(hn::Set(d, 1.0 / p.kr)), mu(hn::Set(d, p.mu)),
        cohesion(hn::Set(d, p.cohesion)), alpha(hn::Set(d, p.alpha)),
        moment_cohesion(hn::Set(d, p.moment_cohesion)), eta_r(hn::Set(d, p.eta_r)),
        cn_unit(hn::Set(d, 2.0 * p.damping_ratio * std::sqrt(p.kn))),
        cs_unit(hn::Set(d, 2.0 * p.damping_ratio * std::sqrt(p.ks))), dt(hn::Set(d, step)) {}
};

/// ContactGeometry, one contact per lane (with sqrt(m_eff) in place of m_eff: the dashpots use it).
template <class D>
struct Frame {
  Vec<D> nx, ny, delta, arm_i, arm_j, dvx, dvy, omega_i, omega_j, root_m, lever;
};

/// ContactResult, one contact per lane.
template <class D>
struct Forces {
  Vec<D> fn, ft, moment, torque_i, torque_j, en;
  Mask<D> touching, sliding, rolling_slip;
};

/// The motion of one disc of each lane's contact.
template <class D>
struct Disc {
  Vec<D> x, y, vx, vy, omega;  // m, m/s, rad/s
};

/// What a pair's law needs of its two discs besides their motion: constant while the radii are
/// (ContactList keeps them per contact for the fast pass; the reference pass computes them).
template <class D>
struct PairConstants {
  Vec<D> r_i, r_j;  // m, the radii
  Vec<D> r_eff;     // m, r_i r_j / (r_i + r_j)
  Vec<D> root_m;    // sqrt(kg), sqrt(m_eff)
};

/// 1/(1/m_i + 1/m_j) in kg; 0 between two bodies of infinite mass (inv_mass = 0).
template <class D>
HWY_INLINE Vec<D> effective_mass(D d, Vec<D> inv_mass_i, Vec<D> inv_mass_j) {
  const Vec<D> inv_sum = hn::Add(inv_mass_i, inv_mass_j);
  return hn::IfThenElseZero(hn::Gt(inv_sum, hn::Zero(d)), hn::Div(hn::Set(d, 1.0), inv_sum));
}

template <class D>
HWY_INLINE Vec<D> effective_radius(Vec<D> r_i, Vec<D> r_j) {
  return hn::Div(hn::Mul(r_i, r_j), hn::Add(r_i, r_j));
}

template <class D>
HWY_INLINE PairConstants<D> pair_constants(D d, Vec<D> r_i, Vec<D> r_j, Vec<D> inv_mass_i, Vec<D> inv_mass_j) {
  return {r_i, r_j, effective_radius<D>(r_i, r_j), hn::Sqrt(effective_mass(d, inv_mass_i, inv_mass_j))};
}

/// The law. Updates the springs u_s (m) and theta_r (rad), reset where the contact is open.
template <LawVariant V, class D>
HWY_INLINE Forces<D> law(D d, const LawConstants<D>& k, const Frame<D>& g, Vec<D>& u_s, Vec<D>& theta_r) {
  constexpr bool friction = V != LawVariant::frictionless, rolling = V == LawVariant::full;
  const Vec<D> zero = hn::Zero(d);
  Forces<D> r;
  r.touching = hn::Gt(g.delta, zero);
  // v_n = dv.n (approach when < 0); v_t = dv.t - (omega_i a_i + omega_j a_j), t = (-n_y, n_x)
  const Vec<D> vn = hn::MulAdd(g.dvx, g.nx, hn::Mul(g.dvy, g.ny));
  const Vec<D> vt = hn::Sub(hn::MulSub(g.dvy, g.nx, hn::Mul(g.dvx, g.ny)),
                            hn::MulAdd(g.omega_i, g.arm_i, hn::Mul(g.omega_j, g.arm_j)));

  // normal
  const Vec<D> en = hn::Mul(k.kn, g.delta);
  const Vec<D> cs = hn::Mul(k.cs_unit, g.root_m);
  Vec<D> fn = hn::NegMulAdd(hn::Mul(k.cn_unit, g.root_m), vn, en);
  fn = hn::IfThenElseZero(hn::Gt(fn, zero), fn);  // no-tension joint

  // shear (stick/slip): the spring, clipped at the Coulomb limit, where the force is the limit
  Vec<D> ft = zero, us = zero;
  Mask<D> sliding = r.touching;  // without friction (mu = c = 0) the contact always slides
  if constexpr (friction) {
    us = hn::MulAdd(vt, k.dt, u_s);
    const Vec<D> limit = hn::MulAdd(k.mu, en, k.cohesion);
    const Vec<D> spring = hn::Mul(k.neg_ks, us);
    sliding = hn::Ge(hn::Abs(spring), limit);
    const Vec<D> stick = hn::NegMulAdd(cs, vt, spring);
    ft = hn::IfThenElse(sliding, hn::CopySign(limit, spring), stick);
    us = hn::IfThenElse(sliding, hn::CopySign(hn::Mul(limit, k.inv_ks), us), us);
  }

  // rolling: the same element with k_r, eta_r and the limit alpha B e_n + M_c
  Vec<D> moment = zero, tr = zero;
  Mask<D> rolling_slip = hn::FirstN(d, 0);
  if constexpr (rolling) {
    const Vec<D> wr = hn::Sub(g.omega_i, g.omega_j);
    tr = hn::MulAdd(wr, k.dt, theta_r);
    const Vec<D> limit = hn::MulAdd(hn::Mul(k.alpha, g.lever), en, k.moment_cohesion);
    const Vec<D> spring = hn::Mul(k.neg_kr, tr);
    const Mask<D> slip = hn::Ge(hn::Abs(spring), limit);
    const Vec<D> stick = hn::NegMulAdd(k.eta_r, wr, spring);
    moment = hn::IfThenElse(slip, hn::CopySign(limit, spring), stick);
    tr = hn::IfThenElse(slip, hn::CopySign(hn::Mul(limit, k.inv_kr), tr), tr);
    // alpha = M_c = 0: no rolling element (free rolling): no moment, no spring, nothing slips
    const Mask<D> element = hn::Gt(limit, zero);
    rolling_slip = hn::And(element, slip);
    moment = hn::IfThenElseZero(element, moment);
    tr = hn::IfThenElseZero(element, tr);
  }

  // an open contact carries nothing and forgets
  r.en = hn::IfThenElseZero(r.touching, en);
  r.fn = hn::IfThenElseZero(r.touching, fn);
  r.ft = hn::IfThenElseZero(r.touching, ft);
  r.moment = hn::IfThenElseZero(r.touching, moment);
  r.sliding = hn::And(r.touching, sliding);
  r.rolling_slip = hn::And(r.touching, rolling_slip);
  u_s = hn::IfThenElseZero(r.touching, us);
  theta_r = hn::IfThenElseZero(r.touching, tr);
  r.torque_i = hn::NegMulAdd(g.arm_i, r.ft, r.moment);  // -a_i T + M
  r.torque_j = hn::NegMulSub(g.arm_j, r.ft, r.moment);  // -a_j T - M
  return r;
}

/// The rolling length scale B (rolling_lever()); `kind` is the same for every contact of a pass.
/// r_eff: effective_radius(ri, rj).
template <class D>
HWY_INLINE Vec<D> lever_arm(D d, RollingLever kind, double length, Vec<D> ri, Vec<D> rj, Vec<D> r_eff, Vec<D> delta) {
  const Vec<D> two = hn::Set(d, 2.0);
  const Vec<D> overlap = hn::ZeroIfNegative(delta);
  switch (kind) {
    case RollingLever::min_radius: return hn::Min(ri, rj);
    case RollingLever::effective_radius: return r_eff;
    case RollingLever::contact_width: return hn::Mul(two, hn::Sqrt(hn::Mul(r_eff, overlap)));
    case RollingLever::contact_chord: return hn::Mul(two, hn::Sqrt(hn::Mul(hn::Mul(two, r_eff), overlap)));
    case RollingLever::fixed: return hn::Set(d, length);
    case RollingLever::mean_radius:
    default: return hn::Mul(hn::Set(d, 0.5), hn::Add(ri, rj));
  }
}

/// Where two discs' centres are, one from the other: j - i, its length and the overlap delta =
/// r_i + r_j - |j - i| (> 0: they touch). The first step of pair_frame(), which the fast pass
/// also takes alone to find the blocks of open contacts.
template <class D>
struct Reach {
  Vec<D> dx, dy, dist, delta;  // m
};
template <class D>
HWY_INLINE Reach<D> pair_reach(Vec<D> xi, Vec<D> yi, Vec<D> xj, Vec<D> yj, Vec<D> r_i, Vec<D> r_j) {
  const Vec<D> dx = hn::Sub(xj, xi), dy = hn::Sub(yj, yi);
  const Vec<D> dist = hn::Sqrt(hn::MulAdd(dx, dx, hn::Mul(dy, dy)));
  return {dx, dy, dist, hn::Sub(hn::Add(r_i, r_j), dist)};
}

/// The disc-disc front end (disc_disc_geometry()).
template <class D>
HWY_INLINE Frame<D> pair_frame(D d, const Disc<D>& i, const Disc<D>& j, const PairConstants<D>& c,
                               RollingLever kind, double length) {
  const Vec<D> half = hn::Set(d, 0.5), one = hn::Set(d, 1.0);
  Frame<D> g;
  const Reach<D> r = pair_reach<D>(i.x, i.y, j.x, j.y, c.r_i, c.r_j);
  const Vec<D> inv = hn::Div(one, r.dist);
  g.nx = hn::Mul(r.dx, inv);
  g.ny = hn::Mul(r.dy, inv);
  g.delta = r.delta;
  g.arm_i = hn::NegMulAdd(half, g.delta, c.r_i);
  g.arm_j = hn::NegMulAdd(half, g.delta, c.r_j);
  g.dvx = hn::Sub(j.vx, i.vx);
  g.dvy = hn::Sub(j.vy, i.vy);
  g.omega_i = i.omega;
  g.omega_j = j.omega;
  g.root_m = c.root_m;
  g.lever = lever_arm(d, kind, length, c.r_i, c.r_j, c.r_eff, g.delta);
  return g;
}

}  // namespace mdem::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // MDEM_CONTACT_LAW_INL_HPP_ toggle
