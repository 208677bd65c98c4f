// The MDEM contact law (Iwashita & Oda 1998): Cundall's spring-dashpot-slider contact plus a
// rolling spring, dashpot and slider. One stateless function serves disc-disc, disc-wall and
// disc-membrane contacts and the tests; the geometry front ends below turn positions into the
// contact frame it takes.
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

struct ContactParams {
  double kn = 1.0e8;               // N/m, normal spring stiffness
  double ks = 1.0e7;               // N/m, shear spring stiffness
  double kr = 7.0e2;               // N m/rad, rolling spring stiffness
  double damping_ratio = 0.05;     // -, normal and shear dashpots as a fraction of critical
  double eta_r = 1.0e-2;           // N m s/rad, rolling dashpot
  double mu = 0.49;                // -, Coulomb friction coefficient
  double cohesion = 0.0;           // N, shear cohesion c
  double alpha = 0.0;              // -, rolling-resistance coefficient (0: free rolling)
  double moment_cohesion = 0.0;    // N m, rolling cohesive moment M_c
  RollingLever lever = RollingLever::mean_radius;
  double rolling_length = 0.0;     // m, B of every contact when lever = fixed
};

/// What a contact law instance computes. Chosen once per run (or per contact class) from the
/// parameters; the kernel is a compile-time specialisation, never a branch per pair.
struct LawVariant {
  bool rolling = true;   // rolling spring/dashpot/slider (alpha > 0 or M_c > 0)
  bool cohesion = true;  // c and M_c terms
  bool damping = true;   // normal, shear and rolling dashpots
  bool friction = true;  // shear spring/dashpot/slider (mu > 0 or c > 0)
  friend constexpr bool operator==(const LawVariant&, const LawVariant&) = default;
};

/// The cheapest variant that reproduces the full law for these parameters: the same bits, except
/// that without friction (mu = c = 0) the shear force and spring are +0 where the full law gives a
/// signed zero (its slider caps them at +-0).
constexpr LawVariant variant_for(const ContactParams& p) {
  return LawVariant{.rolling = p.alpha > 0.0 || p.moment_cohesion > 0.0,
                    .cohesion = p.cohesion != 0.0 || p.moment_cohesion != 0.0,
                    .damping = p.damping_ratio > 0.0 || p.eta_r > 0.0,
                    .friction = p.mu != 0.0 || p.cohesion != 0.0};
}

/// a - b c, rounded once where the target has FMA, twice elsewhere. g++ contracts a*b+c into an FMA
/// where it sees fit (-ffp-contract=fast is its default for C++, -std=c++20 included), and did so
/// for the normal dashpot in every variant but one: written out, every variant and both kernels
/// round it alike.
inline double minus_product(double a, double b, double c) {
#if defined(__FMA__)
  return std::fma(-b, c, a);
#else
  return a - b * c;
#endif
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
  double m_eff = 0;                 // kg, m_i m_j/(m_i + m_j); m_i against a wall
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

/// The MDEM law for one contact. Updates the history (reset when the contact is open) and
/// returns forces and moments. dt in s.
template <LawVariant V = LawVariant{}>
inline ContactResult contact_law(const ContactParams& p, const ContactGeometry& g, ContactHistory& h,
                                 double dt) {
  ContactResult r;
  if (!(g.delta > 0.0)) {  // no-tension joint: an open contact carries nothing and forgets
    h = ContactHistory{};
    return r;
  }
  r.touching = true;
  const double tx = -g.ny, ty = g.nx;
  const double vn = g.dvx * g.nx + g.dvy * g.ny;  // approach when < 0; d(delta)/dt = -vn
  const double vt = g.dvx * tx + g.dvy * ty - (g.omega_i * g.arm_i + g.omega_j * g.arm_j);

  // normal
  r.en = p.kn * g.delta;
  double fn = r.en;
  double cn = 0.0, cs = 0.0;
  if constexpr (V.damping) {
    const double crit = 2.0 * p.damping_ratio * std::sqrt(g.m_eff);
    cn = crit * std::sqrt(p.kn);
    cs = crit * std::sqrt(p.ks);
    fn = minus_product(fn, cn, vn);
  }
  r.fn = fn > 0.0 ? fn : 0.0;

  // shear (stick/slip)
  if constexpr (V.friction) {
    h.u_s += vt * dt;
    double shear_limit = p.mu * r.en;
    if constexpr (V.cohesion) shear_limit += p.cohesion;
    double ft = -p.ks * h.u_s;
    r.sliding = std::abs(ft) >= shear_limit;
    if (r.sliding) {
      h.u_s = std::copysign(shear_limit / p.ks, h.u_s);
      ft = -p.ks * h.u_s;
    } else if constexpr (V.damping) {
      ft -= cs * vt;
    }
    r.ft = ft;
  } else {
    // mu = c = 0: the slider's limit is 0, so the contact always slides and carries no shear force
    (void)cs;
    h.u_s = 0.0;
    r.sliding = true;
  }

  // rolling
  if constexpr (V.rolling) {
    const double wr = g.omega_i - g.omega_j;
    h.theta_r += wr * dt;
    double moment_limit = p.alpha * g.lever * r.en;
    if constexpr (V.cohesion) moment_limit += p.moment_cohesion;
    if (moment_limit > 0.0) {
      double m = -p.kr * h.theta_r;
      r.rolling_slip = std::abs(m) >= moment_limit;
      if (r.rolling_slip) {
        h.theta_r = std::copysign(moment_limit / p.kr, h.theta_r);
        m = -p.kr * h.theta_r;
      } else if constexpr (V.damping) {
        m -= p.eta_r * wr;
      }
      r.moment = m;
    } else {
      // alpha = M_c = 0: there is no rolling element (free rolling), exactly as in the variant
      // without rolling: no moment, no spring, and nothing that "slips"
      h.theta_r = 0.0;
    }
  } else {
    h.theta_r = 0.0;
  }

  r.torque_i = -g.arm_i * r.ft + r.moment;
  r.torque_j = -g.arm_j * r.ft - r.moment;
  return r;
}

/// Elastic energy stored in a contact (J per m of thickness), for F = -dE/dx checks.
inline double contact_elastic_energy(const ContactParams& p, double delta, const ContactHistory& h) {
  const double d = delta > 0.0 ? delta : 0.0;
  return 0.5 * p.kn * d * d + 0.5 * p.ks * h.u_s * h.u_s + 0.5 * p.kr * h.theta_r * h.theta_r;
}

/// The length scale B for a pair of radii and an overlap, in m (`length`: the fixed lever's).
inline double rolling_lever(RollingLever lever, double r_i, double r_j, double delta, double length = 0.0) {
  switch (lever) {
    case RollingLever::min_radius: return r_i < r_j ? r_i : r_j;
    case RollingLever::effective_radius: return r_i * r_j / (r_i + r_j);
    case RollingLever::contact_width: {
      const double r_eff = r_i * r_j / (r_i + r_j);
      return delta > 0.0 ? 2.0 * std::sqrt(r_eff * delta) : 0.0;
    }
    case RollingLever::contact_chord: {
      const double r_eff = r_i * r_j / (r_i + r_j);
      return delta > 0.0 ? 2.0 * std::sqrt(2.0 * r_eff * delta) : 0.0;
    }
    case RollingLever::fixed: return length;
    case RollingLever::mean_radius:
    default: return 0.5 * (r_i + r_j);
  }
}

/// m_i m_j/(m_i + m_j) in kg. A body of infinite mass (inv_mass = 0: prescribed motion) acts like a
/// wall, the effective mass is the other body's; between two such bodies it is 0 (no dashpot).
inline double effective_mass(double mi, double mj) {
  if (std::isinf(mi)) return std::isinf(mj) ? 0.0 : mj;
  if (std::isinf(mj)) return mi;
  return mi * mj / (mi + mj);
}

/// Disc-disc front end: positions, velocities and radii of i and j (SI units) to the contact frame.
inline ContactGeometry disc_disc_geometry(double xi, double yi, double vxi, double vyi, double wi,
                                          double ri, double mi, double xj, double yj, double vxj,
                                          double vyj, double wj, double rj, double mj,
                                          RollingLever lever, double rolling_length = 0.0) {
  ContactGeometry g;
  const double dx = xj - xi, dy = yj - yi;
  const double dist = std::sqrt(dx * dx + dy * dy);
  const double inv = 1.0 / dist;
  g.nx = dx * inv;
  g.ny = dy * inv;
  g.delta = ri + rj - dist;
  g.arm_i = ri - 0.5 * g.delta;
  g.arm_j = rj - 0.5 * g.delta;
  g.dvx = vxj - vxi;
  g.dvy = vyj - vyi;
  g.omega_i = wi;
  g.omega_j = wj;
  g.m_eff = effective_mass(mi, mj);
  g.lever = rolling_lever(lever, ri, rj, g.delta, rolling_length);
  return g;
}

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

namespace detail {
template <int Code, class F>
decltype(auto) call_variant(F&& f) {
  return f.template operator()<LawVariant{.rolling = (Code & 4) != 0, .cohesion = (Code & 2) != 0,
                                          .damping = (Code & 1) != 0, .friction = (Code & 8) != 0}>();
}
}  // namespace detail

/// Calls f.template operator()<V>() with the compile-time variant equal to v.
template <class F>
decltype(auto) dispatch_variant(LawVariant v, F&& f) {
  const int code = (v.friction ? 8 : 0) | (v.rolling ? 4 : 0) | (v.cohesion ? 2 : 0) | (v.damping ? 1 : 0);
  switch (code) {
    case 0: return detail::call_variant<0>(f);
    case 1: return detail::call_variant<1>(f);
    case 2: return detail::call_variant<2>(f);
    case 3: return detail::call_variant<3>(f);
    case 4: return detail::call_variant<4>(f);
    case 5: return detail::call_variant<5>(f);
    case 6: return detail::call_variant<6>(f);
    case 7: return detail::call_variant<7>(f);
    case 8: return detail::call_variant<8>(f);
    case 9: return detail::call_variant<9>(f);
    case 10: return detail::call_variant<10>(f);
    case 11: return detail::call_variant<11>(f);
    case 12: return detail::call_variant<12>(f);
    case 13: return detail::call_variant<13>(f);
    case 14: return detail::call_variant<14>(f);
    default: return detail::call_variant<15>(f);
  }
}

}  // namespace mdem
