// The MDEM contact law (Iwashita & Oda 1998): Cundall's spring-dashpot-slider contact plus a
// rolling spring, dashpot and slider. One stateless function serves disc-disc, disc-wall and
// disc-membrane contacts and the tests; the geometry front ends below turn positions into the
// contact frame it takes. The law itself is written once, on SIMD vectors, in
// kernels/src/contact_law-inl.hpp: the contact passes run it a vector of contacts at a time, the
// functions below one contact at a time, with the same bits.
//
// Conventions (spec section 2):
//   n  unit normal from body i to body j;  t = (-n_y, n_x)
//   delta = r_i + r_j - |x_j - x_i| > 0 while touching
//   v_t = (v_j - v_i).t - (omega_i a_i + omega_j a_j), arms a = r - delta/2
//   N  normal force on j along n (>= 0: no-tension joint)
//   T  shear force on j along t;  -N n - T t acts on i
//   M  rolling moment on i (-M on j)
//   torque_i = -a_i T + M,  torque_j = -a_j T - M
#pragma once

#include <cmath>
#include <cstdint>

namespace mdem {

/// The contact's rolling length scale B in the rolling slider |M| <= alpha B e_n + M_c.
enum class RollingLever : std::uint8_t {
  mean_radius,       // (r_i + r_j)/2 (the classic rolling-friction coefficient)
  min_radius,        // min(r_i, r_j)
  contact_width,     // 2 sqrt(R* delta): the Hertz-like width, R* = r_i r_j/(r_i + r_j)
  effective_radius,  // R* (half of mean_radius for equal discs)
  contact_chord,     // 2 sqrt(2 R* delta): the chord of the two overlapping circles (to O(delta))
  fixed,             // ContactParams::rolling_length, the same for every contact (eta = alpha B
                     // a constant, like mu)
};

/// No defaults here: a law takes its values from the scene (mdem/biaxial/laws.hpp: specimen_law,
/// from the parameter table mdem/scene_table.hpp), tests and benchmarks from table1_law(alpha).
/// Value-initialised, every element is off.
struct ContactParams {
  double kn = 0.0;                 // N/m, normal spring stiffness
  double ks = 0.0;                 // N/m, shear spring stiffness
  double kr = 0.0;                 // N m/rad, rolling spring stiffness
  double damping_ratio = 0.0;      // -, normal and shear dashpots as a fraction of critical
  double eta_r = 0.0;              // N m s/rad, rolling dashpot
  double mu = 0.0;                 // -, Coulomb friction coefficient
  double cohesion = 0.0;           // N, shear cohesion c
  double alpha = 0.0;              // -, rolling-resistance coefficient (0: free rolling)
  double moment_cohesion = 0.0;    // N m, rolling cohesive moment M_c
  RollingLever lever = RollingLever::mean_radius;  // the first enumerator (the scene sets it)
  double rolling_length = 0.0;     // m, B of every contact when lever = fixed
};

/// Whether the parameters give the contact a rolling element (alpha > 0 or M_c > 0).
constexpr bool has_rolling(const ContactParams& p) { return p.alpha > 0.0 || p.moment_cohesion > 0.0; }
/// Whether they give it a shear element (mu != 0 or c != 0).
constexpr bool has_friction(const ContactParams& p) { return p.mu != 0.0 || p.cohesion != 0.0; }

/// What a contact law instance computes: a compile-time specialisation chosen once per force pass
/// and contact class (variant_for), never a branch per pair. Each one that the scenes use and that
/// saves more than a tenth of the force pass (bench/bench_contact_law.cpp, BM_pair_forces_variant):
enum class LawVariant : std::uint8_t {
  full,          // every element: normal, shear and rolling (any parameters)
  no_rolling,    // alpha = M_c = 0: no rolling element (the alpha = 0 test, consolidation)
  frictionless,  // alpha = M_c = 0 and mu = c = 0: nor a shear element (compaction, membranes)
};

/// The cheapest variant that reproduces the full law for these parameters: the same bits, except
/// that without friction the shear force and spring are +0 where the full law gives a signed zero
/// (its slider caps them at +-0). Dashpots and cohesion have no variant: zero coefficients give
/// the same numbers, and leaving them out saved a tenth of the pass at most, for scenes none runs.
constexpr LawVariant variant_for(const ContactParams& p) {
  if (has_rolling(p)) return LawVariant::full;
  return has_friction(p) ? LawVariant::no_rolling : LawVariant::frictionless;
}

/// Per-contact history: the incremental shear and rolling springs. Zero for a new contact.
struct ContactHistory {
  double u_s = 0.0;      // m, accumulated tangential displacement of the shear spring
  double theta_r = 0.0;  // rad, accumulated relative rolling rotation of the rolling spring
};

/// One contact in its own frame, as the law needs it.
struct ContactGeometry {
  double nx = 0, ny = 0;            // -, unit normal from i to j
  double delta = 0;                 // m, overlap (> 0 while touching)
  double arm_i = 0, arm_j = 0;      // m, lever arms from the centres to the contact point
  double dvx = 0, dvy = 0;          // m/s, v_j - v_i at the centres
  double omega_i = 0, omega_j = 0;  // rad/s
  double m_eff = 0;                 // kg, 1/(1/m_i + 1/m_j); m_i against a wall
  double lever = 0;                 // m, the rolling length scale B
};

struct ContactResult {
  double fn = 0;        // N, normal force on j along n (>= 0)
  double ft = 0;        // N, shear force on j along t
  double moment = 0;    // N m, rolling moment on i (-moment on j)
  double torque_i = 0;  // N m, total torque on i
  double torque_j = 0;  // N m, total torque on j
  double en = 0;        // N, spring part of the normal force, k_n delta
  bool touching = false;
  bool sliding = false;       // shear spring at the Coulomb limit
  bool rolling_slip = false;  // rolling spring at its limit
};

/// The MDEM law for one contact (variant V). Updates the history (reset when the contact is open)
/// and returns forces and moments. dt in s. This is the one-lane instantiation of the law that the
/// contact-wise passes run over the contact arrays (kernels/src/contact_law-inl.hpp), on the SIMD
/// target the CPU supports; definitions in kernels/src/contact_law.cpp.
template <LawVariant V = LawVariant::full>
ContactResult contact_law(const ContactParams& p, const ContactGeometry& g, ContactHistory& h, double dt);
template <>
ContactResult contact_law<LawVariant::full>(const ContactParams&, const ContactGeometry&, ContactHistory&, double);
template <>
ContactResult contact_law<LawVariant::no_rolling>(const ContactParams&, const ContactGeometry&, ContactHistory&,
                                                  double);
template <>
ContactResult contact_law<LawVariant::frictionless>(const ContactParams&, const ContactGeometry&, ContactHistory&,
                                                    double);

/// contact_law<v>() for n contacts of one law: g[q] and h[q] in, h[q] updated, r[q] out; the same
/// bits, with the law's constants set up once for all of them instead of once a contact.
void contact_laws(const ContactParams& p, LawVariant v, std::size_t n, const ContactGeometry* g, ContactHistory* h,
                  ContactResult* r, double dt);

/// Elastic energy stored in a contact (J per m of thickness), for F = -dE/dx checks.
inline double contact_elastic_energy(const ContactParams& p, double delta, const ContactHistory& h) {
  const double d = delta > 0.0 ? delta : 0.0;
  return 0.5 * p.kn * d * d + 0.5 * p.ks * h.u_s * h.u_s + 0.5 * p.kr * h.theta_r * h.theta_r;
}

/// The length scale B for a pair of radii and an overlap, in m (`length`: the fixed lever's).
double rolling_lever(RollingLever lever, double r_i, double r_j, double delta, double length = 0.0);

/// Disc-disc front end: positions, velocities, radii and inverse masses (1/kg; 0 for a body of
/// infinite mass, i.e. prescribed motion) of i and j (SI units) to the contact frame. The effective
/// mass is 1/(1/m_i + 1/m_j): a body of infinite mass acts like a wall (the effective mass is the
/// other body's), and between two such bodies it is 0 (no dashpot).
ContactGeometry disc_disc_geometry(double xi, double yi, double vxi, double vyi, double wi, double ri,
                                   double inv_mi, double xj, double yj, double vxj, double vyj,
                                   double wj, double rj, double inv_mj, RollingLever lever,
                                   double rolling_length = 0.0);

/// A rigid straight wall: the line through (px, py) with unit normal (nx, ny) pointing into the
/// region the discs occupy, moving with velocity (vx, vy). Walls do not rotate.
struct Wall {
  double px = 0, py = 0;  // m, a point on the wall line
  double nx = 0, ny = 1;  // -, unit normal into the domain
  double vx = 0, vy = 0;  // m/s
  [[nodiscard]] double gap(double x, double y, double r) const {  // m, > 0 when apart
    return (x - px) * nx + (y - py) * ny - r;
  }
};

/// Disc-wall front end: the disc is body i, the wall body j (infinite mass, no rotation, B = r_i).
inline ContactGeometry disc_wall_geometry(const Wall& w, double x, double y, double vx, double vy,
                                          double omega, double r, double m) {
  ContactGeometry g;
  const double d = (x - w.px) * w.nx + (y - w.py) * w.ny;
  g.nx = -w.nx;
  g.ny = -w.ny;
  g.delta = r - d;
  g.arm_i = r - 0.5 * g.delta;
  g.arm_j = 0.0;
  g.dvx = w.vx - vx;
  g.dvy = w.vy - vy;
  g.omega_i = omega;
  g.omega_j = 0.0;
  g.m_eff = std::isinf(m) ? 0.0 : m;  // a prescribed disc against a wall: no dashpot
  g.lever = r;
  return g;
}

/// Calls f.template operator()<V>() with the compile-time variant equal to v.
template <class F>
decltype(auto) dispatch_variant(LawVariant v, F&& f) {
  switch (v) {
    case LawVariant::no_rolling: return f.template operator()<LawVariant::no_rolling>();
    case LawVariant::frictionless: return f.template operator()<LawVariant::frictionless>();
    case LawVariant::full:
    default: return f.template operator()<LawVariant::full>();
  }
}

}  // namespace mdem
