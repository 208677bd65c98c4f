// Time integration: the central-difference (leapfrog) scheme of Cundall & Strack.
//   v^{n+1/2} = v^{n-1/2} + dt F^n / m,   x^{n+1} = x^n + dt v^{n+1/2}   (and likewise omega, theta)
#pragma once

#include <cstdint>
#include <span>

#include "mdem/contact_law.hpp"
#include "mdem/particles.hpp"

namespace mdem {

/// Advances velocities and positions by dt (s). local_damping (-, 0 = off) is Cundall's
/// non-viscous damping F_k -= gamma |F_k| sign(v_k), meant for specimen preparation only.
void leapfrog(Particles& p, double dt, double local_damping);

/// The discs' positions at the last neighbour-list build, for the displacement check folded into
/// the leapfrog (m, array order), and the discs it leaves alone (hold[k] != 0). Without them,
/// `speed` asks for the discs' largest squared speed instead, from which System bounds how far
/// they moved without reading where they were (16 bytes a disc less to stream).
struct LeapfrogScope {
  const std::uint8_t* hold = nullptr;  // nullptr: none held
  const double* x_ref = nullptr;       // nullptr: no displacement wanted
  const double* y_ref = nullptr;
  bool speed = false;                  // without x_ref: the largest vx^2 + vy^2 (m^2/s^2) wanted
};
/// leapfrog() of the discs [begin, end) not held, on the calling thread; returns the largest
/// squared distance (m^2) of one of them from (x_ref, y_ref) after the step, or with `speed`
/// (and no x_ref) the largest squared speed of one of them after it (m^2/s^2); else 0.
double leapfrog_block(Particles& p, double dt, double local_damping, std::size_t begin,
                      std::size_t end, const LeapfrogScope& scope);
/// leapfrog() of the discs listed (array indices), on the calling thread; the same bits.
void leapfrog_discs(Particles& p, double dt, double local_damping, std::span<const std::uint32_t> discs);

/// Critical time step (s) of the explicit scheme, dashpots included. Each block (translation:
/// mass m, stiffness k_n, dashpot c_n; rotation: inertia I, stiffness k_r + k_s r^2, dashpot
/// eta_r + c_s r^2) of a disc with `coordination` (Z) contacts is bounded by Gershgorin's theorem,
/// l_k = 2 Z k/m and l_c = 2 Z c/m (c = 2 zeta sqrt(m_eff k), m_eff = m/2), and the leapfrog, whose
/// dashpots see the velocity of the previous half step, is stable while dt^2 l_k + 2 dt l_c < 4:
///   dt_crit = min over the blocks of 2 / (sqrt(l_k + l_c^2/4) + l_c/2).
/// Without dashpots this is 2 min( sqrt(m/(2 Z k_n)), sqrt(I/(2 Z (k_r + k_s r^2))) ). The rolling
/// spring and dashpot count only when rolling is on. (The rolling dashpot matters: with Table 1's
/// eta_r = 1e-2 N m s/rad a pair of 4 mm discs has a rolling damping ratio of 0.26, and the bound
/// without it let a pair's rolling oscillation diverge at 0.9 of it.)
double critical_time_step(const ContactParams& c, double m_min, double inertia_min, double r_min,
                          bool rolling, int coordination = 4);

/// Largest stable leapfrog step (s) of x'' + l_c x' + l_k x = 0, whose dashpot sees the velocity
/// of the previous half step: 2 / (sqrt(l_k + l_c^2/4) + l_c/2); l_k in 1/s^2, l_c in 1/s
/// (infinite when both are 0).
double damped_step_limit(double l_k, double l_c);

/// One disc's share of the stability bound, for a disc with a mix of neighbours: the Gershgorin row
/// sums (per unit mass or inertia) that its contacts and links add to its translation and rotation
/// blocks, and the critical step they allow (the bound of critical_time_step, which is one disc
/// with `coordination` contacts with discs like itself).
struct DiscStepSums {
  double mass = 0.0;      // kg (infinite: prescribed translation)
  double inertia = 0.0;   // kg m^2 (infinite: prescribed rotation)
  double radius = 0.0;    // m
  double k_trans = 0.0;   // 1/s^2, translation: stiffness per unit mass
  double c_trans = 0.0;   // 1/s, translation: damping per unit mass
  double k_rot = 0.0;     // 1/s^2, rotation: stiffness per unit inertia
  double c_rot = 0.0;     // 1/s, rotation: damping per unit inertia

  /// n contacts of law c with discs like this one: each adds k to the diagonal and k to the
  /// partner's column (2 k/m), its dashpots with m_eff = m/2. The shear spring and dashpot always
  /// count, the rolling ones when `rolling`.
  DiscStepSums& add_disc_contacts(const ContactParams& c, bool rolling, int n);
  /// n contacts of law c with rigid walls (which neither move nor turn): the diagonal only (k/m),
  /// the dashpots with m_eff = m (disc_wall_geometry).
  DiscStepSums& add_wall_contacts(const ContactParams& c, bool rolling, int n);
  /// n links of stiffness k (N/m) and dashpot ratio zeta to discs like this one (a membrane chain:
  /// 2 k/m each, the dashpot with m_eff = m/2 as MembraneChain's).
  DiscStepSums& add_links(double k, double zeta, int n);

  [[nodiscard]] double translation_step() const;  // s
  [[nodiscard]] double rotation_step() const;     // s
  [[nodiscard]] double step() const;              // s, the smaller
};

/// The same for a set of discs: the smallest of the discs' own bounds (each disc with its mass,
/// inertia and radius; prescribed parts, inverse mass or inertia 0, do not count).
double critical_time_step(const ContactParams& c, const Particles& p, bool rolling,
                          int coordination = 4);

}  // namespace mdem
