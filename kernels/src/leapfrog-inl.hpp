// One leapfrog step of a vector of discs (a disc per lane), written once for the two passes that
// move discs: the leapfrog over the discs' arrays (integrate.cpp), which loads each disc's forces,
// and the disc pass of System::step() (contacts.cpp), which takes them from its gather's
// registers, so that a cycle's forces never travel through memory (the same bits either way).
//
// A per-target header like contact_law-inl.hpp: included once per SIMD target through
// hwy/foreach_target.h. Only correctly rounded operations, no fused multiply-add.
#if defined(MDEM_LEAPFROG_INL_HPP_) == defined(HWY_TARGET_TOGGLE)
#ifdef MDEM_LEAPFROG_INL_HPP_
#undef MDEM_LEAPFROG_INL_HPP_
#else
#define MDEM_LEAPFROG_INL_HPP_
#endif

#include <hwy/highway.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "mdem/integrate.hpp"
#include "mdem/particles.hpp"

HWY_BEFORE_NAMESPACE();
namespace mdem::HWY_NAMESPACE {
namespace leapfrog_detail {
namespace hn = hwy::HWY_NAMESPACE;

/// -1, 0, +1 as v < 0, v = 0 (or NaN), v > 0.
template <class D>
HWY_INLINE hn::Vec<D> sign_of(D d, hn::Vec<D> v) {
  const hn::Vec<D> zero = hn::Zero(d);
  return hn::IfThenElse(hn::Gt(v, zero), hn::Set(d, 1.0), hn::IfThenElse(hn::Lt(v, zero), hn::Set(d, -1.0), zero));
}

/// The lanes of the discs [k, k + lanes) that exist (below n) and are not held (hold[k] == 0;
/// hold nullptr: none is). The flags of a vector that runs past n are read from a copy, not past
/// the end of the array.
template <class D>
HWY_INLINE hn::Mask<D> free_lanes(D d, const std::uint8_t* hold, std::size_t k, std::size_t n) {
  const std::size_t lanes = hn::Lanes(d);
  // the FirstN keeps a one-lane vector's mask to its lane (its register's other lanes compare
  // equal too, and a blended store would write them)
  const hn::Mask<D> in = hn::FirstN(d, std::min(lanes, n - k));
  if (!hold) return in;
  const hn::Rebind<std::uint8_t, D> du8;
  const hn::Rebind<std::uint32_t, D> du32;
  const hn::Rebind<std::uint64_t, D> du64;
  std::uint8_t tail[hn::MaxLanes(D())] = {};
  const std::uint8_t* flags = hold + k;
  if (k + lanes > n) {
    std::memcpy(tail, hold + k, n - k);
    flags = tail;
  }
  const auto held = hn::PromoteTo(du64, hn::PromoteTo(du32, hn::LoadU(du8, flags)));
  return hn::And(in, hn::RebindMask(d, hn::Eq(held, hn::Zero(du64))));
}

/// The forces and torques on the discs [k, k + lanes) (N, N m).
template <class D>
struct LaneForces {
  hn::Vec<D> fx, fy, torque;
};

/// The state of the discs [k, k + lanes), advanced by one step under forces f:
///   v += dt F/m (F less gamma |F| sign(v) when damped), x += dt v; omega and theta alike.
template <bool Damped, class D>
struct Step {
  hn::Vec<D> x, y, vx, vy, w, th;
  HWY_INLINE Step(D d, const Particles& p, std::size_t k, LaneForces<D> f, hn::Vec<D> dt, hn::Vec<D> gamma)
      : x(hn::LoadU(d, p.x.data() + k)), y(hn::LoadU(d, p.y.data() + k)), vx(hn::LoadU(d, p.vx.data() + k)),
        vy(hn::LoadU(d, p.vy.data() + k)), w(hn::LoadU(d, p.omega.data() + k)), th(hn::LoadU(d, p.theta.data() + k)) {
    hn::Vec<D> ax = f.fx, ay = f.fy, at = f.torque;
    if constexpr (Damped) {
      ax = hn::Sub(ax, hn::Mul(hn::Mul(gamma, hn::Abs(ax)), sign_of(d, vx)));
      ay = hn::Sub(ay, hn::Mul(hn::Mul(gamma, hn::Abs(ay)), sign_of(d, vy)));
      at = hn::Sub(at, hn::Mul(hn::Mul(gamma, hn::Abs(at)), sign_of(d, w)));
    }
    const hn::Vec<D> im = hn::LoadU(d, p.inv_mass.data() + k), ii = hn::LoadU(d, p.inv_inertia.data() + k);
    vx = hn::Add(vx, hn::Mul(hn::Mul(dt, ax), im));
    vy = hn::Add(vy, hn::Mul(hn::Mul(dt, ay), im));
    w = hn::Add(w, hn::Mul(hn::Mul(dt, at), ii));
    x = hn::Add(x, hn::Mul(dt, vx));
    y = hn::Add(y, hn::Mul(dt, vy));
    th = hn::Add(th, hn::Mul(dt, w));
  }
  HWY_INLINE void store(D d, Particles& p, std::size_t k) const {
    hn::StoreU(x, d, p.x.data() + k);
    hn::StoreU(y, d, p.y.data() + k);
    hn::StoreU(vx, d, p.vx.data() + k);
    hn::StoreU(vy, d, p.vy.data() + k);
    hn::StoreU(w, d, p.omega.data() + k);
    hn::StoreU(th, d, p.theta.data() + k);
  }
  HWY_INLINE void store(D d, Particles& p, std::size_t k, hn::Mask<D> m) const {
    hn::BlendedStore(x, m, d, p.x.data() + k);
    hn::BlendedStore(y, m, d, p.y.data() + k);
    hn::BlendedStore(vx, m, d, p.vx.data() + k);
    hn::BlendedStore(vy, m, d, p.vy.data() + k);
    hn::BlendedStore(w, m, d, p.omega.data() + k);
    hn::BlendedStore(th, m, d, p.theta.data() + k);
  }
};

/// The discs [k, k + lanes) not held, moved under forces f; returns the running maximum d2 of
/// their squared distance from (x_ref, y_ref), or of their squared speed (scope.speed).
template <bool Damped, class D>
HWY_INLINE hn::Vec<D> step_lanes(D d, Particles& p, std::size_t k, LaneForces<D> f, hn::Vec<D> dt, hn::Vec<D> gamma,
                                 const LeapfrogScope& s, hn::Vec<D> d2) {
  const Step<Damped, D> st(d, p, k, f, dt, gamma);
  const hn::Mask<D> move = free_lanes(d, s.hold, k, k + hn::Lanes(d));
  if (s.hold) st.store(d, p, k, move);
  else st.store(d, p, k);
  if (s.x_ref) {
    const hn::Vec<D> dx = hn::Sub(st.x, hn::LoadU(d, s.x_ref + k)), dy = hn::Sub(st.y, hn::LoadU(d, s.y_ref + k));
    d2 = hn::Max(d2, hn::IfThenElseZero(move, hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy))));
  } else if (s.speed) {
    d2 = hn::Max(d2, hn::IfThenElseZero(move, hn::Add(hn::Mul(st.vx, st.vx), hn::Mul(st.vy, st.vy))));
  }
  return d2;
}

}  // namespace leapfrog_detail
}  // namespace mdem::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // MDEM_LEAPFROG_INL_HPP_ toggle
