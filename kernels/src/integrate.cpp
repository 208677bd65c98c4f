// The leapfrog on Highway vectors (a disc per lane, the step of leapfrog-inl.hpp), dispatched at
// run time like the contact passes; the critical time step below is plain C++.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/integrate.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "mdem/integrate.hpp"
#include "src/leapfrog-inl.hpp"

HWY_BEFORE_NAMESPACE();
namespace mdem::HWY_NAMESPACE {
namespace {
namespace hn = hwy::HWY_NAMESPACE;
template <class D>
using Vec = hn::Vec<D>;

using leapfrog_detail::LaneForces;
using leapfrog_detail::Step;

/// The discs [k, k + lanes) not held: moved under the forces their arrays hold.
template <bool Damped, class D>
HWY_INLINE Vec<D> step_lanes(D d, Particles& p, std::size_t k, Vec<D> dt, Vec<D> gamma, const LeapfrogScope& s,
                             Vec<D> d2) {
  const LaneForces<D> f{hn::LoadU(d, p.fx.data() + k), hn::LoadU(d, p.fy.data() + k), hn::LoadU(d, p.torque.data() + k)};
  return leapfrog_detail::step_lanes<Damped>(d, p, k, f, dt, gamma, s, d2);
}

template <bool Damped>
double leapfrog_range(Particles& p, double dt, double gamma, std::size_t k0, std::size_t k1, const LeapfrogScope& s) {
  const hn::ScalableTag<double> d;
  const hn::CappedTag<double, 1> d1;
  const std::size_t lanes = hn::Lanes(d);
  auto d2 = hn::Zero(d);
  std::size_t k = k0;
  for (; k + lanes <= k1; k += lanes) d2 = step_lanes<Damped>(d, p, k, hn::Set(d, dt), hn::Set(d, gamma), s, d2);
  auto d2_tail = hn::Zero(d1);
  for (; k < k1; ++k) d2_tail = step_lanes<Damped>(d1, p, k, hn::Set(d1, dt), hn::Set(d1, gamma), s, d2_tail);
  return std::max(hn::GetLane(hn::MaxOfLanes(d, d2)), hn::GetLane(d2_tail));
}

}  // namespace

double LeapfrogBlock(Particles& p, double dt, double gamma, std::size_t k0, std::size_t k1, const LeapfrogScope& s) {
  return gamma > 0.0 ? leapfrog_range<true>(p, dt, gamma, k0, k1, s) : leapfrog_range<false>(p, dt, 0.0, k0, k1, s);
}

void LeapfrogDiscs(Particles& p, double dt, double gamma, const std::uint32_t* discs, std::size_t n) {
  const hn::CappedTag<double, 1> d1;
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t k = discs[q];
    const LaneForces<decltype(d1)> f{hn::LoadU(d1, p.fx.data() + k), hn::LoadU(d1, p.fy.data() + k),
                                     hn::LoadU(d1, p.torque.data() + k)};
    if (gamma > 0.0) Step<true, decltype(d1)>(d1, p, k, f, hn::Set(d1, dt), hn::Set(d1, gamma)).store(d1, p, k);
    else Step<false, decltype(d1)>(d1, p, k, f, hn::Set(d1, dt), hn::Zero(d1)).store(d1, p, k);
  }
}

}  // namespace mdem::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "mdem/threading.hpp"

namespace mdem {

HWY_EXPORT(LeapfrogBlock);
HWY_EXPORT(LeapfrogDiscs);

double leapfrog_block(Particles& p, double dt, double local_damping, std::size_t begin,
                      std::size_t end, const LeapfrogScope& scope) {
  if (begin >= end) return 0.0;
  return HWY_DYNAMIC_DISPATCH(LeapfrogBlock)(p, dt, local_damping, begin, end, scope);
}

void leapfrog_discs(Particles& p, double dt, double local_damping, std::span<const std::uint32_t> discs) {
  if (!discs.empty()) HWY_DYNAMIC_DISPATCH(LeapfrogDiscs)(p, dt, local_damping, discs.data(), discs.size());
}

void leapfrog(Particles& p, double dt, double local_damping) {
  const std::size_t n = p.size();
#pragma omp parallel if (static_cast<std::ptrdiff_t>(n) > parallel_threshold)
  {
    const Block b = thread_block(n, omp_get_thread_num(), omp_get_num_threads(), 8);
    leapfrog_block(p, dt, local_damping, b.begin, b.end, {});
  }
}

// Largest stable step of x'' + l_c x' + l_k x = 0 under the leapfrog, whose dashpot sees the
// velocity of the previous half step: h^2 l_k + 2 h l_c < 4, i.e. h < 2/(sqrt(l_k + l_c^2/4) +
// l_c/2) (= 2 (sqrt(1 + zeta^2) - zeta)/w for l_k = w^2, l_c = 2 zeta w). l_k, l_c in 1/s^2, 1/s.
double damped_step_limit(double l_k, double l_c) {
  if (!(l_k > 0.0) && !(l_c > 0.0)) return std::numeric_limits<double>::infinity();
  if (!(l_c > 0.0)) return 2.0 / std::sqrt(l_k);
  return 2.0 / (std::sqrt(l_k + 0.25 * l_c * l_c) + 0.5 * l_c);
}

DiscStepSums& DiscStepSums::add_disc_contacts(const ContactParams& c, bool rolling, int n) {
  const double z2 = 2.0 * n;
  // dashpots c = 2 zeta sqrt(m_eff k) with the partner an equal disc, m_eff = m/2: the largest
  // damping per unit mass a contact can add to a disc's row (c/m_i + c/sqrt(m_i m_j) is largest at
  // m_j = m_i; a wall, m_eff = m and no partner, adds less). A disc whose translation is
  // prescribed (m infinite) takes the mass of a disc of its inertia, 2 I/r^2, for its shear dashpot.
  const double r2 = radius * radius;
  const double m_eff = 0.5 * (std::isfinite(mass) ? mass : 2.0 * inertia / r2);
  const double cn = 2.0 * c.damping_ratio * std::sqrt(m_eff * c.kn);
  const double cs = 2.0 * c.damping_ratio * std::sqrt(m_eff * c.ks);
  if (std::isfinite(mass)) {
    k_trans += z2 * c.kn / mass;
    c_trans += z2 * cn / mass;
  }
  if (std::isfinite(inertia)) {
    k_rot += z2 * ((rolling ? c.kr : 0.0) + c.ks * r2) / inertia;
    c_rot += z2 * ((rolling ? c.eta_r : 0.0) + cs * r2) / inertia;
  }
  return *this;
}

DiscStepSums& DiscStepSums::add_wall_contacts(const ContactParams& c, bool rolling, int n) {
  const double z = n;
  const double r2 = radius * radius;
  const double m_eff = std::isfinite(mass) ? mass : 0.0;  // a prescribed disc: no dashpot (the law's)
  const double cn = 2.0 * c.damping_ratio * std::sqrt(m_eff * c.kn);
  const double cs = 2.0 * c.damping_ratio * std::sqrt(m_eff * c.ks);
  if (std::isfinite(mass)) {
    k_trans += z * c.kn / mass;
    c_trans += z * cn / mass;
  }
  if (std::isfinite(inertia)) {
    k_rot += z * ((rolling ? c.kr : 0.0) + c.ks * r2) / inertia;
    c_rot += z * ((rolling ? c.eta_r : 0.0) + cs * r2) / inertia;
  }
  return *this;
}

DiscStepSums& DiscStepSums::add_links(double k, double zeta, int n) {
  if (!std::isfinite(mass)) return *this;
  const double z2 = 2.0 * n;
  const double c = 2.0 * zeta * std::sqrt(0.5 * mass * k);
  k_trans += z2 * k / mass;
  c_trans += z2 * c / mass;
  return *this;
}

double DiscStepSums::translation_step() const {
  return std::isfinite(mass) ? damped_step_limit(k_trans, c_trans) : std::numeric_limits<double>::infinity();
}
double DiscStepSums::rotation_step() const {
  return std::isfinite(inertia) ? damped_step_limit(k_rot, c_rot) : std::numeric_limits<double>::infinity();
}
double DiscStepSums::step() const { return std::min(translation_step(), rotation_step()); }

double critical_time_step(const ContactParams& c, double m_min, double inertia_min, double r_min,
                          bool rolling, int coordination) {
  DiscStepSums s;
  s.mass = m_min;
  s.inertia = inertia_min;
  s.radius = r_min;
  return s.add_disc_contacts(c, rolling, std::max(coordination, 1)).step();
}

double critical_time_step(const ContactParams& c, const Particles& p, bool rolling, int coordination) {
  // Disc by disc: the rotational bound of a disc needs its own inertia with its own radius (the
  // smallest inertia and the smallest radius may belong to different discs, e.g. light membrane
  // discs among denser specimen discs). A disc whose translation or rotation is prescribed
  // (inverse mass or inertia 0) does not limit that part.
  const double inf = std::numeric_limits<double>::infinity();
  double dt = inf;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double m = p.inv_mass[k] > 0 ? 1.0 / p.inv_mass[k] : inf;
    const double i = p.inv_inertia[k] > 0 ? 1.0 / p.inv_inertia[k] : inf;
    dt = std::min(dt, critical_time_step(c, m, i, p.radius[k], rolling, coordination));
  }
  return dt;
}

}  // namespace mdem
#endif  // HWY_ONCE
