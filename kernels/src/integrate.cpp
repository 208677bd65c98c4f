#include "mdem/integrate.hpp"

#include "mdem/threading.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

namespace mdem {

namespace {
// One disc's step, written once for the loops below (inlined, so the range loop vectorises).
template <bool Damped>
inline void advance(double& x, double& y, double& vx, double& vy, double& w, double& th, double fx,
                    double fy, double tq, double im, double ii, double dt, double gamma) {
  double ax = fx, ay = fy, at = tq;
  if constexpr (Damped) {
    ax -= gamma * std::abs(ax) * (vx > 0 ? 1.0 : (vx < 0 ? -1.0 : 0.0));
    ay -= gamma * std::abs(ay) * (vy > 0 ? 1.0 : (vy < 0 ? -1.0 : 0.0));
    at -= gamma * std::abs(at) * (w > 0 ? 1.0 : (w < 0 ? -1.0 : 0.0));
  }
  vx += dt * ax * im;
  vy += dt * ay * im;
  w += dt * at * ii;
  x += dt * vx;
  y += dt * vy;
  th += dt * w;
}

template <bool Damped, bool Held, bool Moved>
double leapfrog_impl(Particles& p, double dt, double gamma, std::ptrdiff_t k0, std::ptrdiff_t k1,
                     const LeapfrogScope& scope) {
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
  const std::uint8_t* __restrict hold = scope.hold;
  const double* __restrict xr = scope.x_ref;
  const double* __restrict yr = scope.y_ref;
  double d2 = 0.0;
#pragma omp simd reduction(max : d2)
  for (std::ptrdiff_t k = k0; k < k1; ++k) {
    double xk = x[k], yk = y[k], vxk = vx[k], vyk = vy[k], wk = w[k], thk = th[k];
    advance<Damped>(xk, yk, vxk, vyk, wk, thk, fx[k], fy[k], tq[k], im[k], ii[k], dt, gamma);
    bool move = true;
    if constexpr (Held) move = hold[k] == 0;
    if (move) {
      x[k] = xk;
      y[k] = yk;
      vx[k] = vxk;
      vy[k] = vyk;
      w[k] = wk;
      th[k] = thk;
    }
    if constexpr (Moved) {
      const double dx = xk - xr[k], dy = yk - yr[k];
      d2 = std::max(d2, move ? dx * dx + dy * dy : 0.0);
    }
  }
  return d2;
}

template <bool Damped>
double leapfrog_dispatch(Particles& p, double dt, double gamma, std::ptrdiff_t k0, std::ptrdiff_t k1,
                         const LeapfrogScope& s) {
  if (s.hold) {
    return s.x_ref ? leapfrog_impl<Damped, true, true>(p, dt, gamma, k0, k1, s)
                   : leapfrog_impl<Damped, true, false>(p, dt, gamma, k0, k1, s);
  }
  return s.x_ref ? leapfrog_impl<Damped, false, true>(p, dt, gamma, k0, k1, s)
                 : leapfrog_impl<Damped, false, false>(p, dt, gamma, k0, k1, s);
}
}  // namespace

double leapfrog_block(Particles& p, double dt, double local_damping, std::size_t begin,
                      std::size_t end, const LeapfrogScope& scope) {
  const auto k0 = static_cast<std::ptrdiff_t>(begin), k1 = static_cast<std::ptrdiff_t>(end);
  if (local_damping > 0.0) return leapfrog_dispatch<true>(p, dt, local_damping, k0, k1, scope);
  return leapfrog_dispatch<false>(p, dt, 0.0, k0, k1, scope);
}

void leapfrog_discs(Particles& p, double dt, double local_damping, std::span<const std::uint32_t> discs) {
  for (const std::uint32_t k : discs) {
    if (local_damping > 0.0)
      advance<true>(p.x[k], p.y[k], p.vx[k], p.vy[k], p.omega[k], p.theta[k], p.fx[k], p.fy[k],
                    p.torque[k], p.inv_mass[k], p.inv_inertia[k], dt, local_damping);
    else
      advance<false>(p.x[k], p.y[k], p.vx[k], p.vy[k], p.omega[k], p.theta[k], p.fx[k], p.fy[k],
                     p.torque[k], p.inv_mass[k], p.inv_inertia[k], dt, 0.0);
  }
}

void leapfrog(Particles& p, double dt, double local_damping) {
  const std::size_t n = p.size();
#pragma omp parallel if (static_cast<std::ptrdiff_t>(n) > parallel_threshold)
  {
    const Block b = thread_block(n, omp_get_thread_num(), omp_get_num_threads(), 8);
    leapfrog_block(p, dt, local_damping, b.begin, b.end, {});
  }
}

namespace {
// Largest stable step of x'' + l_c x' + l_k x = 0 under the leapfrog, whose dashpot sees the
// velocity of the previous half step: h^2 l_k + 2 h l_c < 4, i.e. h < 2/(sqrt(l_k + l_c^2/4) +
// l_c/2) (= 2 (sqrt(1 + zeta^2) - zeta)/w for l_k = w^2, l_c = 2 zeta w). l_k, l_c in 1/s^2, 1/s.
double damped_step_limit(double l_k, double l_c) {
  if (!(l_k > 0.0) && !(l_c > 0.0)) return std::numeric_limits<double>::infinity();
  if (!(l_c > 0.0)) return 2.0 / std::sqrt(l_k);
  return 2.0 / (std::sqrt(l_k + 0.25 * l_c * l_c) + 0.5 * l_c);
}
}  // namespace

double critical_time_step(const ContactParams& c, double m_min, double inertia_min, double r_min,
                          bool rolling, int coordination) {
  const double z2 = 2.0 * std::max(coordination, 1);
  const double inf = std::numeric_limits<double>::infinity();
  // dashpots c = 2 zeta sqrt(m_eff k) with the partner an equal disc, m_eff = m/2: the largest
  // damping per unit mass a contact can add to a disc's row (c/m_i + c/sqrt(m_i m_j) is largest at
  // m_j = m_i; a wall, m_eff = m and no partner, adds less). A disc whose translation is
  // prescribed (m infinite) takes the mass of a disc of its inertia, 2 I/r^2, for its shear dashpot.
  const double r2 = r_min * r_min;
  const double m_eff = 0.5 * (std::isfinite(m_min) ? m_min : 2.0 * inertia_min / r2);
  const double cn = 2.0 * c.damping_ratio * std::sqrt(m_eff * c.kn);
  const double cs = 2.0 * c.damping_ratio * std::sqrt(m_eff * c.ks);
  const double t_trans =
      std::isfinite(m_min) ? damped_step_limit(z2 * c.kn / m_min, z2 * cn / m_min) : inf;
  const double k_rot = (rolling ? c.kr : 0.0) + c.ks * r2;
  const double c_rot = (rolling ? c.eta_r : 0.0) + cs * r2;
  const double t_rot = std::isfinite(inertia_min)
                           ? damped_step_limit(z2 * k_rot / inertia_min, z2 * c_rot / inertia_min)
                           : inf;
  return std::min(t_trans, t_rot);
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
