// Tests of the MDEM contact law (kernels/include/mdem/contact_law.hpp) against analytic
// two-body results: restitution of the clipped spring-dashpot, the no-tension joint, stick-slip
// at mu e_n + c, the rolling cap, slip-free rigid motions, F = -dE/dq by finite differences, and
// the compile-time variants against the full law. SI units throughout.
#include <gtest/gtest.h>
#include <omp.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "mdem/biaxial/laws.hpp"
#include "mdem/boundaries.hpp"
#include "mdem/contact_law.hpp"
#include "mdem/integrate.hpp"
#include "mdem/particles.hpp"

namespace mdem {
namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();
constexpr double pi = std::numbers::pi;

// A contact in its own frame with the normal along +x (t = +y), centres fixed.
ContactGeometry frame_x(double delta, double r_i, double r_j, double m_eff) {
  ContactGeometry g;
  g.nx = 1.0;
  g.ny = 0.0;
  g.delta = delta;
  g.arm_i = r_i - 0.5 * delta;
  g.arm_j = r_j - 0.5 * delta;
  g.m_eff = m_eff;
  g.lever = 0.5 * (r_i + r_j);
  return g;
}

ContactParams no_damping(ContactParams p) {
  p.damping_ratio = 0.0;
  p.eta_r = 0.0;
  return p;
}

// ---------------------------------------------------------------------------------------------
// normal

// e of the linear spring-dashpot whose force k delta + c d(delta)/dt is clipped at zero: the
// discs part when that force first vanishes, i.e. at the inflection of
// delta(t) = (v0/wd) exp(-zeta w0 t) sin(wd t). delta'' = 0 gives wd t_s = phi with
// tan(phi) = 2 zeta s/(2 zeta^2 - 1), s = sqrt(1 - zeta^2), phi in (pi/2, pi), i.e.
// phi = pi - atan(2 zeta s/(1 - 2 zeta^2)); with zeta = sin(g) this is phi = pi - 2g and
// delta'(t_s) = -v0 exp(-zeta phi/s) exactly (the bracket cos(phi) - (zeta/s) sin(phi) = -1).
double clipped_restitution(double zeta) {
  const double s = std::sqrt(1.0 - zeta * zeta);
  const double phi = pi - std::atan(2.0 * zeta * s / (1.0 - 2.0 * zeta * zeta));
  return std::exp(-zeta / s * phi);
}
double clipped_contact_time(double zeta, double w0) {
  const double s = std::sqrt(1.0 - zeta * zeta);
  return (pi - std::atan(2.0 * zeta * s / (1.0 - 2.0 * zeta * zeta))) / (w0 * s);
}

// Two discs do not need threads: one parallel region per step only costs time.
struct OneThread {
  int previous = omp_get_max_threads();
  OneThread() { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(previous); }
};

struct Collision {
  double e;         // -, restitution: separation speed / approach speed
  double duration;  // s, from the first touching step to the first step with N = 0
};

// Two equal discs approaching head-on at v0, integrated by the leapfrog of integrate.hpp with the
// contact law applied directly (disc_disc_geometry + contact_law).
Collision collide(const ContactParams& law, double r, double rho, double v0, double dt) {
  const OneThread one;
  Particles p;
  const double gap = 250.0 * v0 * dt;  // m: touch after 250 steps
  p.add(0.0, 0.0, r, rho);
  p.add(2.0 * r + gap, 0.0, r, rho);
  p.vx[0] = 0.5 * v0;
  p.vx[1] = -0.5 * v0;
  ContactHistory h;
  long first_touch = -1, first_zero = -1;
  for (long step = 0; step < 10'000'000; ++step) {
    const ContactGeometry g =
        disc_disc_geometry(p.x[0], p.y[0], p.vx[0], p.vy[0], p.omega[0], p.radius[0], p.inv_mass[0],
                           p.x[1], p.y[1], p.vx[1], p.vy[1], p.omega[1], p.radius[1], p.inv_mass[1],
                           law.lever);
    const ContactResult c = contact_law(law, g, h, dt);
    if (c.touching && first_touch < 0) first_touch = step;
    if (first_touch >= 0 && first_zero < 0 && c.fn == 0.0) first_zero = step;
    const double fx = c.fn * g.nx - c.ft * g.ny, fy = c.fn * g.ny + c.ft * g.nx;
    p.fx[1] = fx;
    p.fy[1] = fy;
    p.fx[0] = -fx;
    p.fy[0] = -fy;
    p.torque[0] = c.torque_i;
    p.torque[1] = c.torque_j;
    leapfrog(p, dt, 0.0);
    if (first_zero >= 0 && !c.touching) break;  // apart: the velocities are final
  }
  return {(p.vx[1] - p.vx[0]) / v0, static_cast<double>(first_zero - first_touch) * dt};
}

TEST(ContactLawNormal, RestitutionOfClippedSpringDashpot) {
  ContactParams law = table1_law(0.0);
  law.kn = 1.0e8;
  law.ks = 1.0e7;
  law.damping_ratio = 0.05;
  law.mu = 0.0;
  law.alpha = 0.0;
  law.eta_r = 0.0;
  const double r = 5.0e-3, rho = 2600.0, v0 = 0.1;
  const double zeta = law.damping_ratio;
  const double e_clipped = clipped_restitution(zeta);
  const double e_textbook = std::exp(-pi * zeta / std::sqrt(1.0 - zeta * zeta));
  EXPECT_NEAR(e_clipped, 0.8588, 5e-5);   // the value quoted in the brief, to its 4 digits
  EXPECT_NEAR(e_textbook, 0.8545, 5e-5);  // the unclipped (force changes sign) value
  // the two candidate answers are 4.3e-3 apart; the tolerance below must be far tighter

  const double m = disc_mass(r, rho), m_eff = 0.5 * m;
  const double w0 = std::sqrt(law.kn / m_eff);  // rad/s, 3.13e4
  // Leapfrog errors: the dashpot sees the velocity half a step late and the contact starts and
  // ends inside a step; both are first order in w0 dt (3.1e-4 at dt = 1e-8). So e(dt) =
  // e + c1 w0 dt + O((w0 dt)^2): the fine run is within w0 dt of e, and the Richardson value
  // 2 e(dt) - e(2 dt) within a few (w0 dt)^2 (1e-7); both far below the 4.3e-3 that separates
  // the clipped from the textbook formula.
  const double dt = 1.0e-8;
  const double wdt = w0 * dt;
  const Collision fine = collide(law, r, rho, v0, dt);
  const Collision coarse = collide(law, r, rho, v0, 2.0 * dt);
  const double e_richardson = 2.0 * fine.e - coarse.e;
  EXPECT_NEAR(fine.e, e_clipped, wdt);
  EXPECT_NEAR(e_richardson, e_clipped, 10.0 * wdt * wdt);
  EXPECT_GT(std::abs(e_richardson - e_textbook), 1000.0 * 10.0 * wdt * wdt);
  // contact duration t_s = phi/wd: resolved to a step at each end, so 2 dt
  const double t_s = clipped_contact_time(zeta, w0);
  EXPECT_NEAR(fine.duration, t_s, 2.0 * dt);
  // shorter than the half period pi/wd of the unclipped oscillator by (pi - phi)/wd = 3.2e-6 s
  EXPECT_LT(fine.duration, pi / (w0 * std::sqrt(1 - zeta * zeta)) - 100.0 * dt);
}

TEST(ContactLawNormal, UndampedCollisionIsElastic) {
  ContactParams law = no_damping(table1_law(0.0));
  law.mu = 0.0;
  const double r = 5.0e-3, rho = 2600.0, v0 = 0.1;
  // zeta = 0: e = 1 and t = pi/w0. Leapfrog is symplectic and the force is continuous at
  // delta = 0, so the energy is off by O((w0 dt)^2) = 1e-7 only; one step of slack at each end
  // for the duration
  const double dt = 1.0e-8;
  const double w0 = std::sqrt(law.kn / (0.5 * disc_mass(r, rho)));
  const Collision c = collide(law, r, rho, v0, dt);
  EXPECT_NEAR(c.e, 1.0, 10.0 * (w0 * dt) * (w0 * dt));
  EXPECT_NEAR(c.duration, pi / w0, 2.0 * dt);
}

TEST(ContactLawNormal, StaticOverlapGivesSpringForce) {
  const ContactParams law = table1_law(0.0);  // Table 1 defaults, damping on: it must not act at rest
  const double r_i = 4.0e-3, r_j = 6.0e-3, m = 0.1;
  for (const double delta : {1.0e-9, 3.0e-7, 1.3e-5, 2.0e-4}) {
    const double d = r_i + r_j - delta;
    const ContactGeometry g = disc_disc_geometry(0.0, 0.0, 0.0, 0.0, 0.0, r_i, 1.0 / m, d, 0.0, 0.0, 0.0,
                                                 0.0, r_j, 1.0 / m, law.lever);
    ContactHistory h;
    const ContactResult c = contact_law(law, g, h, 1.0e-5);
    EXPECT_TRUE(c.touching);
    // delta is recovered from r_i + r_j - d, rounded at the level of eps (r_i + r_j)
    const double tol = law.kn * 2.0 * eps * (r_i + r_j);
    EXPECT_NEAR(c.fn, law.kn * delta, tol) << "delta " << delta;
    EXPECT_EQ(c.fn, c.en);  // zero velocity: no dashpot part
    EXPECT_EQ(c.ft, 0.0);
    EXPECT_EQ(c.moment, 0.0);
  }
}

TEST(ContactLawNormal, OpenContactCarriesNothingAndForgets) {
  ContactParams law = table1_law(0.0);
  law.alpha = 1.0;
  const double r = 5.0e-3;
  ContactHistory h{3.0e-6, 2.0e-3};
  for (const double delta : {0.0, -1.0e-12, -1.0e-3}) {
    ContactGeometry g = frame_x(delta, r, r, 0.1);
    g.dvx = -1.0;  // even approaching fast: an open contact has no dashpot force either
    g.dvy = 0.3;
    g.omega_i = 5.0;
    h = ContactHistory{3.0e-6, 2.0e-3};
    const ContactResult c = contact_law(law, g, h, 1.0e-5);
    EXPECT_FALSE(c.touching);
    EXPECT_EQ(c.fn, 0.0);
    EXPECT_EQ(c.ft, 0.0);
    EXPECT_EQ(c.moment, 0.0);
    EXPECT_EQ(c.torque_i, 0.0);
    EXPECT_EQ(c.torque_j, 0.0);
    EXPECT_EQ(h.u_s, 0.0);
    EXPECT_EQ(h.theta_r, 0.0);
  }
}

TEST(ContactLawNormal, NoTensionEvenWithLargeDashpot) {
  ContactParams law = table1_law(0.0);
  law.damping_ratio = 5.0;  // heavily overdamped: c_n v_n easily exceeds k_n delta
  const double r = 5.0e-3, m_eff = 0.1, delta = 1.0e-5;
  const double cn = 2.0 * law.damping_ratio * std::sqrt(m_eff * law.kn);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> vel(-2.0, 2.0);
  int clipped = 0;
  for (int k = 0; k < 2000; ++k) {
    ContactGeometry g = frame_x(delta, r, r, m_eff);
    g.dvx = vel(rng);
    ContactHistory h;
    const ContactResult c = contact_law(law, g, h, 1.0e-5);
    EXPECT_GE(c.fn, 0.0);
    const double expected = law.kn * delta - cn * g.dvx;  // d(delta)/dt = -(v_j - v_i).n
    // cn and the product are rounded independently: a few eps of |k delta| + |c v|
    const double tol = 4.0 * eps * (law.kn * delta + std::abs(cn * g.dvx));
    if (expected > 0.0) {
      EXPECT_NEAR(c.fn, expected, tol);
    } else {
      EXPECT_EQ(c.fn, 0.0);
      ++clipped;
    }
    EXPECT_EQ(c.en, law.kn * delta);  // the spring part stays, for the slider limits
  }
  EXPECT_GT(clipped, 500);  // the receding half mostly exceeds the spring: the clip was exercised
}

// ---------------------------------------------------------------------------------------------
// shear (stick/slip)

// 1D elastic-perfectly-plastic reference: the force follows -k du and is clamped to +-L.
struct SliderReference {
  double k, limit, force = 0.0;
  bool step(double du) {
    force -= k * du;
    if (std::abs(force) >= limit) {
      force = std::copysign(limit, force);
      return true;
    }
    return false;
  }
};

void run_stick_slip(const ContactParams& law, double delta) {
  const double r = 5.0e-3, dt = 1.0e-5;
  const double limit = law.mu * law.kn * delta + law.cohesion;  // N
  const double du = 1.3e-7;                                     // m per step, not a divisor of u_lim
  const double u_lim = limit / law.ks;
  const int n_load = static_cast<int>(std::ceil(2.5 * u_lim / du));   // into sliding
  const int n_back = static_cast<int>(std::ceil(4.0 * u_lim / du));   // through the other limit
  ContactHistory h;
  SliderReference ref{law.ks, limit};
  ContactGeometry g = frame_x(delta, r, r, 0.1);
  int first_slide = -1;
  double t_at_reversal = 0.0;
  int k_total = 0;
  for (int phase = 0; phase < 3; ++phase) {
    const double sign = phase == 1 ? -1.0 : 1.0;
    const int steps = phase == 0 ? n_load : (phase == 1 ? n_back : n_back);
    for (int k = 0; k < steps; ++k, ++k_total) {
      g.dvy = sign * du / dt;  // j moves along t relative to i: v_t = dvy, no rotation
      const ContactResult c = contact_law(law, g, h, dt);
      const bool ref_slides = ref.step(sign * du);
      // u_s is a sum of k_total increments: relative rounding k eps, plus the force product
      const double tol = (k_total + 4) * eps * limit;
      ASSERT_NEAR(c.ft, ref.force, tol) << "phase " << phase << " step " << k;
      EXPECT_EQ(c.sliding, ref_slides) << "phase " << phase << " step " << k;
      EXPECT_LE(std::abs(c.ft), limit * (1.0 + 4.0 * eps));
      if (c.sliding && first_slide < 0) first_slide = k_total;
      if (phase == 1 && k == 0) t_at_reversal = c.ft;
      if (phase == 1 && !c.sliding) {
        // elastic unloading from the limit, slope k_s: T = -L + k_s (k+1) du
        EXPECT_NEAR(c.ft, -limit + law.ks * (k + 1) * du, tol);
      }
    }
  }
  // loading: sticks with slope -k_s until k_s u = L, i.e. for ceil(L/(k_s du)) - 1 steps
  EXPECT_EQ(first_slide, static_cast<int>(std::ceil(u_lim / du)) - 1);
  EXPECT_NEAR(t_at_reversal, -limit + law.ks * du, (n_load + 4) * eps * limit);
}

TEST(ContactLawShear, StickSlipAndElasticUnloading) {
  ContactParams law = no_damping(table1_law(0.0));
  law.mu = 0.49;
  run_stick_slip(law, 1.0e-5);  // L = 490 N
  run_stick_slip(law, 3.0e-6);  // L = 147 N
}

TEST(ContactLawShear, CohesionRaisesTheLimit) {
  ContactParams law = no_damping(table1_law(0.0));
  law.mu = 0.3;
  law.cohesion = 200.0;  // N
  run_stick_slip(law, 1.0e-5);  // L = 300 + 200 N
  law.mu = 0.0;
  run_stick_slip(law, 1.0e-5);  // pure cohesion: L = 200 N
}

TEST(ContactLawShear, DashpotOnlyWhileSticking) {
  ContactParams law = table1_law(0.0);  // zeta = 0.05
  law.mu = 0.5;
  const double r = 5.0e-3, m_eff = 0.1, delta = 1.0e-5, dt = 1.0e-5;
  const double cs = 2.0 * law.damping_ratio * std::sqrt(m_eff * law.ks);
  ContactGeometry g = frame_x(delta, r, r, m_eff);
  g.dvy = 0.02;  // m/s
  ContactHistory h;
  ContactResult c = contact_law(law, g, h, dt);
  ASSERT_FALSE(c.sliding);
  EXPECT_NEAR(c.ft, -law.ks * g.dvy * dt - cs * g.dvy, 4 * eps * (cs * g.dvy));
  h.u_s = 0.999 * law.mu * law.kn * delta / law.ks;  // just below the limit: slides this step
  c = contact_law(law, g, h, dt);
  ASSERT_TRUE(c.sliding);
  EXPECT_NEAR(c.ft, -law.mu * law.kn * delta, 4 * eps * law.mu * law.kn * delta);  // no dashpot
}

// ---------------------------------------------------------------------------------------------
// rolling

TEST(ContactLawRolling, ChordLeverIsTheIntersectionChordOfTheTwoCircles) {
  // contact_chord = 2 sqrt(2 R* delta) is the chord through the two intersection points of the
  // discs' circles to first order in delta: the exact chord 2 a, from a^2 = r_i^2 - x^2 with
  // x = (d^2 + r_i^2 - r_j^2)/(2 d) the distance from centre i to the chord, differs by a relative
  // O(delta/R*); contact_width = 2 sqrt(R* delta) is that chord over sqrt(2)
  for (const auto& [r_i, r_j] : {std::pair{4e-3, 4e-3}, std::pair{4e-3, 6e-3}, std::pair{6e-3, 5e-3},
                                 std::pair{4e-3, 0.1}}) {
    const double r_eff = r_i * r_j / (r_i + r_j);
    for (const double delta : {1e-7, 1e-6, 1.3e-5, 1e-4}) {
      const double d = r_i + r_j - delta;
      const double x = (d * d + r_i * r_i - r_j * r_j) / (2.0 * d);
      const double exact = 2.0 * std::sqrt(r_i * r_i - x * x);  // m
      const double chord = rolling_lever(RollingLever::contact_chord, r_i, r_j, delta);
      const double width = rolling_lever(RollingLever::contact_width, r_i, r_j, delta);
      // the series: a^2 = 2 R* delta (1 - delta (...)/R*), so |chord/exact - 1| <= delta/R*;
      // plus the rounding of the exact formula (r_i^2 - x^2 cancels: ~ eps r^2/a^2)
      const double tol = delta / r_eff + 8.0 * eps * r_i * r_i / (0.25 * exact * exact);
      EXPECT_NEAR(chord / exact, 1.0, tol) << r_i << " " << r_j << " " << delta;
      EXPECT_NEAR(width * std::sqrt(2.0), chord, 4.0 * eps * chord);
      if (delta < 1e-5 * r_eff) {  // at small overlaps the difference is well inside the tolerance
        EXPECT_NEAR(chord / exact, 1.0, 1e-4);
      }
    }
  }
  // an open contact has no contact surface; the radius levers do not depend on the overlap
  EXPECT_EQ(rolling_lever(RollingLever::contact_chord, 4e-3, 5e-3, -1e-6), 0.0);
  EXPECT_EQ(rolling_lever(RollingLever::fixed, 4e-3, 5e-3, 1e-5, 2.5e-4), 2.5e-4);
  EXPECT_EQ(rolling_lever(RollingLever::fixed, 4e-3, 6e-3, -1e-5, 2.5e-4), 2.5e-4);
}

TEST(ContactLawRolling, SpringCapAndElasticUnloadingForEveryLever) {
  const double r_i = 4.0e-3, r_j = 6.0e-3, delta = 1.0e-5, dt = 1.0e-5, m = 0.1;
  const double r_eff = r_i * r_j / (r_i + r_j);
  struct Case {
    RollingLever lever;
    double b;  // m, expected B
  };
  const double length = 3.7e-4;  // m, the fixed lever's B
  const std::array<Case, 6> cases{{{RollingLever::mean_radius, 0.5 * (r_i + r_j)},
                                   {RollingLever::min_radius, r_i},
                                   {RollingLever::effective_radius, r_eff},
                                   {RollingLever::contact_width, 2.0 * std::sqrt(r_eff * delta)},
                                   {RollingLever::contact_chord, 2.0 * std::sqrt(2.0 * r_eff * delta)},
                                   {RollingLever::fixed, length}}};
  for (const double m_c : {0.0, 0.02}) {
    for (const Case& cs : cases) {
      ContactParams law = no_damping(table1_law(0.0));
      law.mu = 0.0;  // the shear spring plays no part (rotation of i also makes v_t != 0)
      law.alpha = 1.0;
      law.moment_cohesion = m_c;
      law.lever = cs.lever;
      law.rolling_length = length;
      const double d = r_i + r_j - delta;
      ContactGeometry g = disc_disc_geometry(0.0, 0.0, 0.0, 0.0, 0.0, r_i, 1.0 / m, 0.0, d, 0.0, 0.0,
                                             0.0, r_j, 1.0 / m, law.lever, law.rolling_length);
      // geometry B, to the rounding of delta from r_i + r_j - d
      EXPECT_NEAR(g.lever, cs.b, cs.b * 1e-9);
      // the law's own B and delta (checked just above): the cap must match to rounding
      const double limit = law.alpha * g.lever * law.kn * g.delta + m_c;  // N m
      const double dtheta = 0.37 * limit / law.kr / 20.0;  // rad per step: cap after ~54 steps
      const int n_load = static_cast<int>(std::ceil(2.0 * limit / law.kr / dtheta));
      const int n_back = 2 * n_load;
      ContactHistory h;
      SliderReference ref{law.kr, limit};
      int k_total = 0;
      for (int phase = 0; phase < 2; ++phase) {
        const double sign = phase == 0 ? 1.0 : -1.0;
        for (int k = 0; k < (phase == 0 ? n_load : n_back); ++k, ++k_total) {
          g.omega_i = sign * dtheta / dt;  // centres fixed, disc i turns
          g.omega_j = 0.0;
          const ContactResult c = contact_law(law, g, h, dt);
          const bool ref_slips = ref.step(sign * dtheta);
          const double tol = (k_total + 8) * eps * limit;
          ASSERT_NEAR(c.moment, ref.force, tol) << "phase " << phase << " step " << k;
          EXPECT_EQ(c.rolling_slip, ref_slips) << "phase " << phase << " step " << k;
          EXPECT_EQ(c.torque_i, c.moment);  // T = +-0: the torque is the moment
          EXPECT_EQ(c.torque_j, -c.moment);
          if (phase == 1 && !c.rolling_slip) {
            // unloading from the cap M = -L reached in phase 0, at slope k_r
            EXPECT_NEAR(c.moment, -limit + law.kr * (k + 1) * dtheta, tol);
          }
        }
      }
      EXPECT_EQ(ref.force, limit);  // the reversal reached the opposite cap
    }
  }
}

TEST(ContactLawRolling, AlphaZeroGivesNoMomentAtAll) {
  ContactParams law = table1_law(0.0);  // Table 1: alpha = 0, eta_r = 1e-2, k_r = 700
  ASSERT_EQ(law.alpha, 0.0);
  ASSERT_EQ(variant_for(law), LawVariant::no_rolling);
  const double r = 5.0e-3;
  ContactHistory h_full, h_picked;
  for (int k = 0; k < 100; ++k) {
    ContactGeometry g = frame_x(1.0e-5, r, r, 0.1);
    g.omega_i = 30.0 * std::sin(0.1 * k);
    g.omega_j = -11.0;
    const ContactResult full = contact_law<LawVariant::full>(law, g, h_full, 1e-5);
    const ContactResult picked = dispatch_variant(variant_for(law), [&]<LawVariant V>() {
      return contact_law<V>(law, g, h_picked, 1e-5);
    });
    EXPECT_EQ(full.moment, 0.0);
    EXPECT_EQ(picked.moment, 0.0);
    EXPECT_EQ(h_full.theta_r, 0.0);
    EXPECT_FALSE(full.rolling_slip);  // no rolling element: nothing slips
    EXPECT_FALSE(picked.rolling_slip);
  }
}

TEST(ContactLawRolling, DashpotOnlyBelowTheCap) {
  ContactParams law = table1_law(0.0);
  law.alpha = 1.0;
  law.mu = 0.0;
  const double r = 5.0e-3, delta = 1.0e-5, dt = 1.0e-5;
  ContactGeometry g = frame_x(delta, r, r, 0.1);
  g.omega_i = 2.0;
  ContactHistory h;
  ContactResult c = contact_law(law, g, h, dt);
  ASSERT_FALSE(c.rolling_slip);
  EXPECT_NEAR(c.moment, -law.kr * 2.0 * dt - law.eta_r * 2.0, 8 * eps * law.eta_r * 2.0);
  const double limit = law.alpha * r * law.kn * delta;
  h.theta_r = 0.9999 * limit / law.kr;
  c = contact_law(law, g, h, dt);
  ASSERT_TRUE(c.rolling_slip);
  EXPECT_NEAR(c.moment, -limit, 4 * eps * limit);
}

// ---------------------------------------------------------------------------------------------
// kinematics: rigid motions do not load the shear spring

TEST(ContactLawKinematics, RigidRotationOfTouchingPairHasNoSlip) {
  ContactParams law = no_damping(table1_law(0.0));
  law.alpha = 1.0;
  law.mu = 1.0e6;  // no slider: any spurious slip would accumulate in u_s
  const double r_i = 5.0e-3, r_j = 4.0e-3, delta = 2.0e-5, m = 0.1;
  const double omega = 100.0, dt = 1.0e-5;  // rad/s, s
  const int steps = 20000;                   // 20 rad, three turns
  const double cx = 0.013, cy = -0.004;      // m, centre of the rotation (off the pair)
  const double ux = 0.3, uy = -0.2;          // m/s, plus a uniform translation
  const double x0i = 0.001, y0i = 0.002;
  const double l = r_i + r_j - delta, a0 = 0.7;
  const double x0j = x0i + l * std::cos(a0), y0j = y0i + l * std::sin(a0);
  ContactHistory h;
  double vt_bound = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt, c = std::cos(omega * t), s = std::sin(omega * t);
    auto at = [&](double x0, double y0, double& x, double& y, double& vx, double& vy) {
      x = cx + c * (x0 - cx) - s * (y0 - cy) + ux * t;
      y = cy + s * (x0 - cx) + c * (y0 - cy) + uy * t;
      vx = -omega * (y - cy - uy * t) + ux;
      vy = omega * (x - cx - ux * t) + uy;
    };
    double xi, yi, vxi, vyi, xj, yj, vxj, vyj;
    at(x0i, y0i, xi, yi, vxi, vyi);
    at(x0j, y0j, xj, yj, vxj, vyj);
    const ContactGeometry g = disc_disc_geometry(xi, yi, vxi, vyi, omega, r_i, 1.0 / m, xj, yj, vxj, vyj,
                                                 omega, r_j, 1.0 / m, law.lever);
    const ContactResult res = contact_law(law, g, h, dt);
    ASSERT_TRUE(res.touching);
    // v_t = Omega l - Omega (a_i + a_j) = 0 up to rounding: each term is a few eps of
    // |v| + Omega r, so |u_s| after k steps is below k dt 8 eps (|v| + Omega (r_i + r_j))
    vt_bound += dt * 8.0 * eps * (std::hypot(vxi, vyi) + std::hypot(vxj, vyj) + omega * (r_i + r_j));
    EXPECT_LE(std::abs(h.u_s), vt_bound);
    EXPECT_LE(std::abs(res.ft), law.ks * vt_bound);
    EXPECT_EQ(h.theta_r, 0.0);  // omega_i - omega_j is exactly zero
    EXPECT_EQ(res.moment, 0.0);
    // the rigid motion keeps delta up to the rounding of the rotated positions (~eps x 2 cm)
    EXPECT_NEAR(res.fn, law.kn * delta, law.kn * 1e-15);
  }
  // with the bare radii as arms the same motion slips at -Omega delta: after the run that is a
  // displacement 1e7 times the bound, beyond the slider of any sensible mu
  const double bare_slip = omega * delta * steps * dt;
  EXPECT_GT(bare_slip, 1e6 * vt_bound);
}

TEST(ContactLawKinematics, RollingWithoutSlipOnFixedDisc) {
  ContactParams law = no_damping(table1_law(0.0));
  law.alpha = 5.0;  // rolling resistance on: pure rolling loads the rolling spring, not shear
  law.lever = RollingLever::mean_radius;  // the cap below
  law.mu = 1.0e6;
  const double r_i = 6.0e-3, r_j = 4.0e-3, delta = 1.0e-5, m = 0.1, dt = 1.0e-5;
  const double l = r_i + r_j - delta, a_j = r_j - 0.5 * delta;
  const double orbit = 20.0;                  // rad/s, j goes round i
  const double spin = orbit * l / a_j;        // rad/s: contact points of i and j at rest together
  const double m_cap = law.alpha * 0.5 * (r_i + r_j) * law.kn * delta;  // N m
  ContactHistory h;
  double vt_bound = 0.0;
  bool capped = false;
  for (int k = 0; k < 5000; ++k) {
    const double t = k * dt, c = std::cos(orbit * t), s = std::sin(orbit * t);
    const double xj = l * c, yj = l * s, vxj = -orbit * l * s, vyj = orbit * l * c;
    const ContactGeometry g = disc_disc_geometry(0.0, 0.0, 0.0, 0.0, 0.0, r_i, 1.0 / m, xj, yj, vxj, vyj,
                                                 spin, r_j, 1.0 / m, law.lever);
    const ContactResult res = contact_law(law, g, h, dt);
    vt_bound += dt * 8.0 * eps * (orbit * l + spin * r_j);
    EXPECT_LE(std::abs(h.u_s), vt_bound) << k;
    // the rolling spring: theta_r = -(k+1) spin dt, M = k_r (k+1) spin dt up to the cap
    const double m_expected = std::min(law.kr * (k + 1) * spin * dt, m_cap);
    // theta_r sums k+1 increments (k eps); the cap k_n delta carries the rounding of delta
    // recovered from positions of size l: 8 eps l/delta relative
    EXPECT_NEAR(res.moment, m_expected, (k + 8) * eps * m_cap + 8.0 * eps * l / delta * m_cap) << k;
    capped = capped || res.rolling_slip;
  }
  EXPECT_TRUE(capped);  // the run reached the cap (M_cap/k_r = 0.036 rad; the run turns 2.5 rad)
}

// ---------------------------------------------------------------------------------------------
// F = -dE/dq by central finite differences of contact_elastic_energy

// State of a stuck, undamped contact: centres, rotations and the spring history.
struct PairState {
  double xi, yi, xj, yj;
  ContactHistory h;
};

TEST(ContactLawEnergy, ForcesAndTorquesAreMinusEnergyGradient) {
  ContactParams law = no_damping(table1_law(0.0));
  law.mu = 1.0e6;    // stick: the springs are conservative
  law.alpha = 1.0e6;
  const double r_i = 5.0e-3, r_j = 4.0e-3, m = 0.1;
  const double dt = 1.0;  // s: a displacement q is imposed as velocity q/dt over one call
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double delta = 2.0e-6 + 2.0e-5 * uni(rng), ang = 2.0 * pi * uni(rng);
    const double l = r_i + r_j - delta;
    const PairState s0{0.002, -0.001, 0.002 + l * std::cos(ang), -0.001 + l * std::sin(ang),
                       ContactHistory{(uni(rng) - 0.5) * 4e-5, (uni(rng) - 0.5) * 2e-2}};
    // generalised displacement q: 0,1 = x_i, y_i; 2 = theta_i; 3,4 = x_j, y_j; 5 = theta_j
    auto energy_after = [&](int q, double hq) {
      double d[6] = {0, 0, 0, 0, 0, 0};
      d[q] = hq;
      const ContactGeometry g = disc_disc_geometry(
          s0.xi + d[0], s0.yi + d[1], d[0] / dt, d[1] / dt, d[2] / dt, r_i, 1.0 / m, s0.xj + d[3],
          s0.yj + d[4], d[3] / dt, d[4] / dt, d[5] / dt, r_j, 1.0 / m, law.lever);
      ContactHistory h = s0.h;
      contact_law(law, g, h, dt);
      return contact_elastic_energy(law, g.delta, h);
    };
    const ContactGeometry g0 = disc_disc_geometry(s0.xi, s0.yi, 0, 0, 0, r_i, 1.0 / m, s0.xj, s0.yj, 0,
                                                  0, 0, r_j, 1.0 / m, law.lever);
    ContactHistory h0 = s0.h;
    const ContactResult c = contact_law(law, g0, h0, dt);
    ASSERT_FALSE(c.sliding);
    ASSERT_FALSE(c.rolling_slip);
    const double tx = -g0.ny, ty = g0.nx;
    const double fxj = c.fn * g0.nx + c.ft * tx, fyj = c.fn * g0.ny + c.ft * ty;
    const double gen_force[6] = {-fxj, -fyj, c.torque_i, fxj, fyj, c.torque_j};
    // step: positions carry absolute rounding eps x 1 cm, which enters E through delta with
    // weight k_n delta: E error ~ k_n delta eps 1e-2; divided by 2h that is the rounding part.
    // The truncation part is O((h/l)^2) relative (E is quadratic in delta, u_s, theta_r, and
    // n turns by h/l). h = 1e-8 m (1e-6 rad for rotations, with the lever arm r ~ 5e-3 m).
    for (int q = 0; q < 6; ++q) {
      const bool rot = q == 2 || q == 5;
      const double hq = rot ? 1.0e-6 : 1.0e-8;
      const double fd = -(energy_after(q, hq) - energy_after(q, -hq)) / (2.0 * hq);
      const double scale = std::abs(c.fn) + std::abs(c.ft) + (rot ? 0.0 : std::abs(c.moment) / r_j);
      const double round = law.kn * delta * 4.0 * eps * 1e-2 / (2.0 * hq) * (rot ? r_i : 1.0);
      const double tol = round + 1e-7 * scale * (rot ? r_i : 1.0);
      EXPECT_NEAR(gen_force[q], fd, tol) << "trial " << trial << " q " << q;
    }
    // and the three springs one by one, in their own variables:
    // N = dE/d(delta), T = -dE/du_s, M = -dE/dtheta_r. E is exactly quadratic in each, so only
    // rounding remains: 4 eps E/(2 h) with E below 1 J here.
    auto e_of = [&](double dl, double us, double th) {
      return contact_elastic_energy(law, dl, ContactHistory{us, th});
    };
    const double e0 = e_of(g0.delta, h0.u_s, h0.theta_r);
    const double hd = 1e-10, hu = 1e-10, ht = 1e-7;
    const double fd_n = (e_of(g0.delta + hd, h0.u_s, h0.theta_r) - e_of(g0.delta - hd, h0.u_s, h0.theta_r)) / (2 * hd);
    const double fd_t = -(e_of(g0.delta, h0.u_s + hu, h0.theta_r) - e_of(g0.delta, h0.u_s - hu, h0.theta_r)) / (2 * hu);
    const double fd_m = -(e_of(g0.delta, h0.u_s, h0.theta_r + ht) - e_of(g0.delta, h0.u_s, h0.theta_r - ht)) / (2 * ht);
    EXPECT_NEAR(c.fn, fd_n, 4 * eps * e0 / (2 * hd) + 4 * eps * c.fn);
    EXPECT_NEAR(c.ft, fd_t, 4 * eps * e0 / (2 * hu) + 4 * eps * std::abs(c.ft));
    EXPECT_NEAR(c.moment, fd_m, 4 * eps * e0 / (2 * ht) + 4 * eps * std::abs(c.moment));
  }
}

// ---------------------------------------------------------------------------------------------
// variants

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

TEST(ContactLawVariants, PickedVariantIsBitIdenticalToFullLaw) {
  struct Case {
    LawVariant expect;
    ContactParams law = table1_law(0.0);
  };
  std::vector<Case> cases;
  for (int code = 0; code < 8; ++code) {
    const bool rolling = code & 4, cohesion = code & 2, damping = code & 1;
    ContactParams p = table1_law(0.0);
    p.mu = 0.4;
    p.alpha = rolling ? 1.5 : 0.0;
    p.cohesion = cohesion ? 50.0 : 0.0;
    p.moment_cohesion = (cohesion && rolling) ? 0.01 : 0.0;
    p.damping_ratio = damping ? 0.05 : 0.0;
    p.eta_r = damping ? 1e-2 : 0.0;
    cases.push_back({rolling ? LawVariant::full : LawVariant::no_rolling, p});
  }
  // the other ways to reach a variant: rolling by M_c alone, damping by one dashpot alone, and
  // no friction (mu = c = 0, no rolling)
  {
    ContactParams p = table1_law(0.0);
    p.alpha = 0.0;
    p.moment_cohesion = 0.02;
    p.damping_ratio = 0.0;
    p.eta_r = 1e-2;
    cases.push_back({LawVariant::full, p});
    p.eta_r = 0.0;
    p.damping_ratio = 0.1;
    p.moment_cohesion = 0.0;
    p.alpha = 0.0;
    cases.push_back({LawVariant::no_rolling, p});
    p.mu = 0.0;
    cases.push_back({LawVariant::frictionless, p});
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const Case& cs : cases) {
    ASSERT_EQ(variant_for(cs.law), cs.expect);
    ContactHistory h_full, h_fast;
    int touching = 0, sliding = 0, rolling_slip = 0;
    for (int k = 0; k < 4000; ++k) {
      ContactGeometry g;
      const double ang = 3.2 * uni(rng);
      g.nx = std::cos(ang);
      g.ny = std::sin(ang);
      g.delta = k % 400 == 399 ? -1e-6 : 1.2e-5 + 1.0e-5 * uni(rng);  // open now and then: reset
      g.arm_i = 5e-3 - 0.5 * g.delta;
      g.arm_j = 4e-3 - 0.5 * g.delta;
      g.dvx = 0.05 * uni(rng);
      g.dvy = 0.05 * uni(rng) + 0.02;  // drift: the shear spring reaches its limit
      g.omega_i = 20.0 * uni(rng) + 30.0;  // drift of v_t and of omega_i - omega_j: both sliders engage
      g.omega_j = 20.0 * uni(rng);
      g.m_eff = 0.1;
      g.lever = 4.5e-3;
      const ContactResult a = contact_law<LawVariant::full>(cs.law, g, h_full, 1e-5);
      const ContactResult b = dispatch_variant(variant_for(cs.law), [&]<LawVariant V>() {
        return contact_law<V>(cs.law, g, h_fast, 1e-5);
      });
      // without friction the full law's slider caps T and u_s at +-0, the variant writes +0
      const auto same = [&](double x, double y) {
        return cs.expect == LawVariant::frictionless ? x == y : same_bits(x, y);
      };
      ASSERT_TRUE(same_bits(a.fn, b.fn) && same(a.ft, b.ft) && same_bits(a.moment, b.moment) &&
                  same(a.torque_i, b.torque_i) && same(a.torque_j, b.torque_j) &&
                  same_bits(a.en, b.en) && a.touching == b.touching && a.sliding == b.sliding &&
                  a.rolling_slip == b.rolling_slip && same(h_full.u_s, h_fast.u_s) &&
                  same_bits(h_full.theta_r, h_fast.theta_r))
          << "variant " << static_cast<int>(cs.expect)
          << " step " << k << ": fn " << a.fn << " " << b.fn << " ft " << a.ft << " " << b.ft
          << " M " << a.moment << " " << b.moment << " slip " << a.rolling_slip << b.rolling_slip;
      touching += a.touching;
      sliding += a.sliding;
      rolling_slip += a.rolling_slip;
    }
    // the sequence exercised the branches: open contacts, stick and slip
    EXPECT_GT(touching, 3000);
    EXPECT_GT(sliding, 100);
    if (cs.expect == LawVariant::frictionless) {
      EXPECT_EQ(sliding, touching);  // the slider's limit is 0
    } else {
      EXPECT_LT(sliding, touching);
    }
    if (cs.expect == LawVariant::full) {
      EXPECT_GT(rolling_slip, 100);
      EXPECT_LT(rolling_slip, touching);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// walls and geometry front ends

TEST(ContactLawWall, DiscOnWallSpringForceAndFrictionLimit) {
  ContactParams wl = no_damping(table1_law(0.0));
  wl.mu = 0.36;  // mu_w
  const double r = 5.0e-3, rho = 2600.0, delta = 1.2e-5, dt = 1.0e-5;
  // a floor y = 0.01 with normal +y and a wall tilted by 30 degrees
  for (const double tilt : {0.0, pi / 6}) {
    Wall w;
    w.px = 0.02;
    w.py = 0.01;
    w.nx = -std::sin(tilt);
    w.ny = std::cos(tilt);
    Particles p;
    const double d = r - delta;  // centre distance from the wall line
    p.add(w.px + d * w.nx, w.py + d * w.ny, r, rho);
    // slide along the wall (direction (ny, -nx)) and spin: v_t != 0
    const double vslide = 0.05;
    std::vector<WallSpec> walls{WallSpec{w, wl, 1}};
    WallContacts wc;
    wc.rebuild(p, walls, 1e-3);
    ASSERT_EQ(wc.entries.size(), 1u);
    const double N = wl.kn * delta, L = wl.mu * N;
    for (int k = 0; k < 400; ++k) {
      p.vx[0] = vslide * w.ny;
      p.vy[0] = -vslide * w.nx;
      p.omega[0] = 3.0;
      p.clear_forces();
      wc.apply(p, walls, dt);
      const ContactResult& c = wc.entries[0].result;
      // delta is recovered from the positions: rounding eps x 2 cm on a 1e-5 overlap
      const double tol_n = wl.kn * 8.0 * eps * 0.03;
      EXPECT_NEAR(c.fn, N, tol_n);
      EXPECT_NEAR(wc.wall_load(0), N, tol_n);
      // the normal part of the force on the disc pushes it into the domain
      EXPECT_NEAR(p.fx[0] * w.nx + p.fy[0] * w.ny, N, tol_n);
      // shear: v_t = -(v_slide + omega a) per step until mu_w N is reached, then the limit
      const double a = r - 0.5 * delta;
      const double u_lin = (k + 1) * (vslide + 3.0 * a) * dt;
      const double t_expected = std::min(wl.ks * u_lin, L);  // the force on the disc opposes
      const double f_along = p.fx[0] * w.ny - p.fy[0] * w.nx;  // along the slide direction
      EXPECT_NEAR(f_along, -t_expected, (k + 8) * eps * L + 1e-11 * L);  // + delta rounding in L
      if (std::abs(wl.ks * u_lin - L) > 1e-9 * L) {
        EXPECT_EQ(c.sliding, wl.ks * u_lin > L) << k;
      }
      EXPECT_NEAR(p.torque[0], -a * t_expected, (k + 8) * eps * L * r + 1e-11 * L * r);
      EXPECT_EQ(c.moment, 0.0);  // alpha_w = 0
    }
    EXPECT_TRUE(wc.entries[0].result.sliding);
  }
}

TEST(ContactLawGeometry, DiscDiscFrame) {
  const double xi = 0.1, yi = 0.2, ri = 5e-3, rj = 4e-3, delta = 1e-5, ang = 2.0;
  const double l = ri + rj - delta;
  const ContactGeometry g =
      disc_disc_geometry(xi, yi, 1.0, 2.0, 3.0, ri, 1.0 / 0.2, xi + l * std::cos(ang),
                         yi + l * std::sin(ang), -1.0, 0.5, -4.0, rj, 1.0 / 0.3, RollingLever::mean_radius);
  const double tol_x = 4 * eps * 0.3;  // absolute rounding of positions near 0.2 m
  EXPECT_NEAR(g.nx, std::cos(ang), 1e-12);
  EXPECT_NEAR(g.ny, std::sin(ang), 1e-12);
  EXPECT_NEAR(g.delta, delta, 4 * tol_x);
  EXPECT_NEAR(g.arm_i + g.arm_j, l, 4 * tol_x);
  EXPECT_EQ(g.dvx, -2.0);
  EXPECT_EQ(g.dvy, -1.5);
  EXPECT_NEAR(g.m_eff, 0.2 * 0.3 / 0.5, 4 * eps);
  EXPECT_EQ(g.lever, 0.5 * (ri + rj));
}

TEST(ContactLawGeometry, PrescribedDiscActsLikeWall) {
  // A disc with inv_mass = 0 (prescribed motion) has infinite mass: against it the effective mass
  // is the other disc's, as for a wall, and the dashpots stay finite; between two such discs it
  // is 0 (no dashpot).
  const ContactGeometry g = disc_disc_geometry(0.0, 0.0, 0.0, 0.0, 0.0, 5e-3, 0.0, 9.99e-3, 0.0,
                                               -0.1, 0.0, 0.0, 5e-3, 1.0 / 0.2, RollingLever::mean_radius);
  EXPECT_EQ(g.m_eff, 0.2);  // 1/(0 + 5), correctly rounded
  const ContactGeometry g2 = disc_disc_geometry(0.0, 0.0, 0.0, 0.0, 0.0, 5e-3, 1.0 / 0.2, 9.99e-3, 0.0,
                                                -0.1, 0.0, 0.0, 5e-3, 0.0, RollingLever::mean_radius);
  EXPECT_EQ(g2.m_eff, 0.2);
  const ContactGeometry g0 = disc_disc_geometry(0.0, 0.0, 0.0, 0.0, 0.0, 5e-3, 0.0, 9.99e-3, 0.0,
                                                -0.1, 0.0, 0.0, 5e-3, 0.0, RollingLever::mean_radius);
  EXPECT_EQ(g0.m_eff, 0.0);
  const ContactParams law = table1_law(0.0);
  ContactHistory h;
  const ContactResult c = contact_law(law, g, h, 1e-5);
  const double cn = 2.0 * law.damping_ratio * std::sqrt(0.2 * law.kn);
  EXPECT_NEAR(c.fn, law.kn * g.delta + cn * 0.1, 1e-9 * c.fn);
}

TEST(ContactLawBatch, ManyContactsAtOnceGiveTheBitsOfOneAtATime) {
  // contact_laws() (one law's constants set up once, WallContacts::apply's path) against
  // contact_law() contact by contact, over random frames that touch, slide, roll and open, for
  // every variant, through 50 steps of history
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t n = 64;
  for (const LawVariant v : {LawVariant::full, LawVariant::no_rolling, LawVariant::frictionless}) {
    ContactParams law = table1_law(5.0);
    if (v == LawVariant::frictionless) law.mu = 0.0, law.alpha = 0.0;
    if (v == LawVariant::no_rolling) law.alpha = 0.0;
    ASSERT_EQ(variant_for(law), v);
    std::vector<ContactHistory> one(n), many(n);
    std::vector<ContactResult> r(n);
    std::size_t sliding = 0, touching = 0;
    for (int step = 0; step < 50; ++step) {
      std::vector<ContactGeometry> g(n);
      for (std::size_t q = 0; q < n; ++q) {
        g[q] = frame_x(2e-5 * (u(rng) + 0.6), 5e-3, 4e-3, 0.1);
        g[q].dvx = 0.05 * u(rng);
        g[q].dvy = 100.0 * u(rng);  // m/s: a few steps of it reach the Coulomb limit
        g[q].omega_i = 50.0 * u(rng);
        g[q].omega_j = 50.0 * u(rng);
        g[q].lever = 4.5e-3;
      }
      contact_laws(law, v, n, g.data(), many.data(), r.data(), 1e-6);
      for (std::size_t q = 0; q < n; ++q) {
        const ContactResult e = dispatch_variant(v, [&]<LawVariant V>() { return contact_law<V>(law, g[q], one[q], 1e-6); });
        for (const auto& [a, b] : {std::pair{e.fn, r[q].fn}, {e.ft, r[q].ft}, {e.moment, r[q].moment},
                                   {e.torque_i, r[q].torque_i}, {e.torque_j, r[q].torque_j}, {e.en, r[q].en},
                                   {one[q].u_s, many[q].u_s}, {one[q].theta_r, many[q].theta_r}})
          ASSERT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b)) << "contact " << q << ", step " << step;
        ASSERT_EQ(e.touching, r[q].touching);
        ASSERT_EQ(e.sliding, r[q].sliding);
        ASSERT_EQ(e.rolling_slip, r[q].rolling_slip);
        sliding += r[q].sliding ? 1 : 0;
        touching += r[q].touching ? 1 : 0;
      }
    }
    EXPECT_GT(touching, 500u);
    EXPECT_GT(sliding, 50u);
  }
}

}  // namespace
}  // namespace mdem
