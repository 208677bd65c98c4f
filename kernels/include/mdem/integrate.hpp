// Time integration: the central-difference (leapfrog) scheme of Cundall & Strack.
//   v^{n+1/2} = v^{n-1/2} + dt F^n / m,   x^{n+1} = x^n + dt v^{n+1/2}   (and likewise omega, theta)
#pragma once

#include "mdem/contact_law.hpp"
#include "mdem/particles.hpp"

namespace mdem {

/// Advances velocities and positions by dt (s). local_damping (-, 0 = off) is Cundall's
/// non-viscous damping F_k -= gamma |F_k| sign(v_k), meant for specimen preparation only.
void leapfrog(Particles& p, double dt, double local_damping);

/// Critical time step (s) of the explicit scheme: 2/omega_max with omega_max bounded by
/// Gershgorin's theorem for a disc with `coordination` contacts, each adding k_n to the
/// translational and (k_r + k_s r^2) to the rotational stiffness:
///   dt_crit = 2 min( sqrt(m_min / (2 Z k_n)), sqrt(I_min / (2 Z (k_r + k_s r_min^2))) ).
/// The rolling spring counts only when rolling is on.
double critical_time_step(const ContactParams& c, double m_min, double inertia_min, double r_min,
                          bool rolling, int coordination = 4);

/// The same for a set of discs: the smallest of the discs' own bounds (each disc with its mass,
/// inertia and radius; prescribed parts, inverse mass or inertia 0, do not count).
double critical_time_step(const ContactParams& c, const Particles& p, bool rolling,
                          int coordination = 4);

}  // namespace mdem
