#include "mdem/integrate.hpp"

#include "mdem/threading.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mdem {

namespace {
template <bool Damped>
void leapfrog_impl(Particles& p, double dt, double gamma) {
  const auto n = static_cast<std::ptrdiff_t>(p.size());
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict w = p.omega.data();
  double* __restrict th = p.theta.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict tq = p.torque.data();
  const double* __restrict im = p.inv_mass.data();
  const double* __restrict ii = p.inv_inertia.data();
#pragma omp parallel for simd schedule(static) if (n > parallel_threshold)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    double ax = fx[k], ay = fy[k], at = tq[k];
    if constexpr (Damped) {
      ax -= gamma * std::abs(ax) * (vx[k] > 0 ? 1.0 : (vx[k] < 0 ? -1.0 : 0.0));
      ay -= gamma * std::abs(ay) * (vy[k] > 0 ? 1.0 : (vy[k] < 0 ? -1.0 : 0.0));
      at -= gamma * std::abs(at) * (w[k] > 0 ? 1.0 : (w[k] < 0 ? -1.0 : 0.0));
    }
    vx[k] += dt * ax * im[k];
    vy[k] += dt * ay * im[k];
    w[k] += dt * at * ii[k];
    x[k] += dt * vx[k];
    y[k] += dt * vy[k];
    th[k] += dt * w[k];
  }
}
}  // namespace

void leapfrog(Particles& p, double dt, double local_damping) {
  if (local_damping > 0.0) leapfrog_impl<true>(p, dt, local_damping);
  else leapfrog_impl<false>(p, dt, 0.0);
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
