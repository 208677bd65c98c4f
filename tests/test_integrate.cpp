// Tests of the leapfrog integrator and the critical time step (kernels/include/mdem/integrate.hpp)
// through whole systems: conservation of linear and angular momentum to round-off in a closed
// system with friction and rolling resistance, conservation of energy without damping, the
// stability limit of the two-disc oscillator, and the critical step of a dense packing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "mdem/boundaries.hpp"
#include "mdem/contact_law.hpp"
#include "mdem/health.hpp"
#include "mdem/integrate.hpp"
#include "mdem/system.hpp"
#include "packing_support.hpp"

namespace mdem {
namespace {

using test::BoxSpec;
using test::make_box;
using test::Threads;

constexpr double eps = std::numeric_limits<double>::epsilon();
constexpr double inf_inertia() { return std::numeric_limits<double>::infinity(); }

void no_damping(ContactParams& c) {
  c.damping_ratio = 0.0;
  c.eta_r = 0.0;
}
void undamped(System& s) {
  no_damping(s.params.specimen);
  no_damping(s.params.boundary);
  for (WallSpec& w : s.walls) no_damping(w.law);
}

// Elastic energy (J per m): health.hpp's elastic_energy (contacts, walls and membrane links).

// One cycle, returning the leapfrog's energy at x^n: the elastic energy at x^n plus the kinetic
// energy in the form (1/2) m v^{n-1/2} . v^{n+1/2}, which the scheme conserves exactly for linear
// springs (x_{n+1} - 2 x_n + x_{n-1} = -h^2 w^2 x_n keeps v_{n+1/2}^2 + w^2 x_n x_{n+1}). The
// plain half-step kinetic energy would oscillate by O(w dt) around it.
// step_with_energy: packing_support.hpp
using test::Energy;
using test::step_with_energy;

std::size_t count_state(const System& s, std::uint8_t bit) {
  std::size_t n = 0;
  for (std::size_t c = 0; c < s.contacts.size(); ++c) n += (s.contacts.state[c] & bit) ? 1 : 0;
  return n;
}

// ---------------------------------------------------------------------------------------------
// momentum

TEST(IntegrateConservation, MomentumAndAngularMomentumToRoundOff) {
  // A closed system: no walls, no damping, friction mu = 0.49 and rolling resistance alpha = 1
  // (k_r = 700 N m/rad). 64 discs with gaps of 1 mm on a lattice, random velocities and spins,
  // colliding, sliding and rolling for 2e4 cycles.
  //
  // Exact in real arithmetic: every contact adds +f to j and -f to i, so sum F = 0; and with the
  // arms a = r - delta/2 (a_i + a_j = l), (x_j - x_i) x f + tau_i + tau_j = l T - (a_i + a_j) T = 0.
  // The leapfrog keeps P = sum m v^{n+1/2} and L = sum m x^{n+1} x v^{n+1/2} + I w^{n+1/2}
  // exactly: x^{n+1} x v^{n+1/2} = x^n x v^{n+1/2}, and the change of v is dt F/m.
  // Round-off per cycle: at most a few roundings per disc in v, x and w (relative eps) and up to
  // Z (<= 6) in the force sums; 16 eps times the magnitudes below, summed over the cycles (a
  // worst-case bound: independent roundings grow like sqrt(cycles) only).
  const Threads one(1);
  BoxSpec spec;
  spec.nx = 8;
  spec.ny = 8;
  spec.r_max = 5e-3;
  spec.spread = 1e-3;
  spec.squeeze = -1e-3;
  spec.v_rand = 0.5;
  spec.w_rand = 50.0;
  spec.alpha = 1.0;
  spec.seed = 12;
  System s = make_box(spec);
  s.walls.clear();
  undamped(s);
  s.params.dt = 5e-6;
  const Particles& p = s.particles;
  // an inward drift on top of the random velocities: a crowd of collisions
  for (std::size_t k = 0; k < p.size(); ++k) {
    s.particles.vx[k] += -10.0 * (p.x[k] - 0.04);
    s.particles.vy[k] += -10.0 * (p.y[k] - 0.035);
  }
  auto momentum = [&](double& px, double& py, double& lz, double& scale_p, double& scale_l) {
    px = py = lz = scale_p = scale_l = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double m = 1.0 / p.inv_mass[k], i = 1.0 / p.inv_inertia[k];
      px += m * p.vx[k];
      py += m * p.vy[k];
      lz += m * (p.x[k] * p.vy[k] - p.y[k] * p.vx[k]) + i * p.omega[k];
      scale_p += m * std::hypot(p.vx[k], p.vy[k]);
      scale_l += m * std::hypot(p.x[k], p.y[k]) * std::hypot(p.vx[k], p.vy[k]) + i * std::abs(p.omega[k]);
    }
  };
  double px0, py0, lz0, sp, sl;
  momentum(px0, py0, lz0, sp, sl);
  // the sums themselves: N roundings of terms of that size
  double tol_p = 2.0 * static_cast<double>(p.size()) * eps * sp;
  double tol_l = 2.0 * static_cast<double>(p.size()) * eps * sl;
  ASSERT_GT(std::abs(lz0), 1e3 * tol_l);  // a non-trivial angular momentum to keep
  std::size_t slid = 0, rolled = 0, contacts = 0;
  double max_moment = 0.0, bare_arm_error = 0.0;
  double rw_p = 0.0, rw_l = 0.0;  // squares of the per-cycle bounds: for the random-walk growth
  const int cycles = 20000;
  for (int n = 0; n < cycles; ++n) {
    s.compute_forces();
    // per-disc sums of |f| and |torque| over its contacts, for the round-off bound
    std::vector<double> fabs(p.size(), 0.0), tabs(p.size(), 0.0);
    const ContactList& cl = s.contacts;
    for (std::size_t c = 0; c < cl.size(); ++c) {
      const double f = std::hypot(cl.fx[c], cl.fy[c]);
      fabs[cl.i[c]] += f;
      fabs[cl.j[c]] += f;
      tabs[cl.i[c]] += std::abs(cl.torque_i(c));
      tabs[cl.j[c]] += std::abs(cl.torque_j(c));
      max_moment = std::max(max_moment, std::abs(cl.moment[c]));
      if (cl.state[c] & ContactState::touching) {
        const double delta = p.radius[cl.i[c]] + p.radius[cl.j[c]] -
                             std::hypot(p.x[cl.j[c]] - p.x[cl.i[c]], p.y[cl.j[c]] - p.y[cl.i[c]]);
        bare_arm_error += s.params.dt * delta * std::abs(cl.ft[c]);
      }
    }
    slid += count_state(s, ContactState::sliding);
    rolled += count_state(s, ContactState::rolling_slip);
    contacts += count_state(s, ContactState::touching);
    s.integrate();
    double px, py, lz;
    momentum(px, py, lz, sp, sl);
    double step_p = sp, step_l = sl;
    for (std::size_t k = 0; k < p.size(); ++k) {
      step_p += s.params.dt * fabs[k];
      step_l += s.params.dt * (std::hypot(p.x[k], p.y[k]) * fabs[k] + tabs[k]);
    }
    tol_p += 16.0 * eps * step_p;
    tol_l += 16.0 * eps * step_l;
    rw_p += (16.0 * eps * step_p) * (16.0 * eps * step_p);
    rw_l += (16.0 * eps * step_l) * (16.0 * eps * step_l);
    if (n % 1000 == 999) {
      ASSERT_NEAR(px, px0, tol_p) << "cycle " << n + 1;
      ASSERT_NEAR(py, py0, tol_p) << "cycle " << n + 1;
      ASSERT_NEAR(lz, lz0, tol_l) << "cycle " << n + 1;
    }
  }
  // what happened: many contacts, sliding, rolling at its cap, real moments
  EXPECT_GT(contacts, 3000u);  // contact-cycles
  EXPECT_GT(slid, 500u);
  EXPECT_GT(rolled, 200u);
  EXPECT_GT(max_moment, 0.1);  // N m
  // and the tolerance is tight: the bare radii as torque arms would break L by up to
  // dt delta |T| per contact and cycle; summed over the run that is 1e3 times the bound and more
  EXPECT_LT(tol_l, 1e-3 * bare_arm_error);
  double px, py, lz;
  momentum(px, py, lz, sp, sl);
  std::printf("after %d cycles: |dP| %.3g (bound %.3g) kg m/s, |dL| %.3g (bound %.3g) J s, L0 %.3g\n",
              cycles, std::hypot(px - px0, py - py0), tol_p, std::abs(lz - lz0), tol_l, lz0);
  // round-to-nearest errors are unbiased and independent from cycle to cycle: they add like a
  // random walk, sqrt(sum of squares) of the per-cycle bounds (plus the two sums themselves)
  EXPECT_LT(std::abs(px - px0), std::sqrt(rw_p) + 4.0 * static_cast<double>(p.size()) * eps * sp);
  EXPECT_LT(std::abs(lz - lz0), std::sqrt(rw_l) + 4.0 * static_cast<double>(p.size()) * eps * sl);
}

// ---------------------------------------------------------------------------------------------
// energy

// A dense packing of equal discs (triangular lattice, every neighbour pair and the walls
// overlapping by 20 um), first brought to rest with the contact dashpots, then set vibrating with
// small random velocities (1 mm/s, 0.3 rad/s): amplitudes of 1e-8 m, far below the overlaps,
// so no contact opens, none slides or rolls at its cap, and the springs act as linear springs.
System vibrating_lattice(double mu, double alpha, unsigned seed) {
  BoxSpec spec;
  spec.nx = 8;
  spec.ny = 8;
  spec.spread = 0.0;
  spec.squeeze = 2e-5;
  spec.v_rand = 0.0;
  spec.w_rand = 0.0;
  spec.alpha = alpha;
  spec.seed = seed;
  System s = make_box(spec);
  s.params.specimen.mu = mu;
  for (WallSpec& w : s.walls) w.law.mu = mu;
  for (int n = 0; n < 20000; ++n) s.step();  // relax with zeta = 0.05
  undamped(s);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    s.particles.vx[k] += 1e-3 * u(rng);
    s.particles.vy[k] += 1e-3 * u(rng);
    s.particles.omega[k] += 0.3 * u(rng);
  }
  return s;
}

struct EnergyRun {
  double e0, k0;            // J: initial total and kinetic energy
  double max_dev;           // J: largest |E - E0|
  double drift;             // J: E at the end - E0
  std::size_t min_touching, max_touching, slid, rolled;
};
EnergyRun run_energy(System& s, long cycles) {
  EnergyRun r{};
  r.min_touching = std::numeric_limits<std::size_t>::max();
  for (long n = 0; n < cycles; ++n) {
    const Energy e = step_with_energy(s);
    if (n == 0) {
      r.e0 = e.total;
      r.k0 = e.kinetic;
    }
    r.max_dev = std::max(r.max_dev, std::abs(e.total - r.e0));
    r.drift = e.total - r.e0;
    const std::size_t t = count_state(s, ContactState::touching);
    r.min_touching = std::min(r.min_touching, t);
    r.max_touching = std::max(r.max_touching, t);
    r.slid += count_state(s, ContactState::sliding) - (s.params.specimen.mu == 0.0 ? t : 0);
    r.rolled += count_state(s, ContactState::rolling_slip);
  }
  return r;
}

TEST(IntegrateConservation, EnergyOfVibratingFrictionlessPackingHasNoDrift) {
  // Normal springs only (mu = 0, alpha = 0): the forces derive from a potential of the
  // positions and the leapfrog conserves its modified energy exactly for linear springs. What
  // is left comes from the geometry of the contacts (n turns with the motion: relative
  // nonlinearity A/l, amplitude A ~ v/w = 1e-3/4e4 m over the spacing l = 1e-2 m, i.e. 2.5e-6),
  // entering with (w dt)^2 <= 4, and from rounding (overlaps recovered from positions of 0.1 m:
  // eps 0.1 m k_n delta per contact, 1e-14 J). Bound: 10 (A/l) 4 E_vib = 1e-4 E_vib, against a
  // drift of percents with friction (next test). 1e5 cycles at 0.9 of the critical step.
  const Threads one(1);
  System s = vibrating_lattice(0.0, 0.0, 3);
  const double dt_crit = critical_time_step(s.params.specimen, s.particles, false);
  s.params.dt = 0.9 * dt_crit;
  const long cycles = 100000;
  const EnergyRun r = run_energy(s, cycles);
  ASSERT_EQ(r.min_touching, r.max_touching);  // no contact opened or closed: the premise
  ASSERT_GT(r.min_touching, 150u);
  std::printf("frictionless lattice: E0 %.6g J, vibration %.3g J, max |E - E0| %.3g J\n", r.e0,
              r.k0, r.max_dev);
  EXPECT_LT(r.max_dev, 1e-4 * r.k0);
}

TEST(IntegrateConservation, EnergyOfStuckFrictionalRollingPackingBounded) {
  // All three springs (mu = 10, alpha = 1000: nothing slides, nothing rolls at its cap, no
  // contact opens, so nothing dissipates). In continuous time the contact forces conserve
  // E = kinetic + sum (k_n delta^2 + k_s u_s^2 + k_r theta_r^2)/2 exactly (their power is
  // N v_n + T v_t + M w_r). The incremental shear spring, though, depends on the path (u_s is
  // not a function of the positions, and its increment v_t^{n-1/2} dt is taken with the normal
  // and the arms of x^n, not of the middle of the step), so the leapfrog has no exactly
  // conserved energy: it drifts slowly, with either sign. Measured over 1e5 cycles at the
  // Table 1 step dt = 1e-5 s (0.31 of the critical step), six seeds: 0.02 % to 1.1 % of the
  // vibrational energy; with mu = 0 (the test above) or the rolling spring alone, 1e-5 %.
  // Asserted: below 5 %.
  const Threads one(1);
  for (const unsigned seed : {3u}) {
    System s = vibrating_lattice(10.0, 1000.0, seed);
    s.params.dt = 1.0e-5;
    ASSERT_LT(s.params.dt, 0.35 * critical_time_step(s.params.specimen, s.particles, true));
    const EnergyRun r = run_energy(s, 100000);
    ASSERT_EQ(r.min_touching, r.max_touching);
    ASSERT_EQ(r.slid, 0u);
    ASSERT_EQ(r.rolled, 0u);
    std::printf("stuck lattice (seed %u): vibration %.3g J, max |E - E0| %.3g J\n", seed, r.k0,
                r.max_dev);
    EXPECT_LT(r.max_dev, 0.05 * r.k0);
  }
}

TEST(IntegrateConservation, EnergyOfFrictionlessCollisionsStaysBounded) {
  // A frictionless, undamped gas of 64 discs in a box (walls frictionless too), 1e5 cycles at
  // dt = 1e-6 s: about 1200 collisions. Between collisions the energy is exact; a collision,
  // whose force has a kink at delta = 0, leaves an error of about (w dt)^2/4 of its energy
  // (two-disc collision: 1 - e = 0.125 (w dt)^2 at w dt = 3e-4, see test_contact_law), of
  // either sign with the phase at which it starts. Estimate: sqrt(N_coll) (w dt)^2/4 times the
  // mean energy of a collision, 2 E/N_discs; asserted: below 4 times that.
  const Threads one(1);
  BoxSpec spec;
  spec.nx = 8;
  spec.ny = 8;
  spec.spread = 1e-3;
  spec.squeeze = -2e-3;  // gaps of 2 to 4 mm
  spec.v_rand = 1.0;
  spec.w_rand = 0.0;
  spec.alpha = 0.0;
  spec.seed = 1;
  System s = make_box(spec);
  s.params.specimen.mu = 0.0;
  s.params.boundary.mu = 0.0;
  for (WallSpec& w : s.walls) w.law.mu = 0.0;
  undamped(s);
  s.params.dt = 1e-6;
  const long cycles = 100000;
  std::size_t collisions = 0, touching_before = 0;
  double e0 = 0.0, max_dev = 0.0;
  for (long n = 0; n < cycles; ++n) {
    const Energy e = step_with_energy(s);
    if (n == 0) e0 = e.total;
    max_dev = std::max(max_dev, std::abs(e.total - e0));
    const std::size_t t = count_state(s, ContactState::touching);
    if (t > touching_before) collisions += t - touching_before;
    touching_before = t;
  }
  double m_min = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < s.particles.size(); ++k) m_min = std::min(m_min, s.particles.mass(k));
  const double w = std::sqrt(2.0 * s.params.specimen.kn / m_min);  // rad/s, fastest pair
  const double wdt2 = (w * s.params.dt) * (w * s.params.dt);
  const double estimate = std::sqrt(static_cast<double>(collisions)) * 0.25 * wdt2 * 2.0 * e0 /
                          static_cast<double>(s.particles.size());
  std::printf("frictionless gas: %zu collisions, max |E - E0|/E0 %.3g, estimate %.3g\n", collisions,
              max_dev / e0, estimate / e0);
  EXPECT_GT(collisions, 800u);
  EXPECT_LT(max_dev, 4.0 * estimate);
}

// ---------------------------------------------------------------------------------------------
// critical time step

TEST(IntegrateCriticalStep, MatchesTheDocumentedFormula) {
  // Per block, h_max is the positive root of l_k h^2 + 2 l_c h = 4 (the leapfrog with its dashpot
  // half a step late): (sqrt(l_c^2 + 4 l_k) - l_c)/l_k, with l_k = 2 Z k/m, l_c = 2 Z c/m and the
  // dashpots c = 2 zeta sqrt((m/2) k) (translation: k_n, c_n; rotation: k_r + k_s r^2,
  // eta_r + c_s r^2 over I).
  auto root = [](double l_k, double l_c) { return (std::sqrt(l_c * l_c + 4.0 * l_k) - l_c) / l_k; };
  for (const bool damped : {false, true}) {
    ContactParams c = table1_law(0.0);  // Table 1
    if (!damped) no_damping(c);
    const double r = 4e-3, m = disc_mass(r, 2600.0), inertia = 0.5 * m * r * r;
    const double cn = 2.0 * c.damping_ratio * std::sqrt(0.5 * m * c.kn);
    const double cs = 2.0 * c.damping_ratio * std::sqrt(0.5 * m * c.ks);
    for (const int z : {1, 2, 4, 6}) {
      for (const bool rolling : {false, true}) {
        const double t_trans = root(2.0 * z * c.kn / m, 2.0 * z * cn / m);
        const double t_rot = root(2.0 * z * ((rolling ? c.kr : 0.0) + c.ks * r * r) / inertia,
                                  2.0 * z * ((rolling ? c.eta_r : 0.0) + cs * r * r) / inertia);
        EXPECT_NEAR(critical_time_step(c, m, inertia, r, rolling, z), std::min(t_trans, t_rot),
                    64 * eps * std::min(t_trans, t_rot))
            << "Z " << z << " rolling " << rolling << " damped " << damped;
        if (!damped) {  // without dashpots: 2 min( sqrt(m/(2 Z k_n)), sqrt(I/(2 Z (k_r + k_s r^2))) )
          const double plain = 2.0 * std::min(std::sqrt(m / (2.0 * z * c.kn)),
                                              std::sqrt(inertia / (2.0 * z * ((rolling ? c.kr : 0.0) + c.ks * r * r))));
          EXPECT_NEAR(critical_time_step(c, m, inertia, r, rolling, z), plain, 4 * eps * plain);
        }
      }
    }
  }
  // Table 1 numbers for the 4 mm disc, Z = 4. Without dashpots: translation 2 sqrt(m/(8 k_n)) =
  // 2.5563e-5 s, rotation with rolling 2 sqrt(I/(8 (700 + 160))) = 2.4655e-5 s. With them (zeta =
  // 0.05, eta_r = 1e-2 N m s/rad): translation 2.3134e-5 s, rotation with rolling 1.4802e-5 s (the
  // rolling dashpot: a damping ratio of 0.26 for a pair of 4 mm discs), 1.48 x the paper's 1e-5 s.
  ContactParams c = table1_law(0.0);
  const double r = 4e-3, m = disc_mass(r, 2600.0), inertia = 0.5 * m * r * r;
  EXPECT_NEAR(critical_time_step(c, m, inertia, r, true, 4), 1.4802e-5, 0.0001e-5);
  EXPECT_NEAR(critical_time_step(c, m, inertia, r, false, 4), 2.3134e-5, 0.0001e-5);
  ContactParams plain = c;
  no_damping(plain);
  EXPECT_NEAR(critical_time_step(plain, m, inertia, r, true, 4), 2.4655e-5, 0.0001e-5);
  EXPECT_NEAR(critical_time_step(plain, m, inertia, r, false, 4), 2.5563e-5, 0.0001e-5);
  // no shear and no rolling stiffness: translation only
  ContactParams no_rot = plain;
  no_rot.ks = 0.0;
  EXPECT_NEAR(critical_time_step(no_rot, m, inertia, r, false, 4), 2.0 * std::sqrt(m / (8.0 * c.kn)),
              4 * eps * 2.0 * std::sqrt(m / (8.0 * c.kn)));
  // a prescribed translation (infinite mass) leaves the rotation, with the shear dashpot of a disc
  // of that inertia, finite
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(critical_time_step(c, inf, inertia, r, true, 4), critical_time_step(c, m, inertia, r, true, 4));
  EXPECT_EQ(critical_time_step(c, inf, inf, r, true, 4), inf);
}

// A disc's mix of neighbours: disc contacts (2 k/m a contact, the dashpots with m/2), rigid walls
// (k/m: the wall neither moves nor turns; dashpots with the whole mass) and membrane links (2 k/m a
// link, dashpot with m/2), each against the hand-written root of l_k h^2 + 2 l_c h = 4.
TEST(IntegrateCriticalStep, WallsAndLinksAddToTheBlocksTheyLoad) {
  auto root = [](double l_k, double l_c) { return (std::sqrt(l_c * l_c + 4.0 * l_k) - l_c) / l_k; };
  const ContactParams c = table1_law(5.0);
  const double r = 4e-3, m = disc_mass(r, 2600.0), inertia = 0.5 * m * r * r;
  auto disc = [&](double mass, double inertia_, double radius) {
    DiscStepSums s;
    s.mass = mass, s.inertia = inertia_, s.radius = radius;
    return s;
  };
  // disc contacts alone: critical_time_step, bit for bit
  for (const int z : {1, 4, 6})
    for (const bool rolling : {false, true})
      EXPECT_EQ(disc(m, inertia, r).add_disc_contacts(c, rolling, z).step(),
                critical_time_step(c, m, inertia, r, rolling, z));
  // one wall contact: translation k_n/m with c_n = 2 zeta sqrt(m k_n); rotation (k_r + k_s r^2)/I
  // with eta_r + 2 zeta sqrt(m k_s) r^2
  const DiscStepSums wall = disc(m, inertia, r).add_wall_contacts(c, true, 1);
  const double cn_w = 2 * c.damping_ratio * std::sqrt(m * c.kn), cs_w = 2 * c.damping_ratio * std::sqrt(m * c.ks);
  EXPECT_NEAR(wall.translation_step(), root(c.kn / m, cn_w / m), 64 * eps * root(c.kn / m, cn_w / m));
  const double t_rot = root((c.kr + c.ks * r * r) / inertia, (c.eta_r + cs_w * r * r) / inertia);
  EXPECT_NEAR(wall.rotation_step(), t_rot, 64 * eps * t_rot);
  // without its rolling element the wall adds k_s r^2 only
  const double t_rot0 = root(c.ks * r * r / inertia, cs_w * r * r / inertia);
  EXPECT_NEAR(disc(m, inertia, r).add_wall_contacts(c, false, 1).rotation_step(), t_rot0, 64 * eps * t_rot0);
  // a chain disc between two links of k = 1e10 N/m, undamped: 2/sqrt(4 k/m) = sqrt(m/k); damped
  // (zeta 0.05, c = 2 zeta sqrt((m/2) k)): the root with l_c = 4 c/m
  const double mm = disc_mass(8e-3, 2600.0), k = 1e10;
  EXPECT_NEAR(disc(mm, inf_inertia(), 8e-3).add_links(k, 0.0, 2).step(), std::sqrt(mm / k), 8 * eps * std::sqrt(mm / k));
  const double cl = 2 * 0.05 * std::sqrt(0.5 * mm * k);
  EXPECT_NEAR(disc(mm, inf_inertia(), 8e-3).add_links(k, 0.05, 2).step(), root(4 * k / mm, 4 * cl / mm),
              64 * eps * root(4 * k / mm, 4 * cl / mm));
  // the sums add: links and contacts together allow less than either
  const DiscStepSums both = disc(mm, inf_inertia(), 8e-3).add_links(k, 0.0, 2).add_disc_contacts(c, false, 4);
  EXPECT_LT(both.translation_step(), std::sqrt(mm / k));
}

// The bound of the links is the chain's own stability limit: an undamped chain of 64 discs linked
// in a line (linear links, no contacts), nudged at random, stays bounded at 0.98 of
// DiscStepSums' link bound sqrt(m/k) and blows up at 1.02 (its highest mode, w = 2 sqrt(k/m)
// cos(pi/128), grows by 1.49 a step there).
TEST(IntegrateCriticalStep, AChainOfLinksDivergesJustAboveItsBound) {
  const double r = 8e-3, k = 1e10;
  auto run = [&](double factor) {
    Particles p;
    MembraneChain chain;
    for (int q = 0; q < 64; ++q)
      chain.ids.push_back(p.add(2.0 * r * q, 0.0, r, 2600.0, Group::membrane_left, q));
    chain.k_link = k;
    chain.tension_only = false;
    chain.reset_rest_lengths(p);
    DiscStepSums s;
    s.mass = 1.0 / p.inv_mass[0], s.inertia = 1.0 / p.inv_inertia[0], s.radius = r;
    const double dt = factor * s.add_links(k, 0.0, 2).translation_step();
    EXPECT_NEAR(dt / factor, std::sqrt(s.mass / k), 1e-12 * dt);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> nudge(-1e-6, 1e-6);
    for (std::size_t q = 0; q < p.size(); ++q) p.x[q] += nudge(rng);
    double worst = 0.0;
    for (int step = 0; step < 400; ++step) {
      std::fill(p.fx.begin(), p.fx.end(), 0.0);
      std::fill(p.fy.begin(), p.fy.end(), 0.0);
      std::fill(p.torque.begin(), p.torque.end(), 0.0);
      chain.apply(p);
      leapfrog(p, dt, 0.0);
      for (std::size_t q = 0; q < p.size(); ++q) worst = std::max(worst, std::abs(p.x[q] - 2.0 * r * p.id[q]));
    }
    return worst;
  };
  EXPECT_LT(run(0.98), 1e-4);   // bounded: within 100 x the nudges
  EXPECT_GT(run(1.02), 1.0);    // 1e6 x the nudges and growing
}

TEST(IntegrateCriticalStep, SetOfDiscsTakesTheWorstDisc) {
  const ContactParams c = table1_law(0.0);
  Particles p;
  for (const double r : {6e-3, 4e-3, 5e-3}) p.add(0.0, 0.0, r, 2600.0);
  const double m4 = disc_mass(4e-3, 2600.0);
  EXPECT_EQ(critical_time_step(c, p, true), critical_time_step(c, m4, 0.5 * m4 * 16e-6, 4e-3, true));
  // a prescribed disc (inverse mass and inertia 0) does not limit the step, however small
  p.add(0.0, 0.0, 1e-3, 2600.0);
  p.inv_mass.back() = 0.0;
  p.inv_inertia.back() = 0.0;
  EXPECT_EQ(critical_time_step(c, p, true), critical_time_step(c, m4, 0.5 * m4 * 16e-6, 4e-3, true));
  // a light large disc (a membrane disc of low density): its inertia is the smallest, and its
  // rotational stiffness is that of its own radius, k_r + k_s (8 mm)^2, not of the 4 mm disc
  p.add(0.0, 0.0, 8e-3, 100.0, Group::membrane_left, 0);
  const double m8 = disc_mass(8e-3, 100.0), i8 = 0.5 * m8 * 64e-6;
  const double expected = std::min(critical_time_step(c, m4, 0.5 * m4 * 16e-6, 4e-3, true),
                                   critical_time_step(c, m8, i8, 8e-3, true));
  EXPECT_EQ(critical_time_step(c, p, true), expected);
  EXPECT_LT(expected, critical_time_step(c, m4, 0.5 * m4 * 16e-6, 4e-3, true));  // it matters
}

// Two discs pressed together by constant external forces +-F0: a linear oscillator of the
// overlap about delta0 = F0/k_n with w^2 = k_n/m_eff = 2 k_n/m. Leapfrog from delta = delta0 with
// relative speed u0 gives delta_n - delta0 = A sin(n theta), cos(theta) = 1 - (w dt)^2/2, so
// A = u0/(w sqrt(1 - (w dt/2)^2)) while w dt < 2, and growth by |lambda| > 1 per step beyond.
double oscillator_amplitude(double dt_factor, int steps, double& amplitude_bound) {
  const Threads one(1);
  ContactParams law = table1_law(0.0);
  law.damping_ratio = 0.0;
  law.eta_r = 0.0;
  const double r = 5e-3, rho = 2600.0, m = disc_mass(r, rho);
  const double dt_crit = critical_time_step(law, m, 0.5 * m * r * r, r, false, 1);
  const double w = std::sqrt(2.0 * law.kn / m);
  EXPECT_NEAR(dt_crit, 2.0 / w, 4 * eps * dt_crit);  // Z = 1 is exactly the pair's 2/w
  const double dt = dt_factor * dt_crit;
  const double f0 = 1000.0, delta0 = f0 / law.kn;  // N, m
  const double u0 = 1e-3 * delta0 * w;             // amplitude about 1e-3 delta0
  amplitude_bound = dt_factor < 1.0 ? u0 / (w * std::sqrt(1.0 - 0.25 * (w * dt) * (w * dt))) : 0.0;
  Particles p;
  p.add(0.0, 0.0, r, rho);
  p.add(2.0 * r - delta0, 0.0, r, rho);
  p.vx[0] = 0.5 * u0;  // approaching: the overlap grows at u0
  p.vx[1] = -0.5 * u0;
  ContactHistory h;
  double max_dev = 0.0;
  for (int n = 0; n < steps; ++n) {
    const ContactGeometry g = disc_disc_geometry(p.x[0], p.y[0], p.vx[0], p.vy[0], p.omega[0], r,
                                                 p.inv_mass[0], p.x[1], p.y[1], p.vx[1], p.vy[1],
                                                 p.omega[1], r, p.inv_mass[1], law.lever);
    max_dev = std::max(max_dev, std::abs(g.delta - delta0));
    if (!(g.delta > 0.0)) break;  // grown past delta0: the contact opened
    const ContactResult c = contact_law(law, g, h, dt);
    p.fx[1] = c.fn * g.nx - f0;
    p.fx[0] = -c.fn * g.nx + f0;
    p.fy[0] = p.fy[1] = 0.0;
    p.torque[0] = p.torque[1] = 0.0;
    leapfrog(p, dt, 0.0);
  }
  return max_dev;
}

TEST(IntegrateCriticalStep, TwoDiscOscillatorStableJustBelowUnstableJustAbove) {
  for (const double f : {0.6, 0.9, 0.99}) {  // (not 0.5: w dt = 1 gives theta = pi/3, samples
                                             // of sin(n theta) that never come near 1)
    double bound = 0.0;
    const double a = oscillator_amplitude(f, 20000, bound);
    // the samples of A sin(n theta) come within a fraction of A of the peak; the overlap is
    // recovered from positions to eps x 1 cm, 2e-18 m against A ~ 1e-8 m
    EXPECT_LE(a, bound * (1.0 + 1e-6)) << "dt = " << f << " dt_crit";
    EXPECT_GE(a, bound * 0.99) << "dt = " << f << " dt_crit";
  }
  for (const double f : {1.01, 1.05}) {
    double unused = 0.0;
    // |lambda| = 1.15 per step at 1.01: a 1e4-fold growth within 100 steps
    const double a = oscillator_amplitude(f, 300, unused);
    double stable_bound = 0.0;
    oscillator_amplitude(0.99, 1, stable_bound);
    EXPECT_GT(a, 100.0 * stable_bound) << "dt = " << f << " dt_crit";
  }
}

TEST(IntegrateCriticalStep, GershgorinBoundIsConservativeForDensePacking) {
  // The dense vibrating lattice of the energy tests (interior coordination 6, walls; all three
  // springs, nothing slipping) with the default bound (Z = 4): at 0.9 of it the energy stays
  // within half the vibrational energy (the slow drift of the test above is larger at this step:
  // measured 2 % to 17 % over 1e5 cycles); an unstable step grows it by orders of magnitude, as
  // at 1.3 of the bound: conservative, but not by much (measured limit between 1.1 and 1.2).
  const Threads one(1);
  System stable = vibrating_lattice(10.0, 1000.0, 4);
  System unstable = stable;
  const double dt_crit = critical_time_step(stable.params.specimen, stable.particles, true);
  stable.params.dt = 0.9 * dt_crit;
  unstable.params.dt = 1.3 * dt_crit;
  const EnergyRun rs = run_energy(stable, 30000);
  EXPECT_LT(rs.max_dev, 0.5 * rs.k0);
  EXPECT_EQ(rs.min_touching, rs.max_touching);
  double e0 = 0.0, e_max = 0.0;
  for (int n = 0; n < 3000; ++n) {
    const Energy e = step_with_energy(unstable);
    if (n == 0) e0 = e.total;
    e_max = std::max(e_max, std::abs(e.total - e0));
    if (e_max > 1e3 * rs.k0) break;
  }
  EXPECT_GT(e_max, 1e3 * rs.k0);
}

}  // namespace
}  // namespace mdem
