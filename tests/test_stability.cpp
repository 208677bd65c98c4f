// Numerical stability on hard cases (issue 6): time steps at and above the critical one, a
// head-on impact at high speed with a large overlap, polydispersity 1:10, a stiff rolling spring
// and the rolling dashpot, static equilibrium to round-off, a membrane under large bulging, discs
// created overlapping; the health checks (first non-finite value, energy blow-up) and the kernel
// variants against the general law. SI units, t = 1 m. Every expectation is analytic or
// independent of the code under test; the numbers measured are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "mdem/biaxial/measures.hpp"
#include "mdem/biaxial/membranes.hpp"
#include "mdem/biaxial/pair_classes.hpp"
#include "mdem/biaxial/platens.hpp"
#include "mdem/biaxial/servo.hpp"
#include "mdem/biaxial/specimen.hpp"
#include "mdem/contact_law.hpp"
#include "mdem/health.hpp"
#include "mdem/integrate.hpp"
#include "mdem/system.hpp"
#include "packing_support.hpp"

namespace mdem {
namespace {

using test::BoxSpec;
using test::make_box;
using test::same_bits;
using test::table1;
using test::Threads;

constexpr double eps = std::numeric_limits<double>::epsilon();
constexpr double pi = std::numbers::pi;

ContactParams undamped(ContactParams c) {
  c.damping_ratio = 0.0;
  c.eta_r = 0.0;
  return c;
}
void make_undamped(System& s) {
  s.params.specimen = undamped(s.params.specimen);
  s.params.boundary = undamped(s.params.boundary);
  for (WallSpec& w : s.walls) w.law = undamped(w.law);
}
// The bound as it was before the dashpots were counted: the same Gershgorin bound of the springs.
double spring_only_bound(const ContactParams& c, const Particles& p, bool rolling) {
  return critical_time_step(undamped(c), p, rolling);
}

// The leapfrog's energy at x^n (elastic at x^n plus (1/2) m v^{n-1/2} . v^{n+1/2}): packing_support.hpp
double step_with_energy(System& s) { return test::step_with_energy(s).total; }

std::size_t touching(const System& s) { return s.contacts.touching_count(0, s.contacts.size()); }

std::size_t sliding_or_rolling(const System& s) {
  std::size_t n = 0;
  for (std::size_t c = 0; c < s.contacts.size(); ++c)
    n += (s.contacts.state[c] & (ContactState::sliding | ContactState::rolling_slip)) ? 1 : 0;
  return n;
}

void kick(System& s, double v, double w, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    s.particles.vx[k] += v * u(rng);
    s.particles.vy[k] += v * u(rng);
    s.particles.omega[k] += w * u(rng);
  }
}

// A dense random packing: discs placed at random at 0.8 of their radii (random sequential
// addition, seeded), grown to full size in the rigid frame, then compacted by the four walls under
// servo control to p0, frictionless, with Cundall local damping 0.7 (the app's preparation, in
// short). Walls stopped at the end; the law is Table 1 with the given friction and alpha.
struct PackSpec {
  std::size_t count = 200;
  std::vector<double> radii = {4e-3, 5e-3, 6e-3};  // m
  std::vector<double> fractions = {1, 1, 1};
  double solid = 0.80;     // -, solid fraction of the frame at full size
  double aspect = 1.0;     // -, frame height / width
  double p0 = 1.32e5;      // Pa
  int growth = 4000, compact = 8000;  // cycles
  double dt = 1e-5;        // s
  std::uint64_t seed = 1;
};
System compacted_packing(const PackSpec& ps, const std::function<void(const System&)>& after_forces = {}) {
  SpecimenSpec sp = specimen_spec(test::table1_scene());
  sp.count = ps.count;
  sp.radii = ps.radii;
  sp.fractions = ps.fractions;
  sp.seed = ps.seed;
  sp.initial_scale = 0.8;
  const auto counts = radius_counts(sp);
  double area = 0.0;
  for (std::size_t k = 0; k < counts.size(); ++k)
    area += static_cast<double>(counts[k]) * pi * ps.radii[k] * ps.radii[k];
  sp.width = std::sqrt(area / ps.solid / ps.aspect);
  sp.height = ps.aspect * sp.width;
  const DiscSet d = random_discs(sp);
  System s = test::table1_system();
  for (std::size_t k = 0; k < d.r.size(); ++k) s.particles.add(d.x[k], d.y[k], d.r[k], 2600.0);
  ContactParams prep = table1(0.0);
  prep.mu = 0.0;
  s.params.specimen = prep;
  s.params.boundary = prep;
  s.params.pairs = biaxial_pair_classes();
  s.params.dt = ps.dt;
  s.params.local_damping = 0.7;
  s.walls = frame_walls(sp.width, sp.height, prep, prep);
  const double r_max = *std::max_element(ps.radii.begin(), ps.radii.end());
  double scale = 0.8;
  for (int c = 1; c <= ps.growth; ++c) {
    const double next = 0.8 + 0.2 * c / ps.growth;
    for (std::size_t k = 0; k < s.particles.size(); ++k) s.particles.radius[k] = next * d.r[s.particles.id[k]];
    s.note_radius_growth((next - scale) * r_max);
    scale = next;
    s.compute_forces();
    if (after_forces) after_forces(s);
    s.integrate();
  }
  for (int c = 0; c < ps.compact; ++c) {
    s.compute_forces();
    if (after_forces) after_forces(s);
    servo_walls(s, true, ps.p0, 0.5, 0.05);
    s.integrate();
  }
  for (WallSpec& w : s.walls) w.wall.vx = w.wall.vy = 0.0;
  return s;
}
void set_law(System& s, const ContactParams& law, double mu_wall) {
  s.params.specimen = law;
  s.params.boundary = table1(0.0);
  s.params.boundary.mu = 0.0;
  for (WallSpec& w : s.walls) {
    w.law = table1(0.0);
    w.law.mu = mu_wall;
  }
}

// =============================================================================================
// health checks

TEST(StabilityHealth, FirstNonFiniteNamesTheLowestIdWhateverTheArrayOrder) {
  Particles p;
  for (int k = 0; k < 6; ++k) p.add(0.01 * k, 0.0, 4e-3, 2600.0);
  EXPECT_FALSE(first_non_finite(p));
  EXPECT_EQ(first_non_finite(p).message(), "all values finite");
  p.torque[p.index_of[4]] = std::numeric_limits<double>::infinity();
  p.vy[p.index_of[2]] = std::numeric_limits<double>::quiet_NaN();
  p.fx[p.index_of[2]] = std::numeric_limits<double>::quiet_NaN();  // vy comes first for disc 2
  const std::uint32_t order[] = {5, 4, 3, 2, 1, 0};
  p.permute(order);
  const NonFinite f = first_non_finite(p);
  ASSERT_TRUE(f);
  EXPECT_EQ(f.id, 2);
  EXPECT_EQ(f.quantity, "vy");
  EXPECT_EQ(f.message(), "disc 2: vy = nan");
  p.vy[p.index_of[2]] = 0.0;
  p.fx[p.index_of[2]] = 0.0;
  EXPECT_EQ(first_non_finite(p).message(), "disc 4: torque = inf");
}

TEST(StabilityHealth, CoincidentCentresGiveNonFiniteForcesThatAreNamed) {
  // Two discs created at the same centre have no contact normal (0/0): the kernel does not guard
  // against it (a particle file with coincident centres is refused on reading). The health check
  // names the disc after the force pass that produced the NaN, before the integrator spreads it.
  System s = test::table1_system();
  s.particles.add(0.0, 0.0, 5e-3, 2600.0);
  s.particles.add(0.05, 0.0, 5e-3, 2600.0);
  s.particles.add(0.05, 0.0, 5e-3, 2600.0);
  s.params.specimen = table1(0.0);
  s.params.boundary = table1(0.0);
  s.compute_forces();
  const NonFinite f = first_non_finite(s);
  ASSERT_TRUE(f);
  EXPECT_EQ(f.id, 1);
  EXPECT_EQ(f.quantity, "fx");
  EXPECT_NE(f.message().find("disc 1: fx = "), std::string::npos) << f.message();
  std::printf("coincident centres: %s\n", f.message().c_str());
}

TEST(StabilityHealth, EnergyWatchFlagsRunawayGrowthOnly) {
  // silent: constant, decaying, slow growth (x2 per window), a system starting from exact rest
  {
    EnergyWatch w;
    for (std::uint64_t c = 0; c < 5000; ++c) EXPECT_FALSE(w.sample(c, 1.0 + 0.5 * std::sin(0.01 * c)));
    for (std::uint64_t c = 5000; c < 10000; ++c) EXPECT_FALSE(w.sample(c, std::exp(-1e-3 * c)));
  }
  {
    EnergyWatch w;  // grows by 1e6 in all, but by 4 within any window of 1000 cycles
    for (std::uint64_t c = 0; c < 20000; ++c) EXPECT_FALSE(w.sample(c, std::exp2(c / 500.0)));
  }
  {
    EnergyWatch w;  // exact rest (nothing an unstable step could amplify), then motion
    for (std::uint64_t c = 0; c < 10; ++c) EXPECT_FALSE(w.sample(c, 0.0));
    EXPECT_FALSE(w.sample(10, 5.0));
  }
  // flagged: growth by 1.8 per cycle (just above the limit) from 1 J/m, after 8 cycles (1.8^8 =
  // 110 > 100); the message names the cycle and the reference
  {
    EnergyWatch w;
    std::uint64_t at = 0;
    std::string msg;
    for (std::uint64_t c = 100; c < 200 && msg.empty(); ++c)
      if (auto m = w.sample(c, std::pow(1.8, static_cast<double>(c - 100)))) {
        at = c;
        msg = *m;
      }
    EXPECT_EQ(at, 108u);
    EXPECT_NE(msg.find("energy blow-up at cycle 108"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at cycle 100"), std::string::npos) << msg;
    std::printf("%s\n", msg.c_str());
  }
  // the floor: from 1e-9 J/m (numerical noise of a system nearly at rest) growth to 1e-7 is not a
  // blow-up when the floor is 1e-6; to 2e-3 it is
  {
    EnergyWatch w({.factor = 100, .window = 1000, .floor = 1e-6});
    EXPECT_FALSE(w.sample(0, 1e-9));
    EXPECT_FALSE(w.sample(1, 1e-7));
    const auto m = w.sample(2, 2e-3);
    ASSERT_TRUE(m);
    EXPECT_NE(m->find("the floor"), std::string::npos) << *m;
  }
  // non-finite energy
  {
    EnergyWatch w;
    EXPECT_FALSE(w.sample(0, 1.0));
    EXPECT_TRUE(w.sample(1, std::numeric_limits<double>::quiet_NaN()));
  }
}

// =============================================================================================
// time step at and above the critical one

TEST(StabilityTimeStep, DenseRandomPackingStableAtNineTenthsOfTheCriticalStep) {
  // A dense random packing (200 discs of 4, 5, 6 mm compacted to p0 in a box of four walls;
  // about 340 disc-disc and 47 wall contacts, some discs rattling in their cages), set vibrating
  // with 1 mm/s and 0.3 rad/s, at 0.9 of the critical step (Z = 4):
  //  - frictionless and undamped (normal springs only: forces from a potential), the leapfrog
  //    energy is conserved but for the kinks of the contacts that open and close (the rattlers,
  //    340 to 350 contacts): each leaves an error of order (w dt)^2/4 of the energy it involves, of
  //    either sign. The energy wanders (measured: within 0.64 of the vibrational energy K0 over
  //    1e4 cycles, no trend) but stays within K0, the watch stays silent, and the error is of
  //    second order: at half the step, over the same time, 4 to 5 times smaller (0.13).
  //  - Table 1 (friction, alpha = 5, every dashpot including the rolling one): the mechanical
  //    energy never exceeds its start, and the motion decays (the rattlers only at their rare
  //    collisions, and a free rattler keeps its spin: measured 5 % left after 1e4 cycles).
  const Threads one(1);
  PackSpec ps;
  const System packed = compacted_packing(ps);
  System smooth_packing = packed;
  {
    ContactParams smooth = table1(0.0);
    smooth.mu = 0.0;
    set_law(smooth_packing, smooth, 0.0);
    for (int n = 0; n < 2000; ++n) smooth_packing.step();
    smooth_packing.params.local_damping = 0.0;
    make_undamped(smooth_packing);
    kick(smooth_packing, 1e-3, 0.3, 7);
  }
  const double dt_smooth = critical_time_step(smooth_packing.params.specimen, smooth_packing.particles, false);
  double dev[2] = {0.0, 0.0};
  for (const double f : {0.9, 0.45}) {
    System s = smooth_packing;
    s.params.dt = f * dt_smooth;
    const double k0 = s.kinetic_energy();
    EnergyWatch watch;
    double e0 = 0.0, max_dev = 0.0;
    std::size_t t_min = 1u << 30, t_max = 0;
    const int cycles = static_cast<int>(10000 * 0.9 / f);
    for (int n = 0; n < cycles; ++n) {
      const double e = step_with_energy(s);
      if (n == 0) e0 = e;
      max_dev = std::max(max_dev, std::abs(e - e0));
      t_min = std::min(t_min, touching(s));
      t_max = std::max(t_max, touching(s));
      ASSERT_FALSE(watch.sample(s.cycle, e)) << "cycle " << n;
    }
    std::printf("undamped frictionless packing at %.2f dt_crit (%.3g s): %zu to %zu contacts, "
                "vibration %.3g J, elastic %.3g J, max |E - E0| %.3g J (%.2g of the vibration)\n",
                f, s.params.dt, t_min, t_max, k0, e0 - k0, max_dev, max_dev / k0);
    EXPECT_GT(t_min, 300u);
    dev[f < 0.5] = max_dev / k0;
  }
  EXPECT_LT(dev[0], 1.0);
  EXPECT_GT(dev[0] / dev[1], 2.0);  // second order: 4 expected
  EXPECT_LT(dev[0] / dev[1], 8.0);
  // the Table 1 law at 0.9 of the critical step, with the mean-radius lever (the rolling spring
  // governs: the decay below was measured with it) and with the default, the overlap chord (the
  // rolling slider engages more, so the rolling dashpot, off while slipping, dissipates less): the
  // stability criterion for both, the mechanical energy never above its start
  for (const RollingLever lever : {RollingLever::mean_radius, RollingLever::contact_chord}) {
    System s = packed;
    ContactParams law = table1(5.0);
    law.lever = lever;
    set_law(s, law, 0.36);
    for (int n = 0; n < 2000; ++n) s.step();
    s.params.local_damping = 0.0;
    kick(s, 1e-3, 0.3, 7);
    s.params.dt = 0.9 * critical_time_step(s.params.specimen, s.particles, true);
    const double k0 = s.kinetic_energy();
    double e0 = 0.0, e_max = 0.0;
    for (int n = 0; n < 10000; ++n) {
      s.compute_forces();
      const double e = mechanical_energy(s);
      if (n == 0) e0 = e;
      e_max = std::max(e_max, e);
      s.integrate();
    }
    const double k_end = s.kinetic_energy();
    std::printf("Table 1 packing (lever %d) at 0.9 dt_crit (%.3g s): kinetic %.3g J -> %.3g J, max E - E0 "
                "%.3g J\n", static_cast<int>(lever), s.params.dt, k0, k_end, e_max - e0);
    if (lever == RollingLever::mean_radius) {
      EXPECT_LT(k_end, 0.1 * k0);
    }
    EXPECT_LT(k_end, k0);
    EXPECT_LE(e_max, e0 * (1.0 + 1e-12));
  }
}

TEST(StabilityTimeStep, AboveTheLimitTheEnergyWatchReportsTheBlowUpBeforeAnyNaN) {
  // The packing of the test above above the critical step. The bound (Z = 4) is conservative for
  // it by about 1.4 (measured: frictionless, stable at 1.3, diverging at 1.5), so: frictionless and
  // undamped at 1.5 and 3 times the bound, with the dashpots at 3, and Table 1 (friction, rolling,
  // dashpots) at 3. The watch (factor 100 over the least energy within 1000 cycles), sampled
  // every cycle, reports the blow-up while every value is still finite: within a few hundred
  // cycles at 1.5 (growth by a few per cent a cycle), within a few tens at 3.
  // (Between 1.3 and 2 times the bound the frictional packing does not diverge: its unstable
  // modes grow until the sliders cap them and then stay, 1.5 to 90 times the energy of a stable
  // run; a growth watch cannot tell that from loading, the critical-step check is the guard.)
  const Threads one(1);
  PackSpec ps;
  const System packed = compacted_packing(ps);
  struct Case {
    bool friction, damped;
    double factor;
    int within;  // cycles
  };
  for (const Case& cs : {Case{false, false, 1.5, 1000}, Case{false, false, 3.0, 50},
                         Case{false, true, 3.0, 50}, Case{true, true, 3.0, 100}}) {
    System s = packed;
    ContactParams law = table1(cs.friction ? 5.0 : 0.0);
    if (!cs.friction) law.mu = 0.0;
    set_law(s, law, cs.friction ? 0.36 : 0.0);
    for (int n = 0; n < 2000; ++n) s.step();
    s.params.local_damping = 0.0;
    if (!cs.damped) make_undamped(s);
    kick(s, 1e-3, 0.3, 7);
    s.params.dt = cs.factor * critical_time_step(s.params.specimen, s.particles, cs.friction);
    EnergyWatch watch;
    std::string msg;
    int n = 0;
    for (; n < 3000 && msg.empty(); ++n) {
      s.compute_forces();
      ASSERT_FALSE(first_non_finite(s)) << first_non_finite(s).message();
      if (auto m = watch.sample(s.cycle, mechanical_energy(s))) msg = *m;
      s.integrate();
    }
    std::printf("%s, %s, %.1f dt_crit: after %d cycles: %s\n", cs.friction ? "Table 1" : "frictionless",
                cs.damped ? "damped" : "undamped", cs.factor, n, msg.c_str());
    ASSERT_FALSE(msg.empty());
    EXPECT_LE(n, cs.within);
    EXPECT_NE(msg.find("energy blow-up at cycle"), std::string::npos);
  }
}


// =============================================================================================
// head-on impact at high speed, large overlap

struct Impact {
  double e = 0;          // -, separation speed / approach speed
  double delta_max = 0;  // m, largest overlap
  double gap_after = 0;  // m, gap 100 cycles after the contact opened
  double momentum = 0;   // kg m/s, total at the end
  bool finite = true;
  std::uint64_t rebuilds = 0;
};
// Two equal discs (r = 5 mm) approaching head-on at v0 through a whole System (cell list, skin,
// contact list, fast kernel, leapfrog), from a gap they close in 20.37 cycles.
Impact head_on(double v0, double dt, const ContactParams& law) {
  const Threads one(1);
  const double r = 5e-3;
  System s = test::table1_system();
  s.particles.add(0.0, 0.0, r, 2600.0);
  s.particles.add(2.0 * r + 20.37 * v0 * dt, 0.0, r, 2600.0);  // the same phase at any dt
  s.particles.vx[0] = 0.5 * v0;
  s.particles.vx[1] = -0.5 * v0;
  s.params.specimen = law;
  s.params.boundary = law;
  s.params.dt = dt;
  Impact out;
  bool touched = false;
  for (long n = 0; n < 10'000'000; ++n) {
    s.compute_forces();
    out.finite = out.finite && !first_non_finite(s);
    const Particles& p = s.particles;
    const double gap = std::hypot(p.x[p.index_of[1]] - p.x[p.index_of[0]], p.y[p.index_of[1]] - p.y[p.index_of[0]]) - 2.0 * r;
    out.delta_max = std::max(out.delta_max, -gap);
    const bool t = touching(s) > 0;
    if (touched && !t) break;
    touched = touched || t;
    s.integrate();
  }
  const Particles& p = s.particles;
  out.e = (p.vx[p.index_of[1]] - p.vx[p.index_of[0]]) / v0;
  for (int n = 0; n < 100; ++n) s.step();
  out.gap_after = std::hypot(p.x[p.index_of[1]] - p.x[p.index_of[0]], p.y[p.index_of[1]] - p.y[p.index_of[0]]) - 2.0 * r;
  out.momentum = (p.vx[0] + p.vx[1]) / p.inv_mass[0];
  out.finite = out.finite && !first_non_finite(s);
  out.rebuilds = s.rebuilds;
  return out;
}

TEST(StabilityImpact, HeadOnAtHighSpeedMatchesTheLinearSpringDashpot) {
  // The linear spring-dashpot with the no-tension clip (zeta = 0.05): restitution
  // e = exp(-zeta/s (pi - atan(2 zeta s/(1 - 2 zeta^2)))), s = sqrt(1 - zeta^2) (test_contact_law
  // derives it: 0.8588), independent of the speed; largest overlap
  // delta_max = (v0/w0) exp(-zeta acos(zeta)/s), w0 = sqrt(k_n/m_eff). At v0 = 150 m/s that is
  // 4.4 mm, 89 % of the radius (the arms r - delta/2 fall to 0.56 r; the linear law does not mind).
  // Leapfrog errors are first order in w0 dt (the dashpot sees the velocity half a step late, the
  // contact starts and ends inside a step): e within w0 dt at dt = 1e-7 s (w0 dt = 3.1e-3), and
  // the Richardson value 2 e(dt) - e(2 dt) within 10 (w0 dt)^2; delta_max within w0 dt relative
  // (its step sampling is second order). Undamped: e = 1 within 10 (w0 dt)^2, delta_max = v0/w0.
  ContactParams law = table1(5.0);  // head-on: no tangential motion, so friction and rolling idle
  const double r = 5e-3, m = disc_mass(r, 2600.0), w0 = std::sqrt(law.kn / (0.5 * m));
  const double zeta = law.damping_ratio, sq = std::sqrt(1.0 - zeta * zeta);
  const double e_exact = std::exp(-zeta / sq * (pi - std::atan(2.0 * zeta * sq / (1.0 - 2.0 * zeta * zeta))));
  const double dt = 1e-7, wdt = w0 * dt;
  for (const double v0 : {0.1, 40.0, 150.0}) {
    const Impact fine = head_on(v0, dt, law), coarse = head_on(v0, 2.0 * dt, law);
    const double e_rich = 2.0 * fine.e - coarse.e;
    const double dmax = v0 / w0 * std::exp(-zeta * std::acos(zeta) / sq);
    std::printf("v0 %5.1f m/s: e %.6f (Richardson %.6f, exact %.6f), delta_max %.4g m (exact %.4g, "
                "%.0f %% of r), gap after %.3g m, %llu rebuilds\n",
                v0, fine.e, e_rich, e_exact, fine.delta_max, dmax, 100.0 * fine.delta_max / r,
                fine.gap_after, static_cast<unsigned long long>(fine.rebuilds));
    EXPECT_TRUE(fine.finite && coarse.finite);
    EXPECT_NEAR(fine.e, e_exact, wdt);
    EXPECT_NEAR(e_rich, e_exact, 10.0 * wdt * wdt);
    EXPECT_NEAR(fine.delta_max, dmax, wdt * dmax);
    EXPECT_NEAR(fine.gap_after, 100.0 * dt * fine.e * v0, dt * v0);  // apart (opened within a step)
    EXPECT_EQ(fine.momentum, 0.0);  // symmetric to the last bit
    // the law is linear: the same collision at every speed (positions of 1 cm round to 2e-18 m,
    // against overlaps of 3e-6 m and more)
    static double e_first = fine.e;
    EXPECT_NEAR(fine.e, e_first, 1e-9);
  }
  const ContactParams elastic = undamped(law);
  for (const double v0 : {40.0, 150.0}) {
    const Impact fine = head_on(v0, dt, elastic);
    std::printf("undamped v0 %5.1f m/s: e %.9f, delta_max %.6g m (exact %.6g)\n", v0, fine.e,
                fine.delta_max, v0 / w0);
    EXPECT_TRUE(fine.finite);
    EXPECT_NEAR(fine.e, 1.0, 10.0 * wdt * wdt);
    EXPECT_NEAR(fine.delta_max, v0 / w0, wdt * v0 / w0);
  }
  // at 0.9 of the critical step (w0 dt = 0.9 sqrt(2)... far from resolved): still finite, the
  // discs part, and no energy is created (e <= 1)
  {
    Particles one;
    one.add(0.0, 0.0, r, 2600.0);
    const double dt_coarse = 0.9 * critical_time_step(law, one, false);
    const Impact c = head_on(150.0, dt_coarse, law);
    std::printf("at 0.9 dt_crit (%.3g s, w0 dt = %.2f): e %.4f, delta_max %.3g m\n", dt_coarse,
                w0 * dt_coarse, c.e, c.delta_max);
    EXPECT_TRUE(c.finite);
    EXPECT_GT(c.gap_after, 0.0);
    EXPECT_GT(c.e, 0.5);
    EXPECT_LE(c.e, 1.0);
  }
}


// =============================================================================================
// polydispersity 1:10

// Touching pairs (by key) and disc-wall contacts (wall, id) from the positions by an O(N^2)
// search with the kernel's overlap expression, and the same from the last force pass.
using KeySet = std::set<std::uint64_t>;
using WallSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;
std::pair<KeySet, WallSet> brute_force_touching(const System& s) {
  const Particles& p = s.particles;
  KeySet keys;
  for (std::uint32_t a = 0; a < p.size(); ++a)
    for (std::uint32_t b = a + 1; b < p.size(); ++b) {
      const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
      if (p.radius[a] + p.radius[b] - std::sqrt(dx * dx + dy * dy) > 0.0) keys.insert(contact_key(p.id[a], p.id[b]));
    }
  WallSet walls;
  for (std::uint32_t w = 0; w < s.walls.size(); ++w)
    for (std::uint32_t k = 0; k < p.size(); ++k) {
      const Wall& wl = s.walls[w].wall;
      if ((s.walls[w].groups & (1u << p.group[k])) &&
          p.radius[k] - ((p.x[k] - wl.px) * wl.nx + (p.y[k] - wl.py) * wl.ny) > 0.0)
        walls.insert({w, p.id[k]});
    }
  return {keys, walls};
}
std::pair<KeySet, WallSet> system_touching(const System& s) {
  KeySet keys;
  for (std::size_t c = 0; c < s.contacts.size(); ++c)
    if (s.contacts.state[c] & ContactState::touching) keys.insert(s.contacts.key[c]);
  WallSet walls;
  for (const auto& e : s.wall_contacts.entries)
    if (e.result.touching) walls.insert({e.wall, e.id});
  return {keys, walls};
}

TEST(StabilityPolydispersity, OneToTenPackingHasNoMissedContactWhileCompactedAndSettled) {
  // Radii 1, 2.5, 5 and 10 mm in numbers 100 : 16 : 4 : 1 (equal areas), 400 discs: the cells
  // (2 r_max + skin = 21 mm) hold dozens of small discs, and a small disc moving half the skin
  // moves half its radius. Generated, grown from 0.8 of the radii and compacted to p0 by the
  // servo-controlled walls (the app's preparation), then settled with the walls held. Every 25
  // cycles the touching contacts of the force pass (disc-disc and disc-wall) must be exactly the
  // overlapping pairs an O(N^2) search finds at the same positions.
  const Threads one(1);
  PackSpec ps;
  ps.count = 400;
  ps.radii = {1e-3, 2.5e-3, 5e-3, 10e-3};
  ps.fractions = {100, 16, 4, 1};
  ps.growth = 3000;
  ps.compact = 12000;
  {
    Particles probe;
    probe.add(0, 0, 1e-3, 2600.0);
    ContactParams prep = table1(0.0);
    ps.dt = 0.5 * critical_time_step(prep, probe, false);
  }
  std::size_t checks = 0, contacts_seen = 0, wall_seen = 0, mismatches = 0;
  auto check = [&](const System& s) {
    if (s.cycle % 25 != 0) return;
    const auto bf = brute_force_touching(s);
    const auto sys = system_touching(s);
    ++checks;
    contacts_seen += bf.first.size();
    wall_seen += bf.second.size();
    if (bf != sys) {
      ++mismatches;
      if (mismatches < 5)
        ADD_FAILURE() << "cycle " << s.cycle << ": " << bf.first.size() << " overlapping pairs, "
                      << sys.first.size() << " touching contacts; " << bf.second.size()
                      << " wall overlaps, " << sys.second.size() << " wall contacts";
    }
  };
  System s = compacted_packing(ps, check);
  const std::uint64_t rebuilds_compacting = s.rebuilds;
  const BiaxialMeasures compacted = measure_biaxial(s);  // the contact forces of the last cycle
  for (int n = 0; n < 4000; ++n) {
    s.compute_forces();
    check(s);
    s.integrate();
  }
  s.compute_forces();
  const BiaxialMeasures m = measure_biaxial(s);
  std::printf("1:10 packing: %zu checks, %zu pair overlaps and %zu wall overlaps checked, %llu "
              "rebuilds; compacted: sigma_xx %.4g Pa, sigma_yy %.4g Pa; settled: %zu contacts, "
              "sigma_xx %.4g Pa, sigma_yy %.4g Pa, unbalanced %.2g\n",
              checks, contacts_seen, wall_seen, static_cast<unsigned long long>(s.rebuilds),
              compacted.sigma(0, 0), compacted.sigma(1, 1), touching(s), m.sigma(0, 0), m.sigma(1, 1),
              m.unbalanced_ratio);
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(checks, 700u);
  EXPECT_GT(rebuilds_compacting, 20u);
  // compacted to p0 by the servo; then, walls held, the frictionless packing creeps and relaxes
  // part of its stress: how much depends on round-off (one rounding changed in the law gave
  // 0.49-0.90 p0 and 600-646 contacts at the end), so the settled state is only asked to be a
  // jammed, loaded packing
  EXPECT_NEAR(compacted.sigma(0, 0), ps.p0, 0.1 * ps.p0);
  EXPECT_NEAR(compacted.sigma(1, 1), ps.p0, 0.1 * ps.p0);
  EXPECT_GT(touching(s), 500u);
  EXPECT_GT(m.sigma(0, 0), 0.25 * ps.p0);
  EXPECT_GT(m.sigma(1, 1), 0.25 * ps.p0);
  EXPECT_LT(m.sigma(0, 0), 1.25 * ps.p0);
  EXPECT_LT(m.sigma(1, 1), 1.25 * ps.p0);
}


// =============================================================================================
// a stiff rolling spring and the rolling dashpot

// Two 4 mm discs pressed together (overlap 10 um) with their translation prescribed (inverse mass
// 0: no normal or shear dashpot, m_eff = 0), set counter-rotating at +-w0/2: a pure rolling
// oscillation of theta_r = theta_i - theta_j, I theta'' = -2 (k_r theta + eta_r theta') (the
// symmetric mode, which the shear spring carries, is not excited). Through a System (fast
// kernel). Returns the largest |theta_r| over the run and over its last tenth.
struct RollRun {
  double max_all = 0, max_late = 0;  // rad
};
RollRun roll_pair(const ContactParams& law, double dt, int steps, double w0) {
  const Threads one(1);
  const double r = 4e-3;
  System s = test::table1_system();
  s.particles.add(0.0, 0.0, r, 2600.0);
  s.particles.add(2.0 * r - 1e-5, 0.0, r, 2600.0);
  for (std::size_t k = 0; k < 2; ++k) s.particles.inv_mass[k] = 0.0;
  s.particles.omega[0] = 0.5 * w0;
  s.particles.omega[1] = -0.5 * w0;
  s.params.specimen = law;
  s.params.boundary = law;
  s.params.dt = dt;
  RollRun out;
  for (int n = 0; n < steps; ++n) {
    s.compute_forces();
    const double th = std::abs(s.contacts.theta_r[0]);
    out.max_all = std::max(out.max_all, th);
    if (n >= steps - steps / 10) out.max_late = std::max(out.max_late, th);
    if (!(th < 1e3)) break;  // diverged (or non-finite)
    s.integrate();
  }
  return out;
}

TEST(StabilityRolling, StiffRollingSpringIsInTheCriticalStep) {
  // k_r = 1e4 N m/rad against I/dt^2 = 1.05e4 at dt = 1e-5 s: the rolling spring sets the step.
  // Undamped pair: W^2 = 2 k_r/I, the leapfrog is stable for dt < 2/W and its amplitude from
  // theta = 0 at rate w0 is A = w0/(W sqrt(1 - (W dt/2)^2)) (as the two-disc oscillator of
  // test_integrate). The bound (Z = 1) adds k_s r^2 = 160 N m to k_r: within 1 % of 2/W, below it.
  ContactParams law = undamped(table1(1000.0));
  law.mu = 10.0;  // nothing slips
  law.kr = 1.0e4;
  const double r = 4e-3, m = disc_mass(r, 2600.0), inertia = 0.5 * m * r * r;
  const double big_w = std::sqrt(2.0 * law.kr / inertia), limit = 2.0 / big_w;
  const double bound = critical_time_step(law, std::numeric_limits<double>::infinity(), inertia, r, true, 1);
  std::printf("stiff rolling: I/dt^2 at 1e-5 s = %.3g N m, exact pair limit %.4g s, bound %.4g s "
              "(%.4f of it), bound without the rolling spring %.4g s\n",
              inertia / 1e-10, limit, bound, bound / limit,
              critical_time_step(law, std::numeric_limits<double>::infinity(), inertia, r, false, 1));
  EXPECT_LE(bound, limit);
  EXPECT_GT(bound, 0.99 * limit);
  // without the rolling flag the bound would be 8 times too large
  EXPECT_GT(critical_time_step(law, std::numeric_limits<double>::infinity(), inertia, r, false, 1), 7.0 * limit);
  const double w0 = 1.0;  // rad/s
  for (const double f : {0.6, 0.9, 0.99}) {
    const double dt = f * bound;
    const double a = w0 / (big_w * std::sqrt(1.0 - 0.25 * (big_w * dt) * (big_w * dt)));
    const RollRun run = roll_pair(law, dt, 20000, w0);
    EXPECT_LE(run.max_all, a * (1.0 + 1e-9)) << f;
    EXPECT_GE(run.max_all, 0.99 * a) << f;
    EXPECT_GE(run.max_late, 0.99 * a) << f;  // no decay either
  }
  const RollRun above = roll_pair(law, 1.02 * limit, 2000, w0);
  EXPECT_GT(above.max_all, 1e3 * w0 / big_w);
}

TEST(StabilityRolling, RollingDashpotLowersTheCriticalStepAndTheOldBoundWasUnsafe) {
  // Table 1's rolling dashpot eta_r = 1e-2 N m s/rad on a pair of 4 mm discs (k_r = 700 N m/rad)
  // is a rolling damping ratio zeta_r = eta_r/(2 sqrt(k_r I/2)) = 0.26. The leapfrog's dashpot
  // sees the velocity of the previous half step; for x'' + l_c x' + l_k x = 0 that is stable
  // while dt^2 l_k + 2 dt l_c < 4 (the flip mode, eigenvalue -1), here l_k = 2 k_r/I and
  // l_c = 2 eta_r/I: dt* = 2/(sqrt(l_k + l_c^2/4) + l_c/2), 0.77 of the undamped 2/sqrt(l_k).
  //  - measured: the oscillation decays at 0.98 dt* and diverges at 1.02 dt*;
  //  - the bound of the springs alone (what critical_time_step gave before it counted dashpots;
  //    it includes k_s r^2 = 160 N m beside k_r) is 1.17 dt*: at 0.9 of it the pair diverges;
  //  - the bound with the dashpots is below dt* (safe) and within 15 % of it.
  ContactParams law = table1(1000.0);
  law.mu = 10.0;
  law.damping_ratio = 0.0;  // translations are prescribed anyway: only the rolling dashpot acts
  const double r = 4e-3, m = disc_mass(r, 2600.0), inertia = 0.5 * m * r * r;
  const double l_k = 2.0 * law.kr / inertia, l_c = 2.0 * law.eta_r / inertia;
  const double limit = 2.0 / (std::sqrt(l_k + 0.25 * l_c * l_c) + 0.5 * l_c);
  const double inf = std::numeric_limits<double>::infinity();
  const double bound = critical_time_step(law, inf, inertia, r, true, 1);
  const double old_bound = critical_time_step(undamped(law), inf, inertia, r, true, 1);
  const double zeta_r = law.eta_r / (2.0 * std::sqrt(law.kr * 0.5 * inertia));
  std::printf("rolling dashpot: zeta_r %.3f, exact pair limit %.4g s (%.3f of 2/sqrt(l_k)), bound "
              "%.4g s (%.3f of the limit), spring-only bound %.4g s (%.3f of the limit)\n",
              zeta_r, limit, limit * std::sqrt(l_k) / 2.0, bound, bound / limit, old_bound,
              old_bound / limit);
  EXPECT_NEAR(zeta_r, 0.26, 0.005);
  EXPECT_LE(bound, limit);
  EXPECT_GT(bound, 0.85 * limit);
  EXPECT_GT(0.9 * old_bound, 1.03 * limit);
  const double w0 = 1.0;
  const RollRun below = roll_pair(law, 0.98 * limit, 4000, w0);
  const RollRun above = roll_pair(law, 1.02 * limit, 4000, w0);
  const RollRun old = roll_pair(law, 0.9 * old_bound, 4000, w0);
  const RollRun safe = roll_pair(law, 0.9 * bound, 4000, w0);
  const double scale = w0 / std::sqrt(l_k);  // rad, the undamped amplitude
  std::printf("  max |theta_r| / (w0/W): 0.98 dt* %.3g (last tenth %.3g), 1.02 dt* %.3g, 0.9 "
              "old bound %.3g, 0.9 bound %.3g (last tenth %.3g)\n",
              below.max_all / scale, below.max_late / scale, above.max_all / scale,
              old.max_all / scale, safe.max_all / scale, safe.max_late / scale);
  EXPECT_LT(below.max_late, 1e-3 * below.max_all);
  EXPECT_GT(above.max_all, 1e3 * scale);
  EXPECT_GT(old.max_all, 1e3 * scale);
  EXPECT_LT(safe.max_late, 1e-6 * safe.max_all);
}

TEST(StabilityRolling, Table1LatticeDivergesAtNineTenthsOfTheSpringOnlyBound) {
  // A dense lattice (64 discs of 5 mm, every neighbour and wall overlapping by 20 um), Table 1
  // with every dashpot and all springs stuck (mu = 10, alpha = 1000), brought to rest, then set
  // vibrating (1 mm/s, 0.3 rad/s). At 0.9 of the spring-only bound (the old critical step) it
  // diverges and the watch reports it within 100 cycles; at 0.9 of the bound with the dashpots
  // the vibration dies out (below 1e-6 of its energy within 5000 cycles).
  // (The same holds in the app: the 500-disc small_biaxial scene at alpha = 5 and dt = 2.0e-5 s
  // or 2.2e-5 s, 0.81 and 0.89 of the old 2.47e-5 s, ran to the end with 300 to 1000 times the
  // kinetic energy of runs at 1e-5 to 1.8e-5 s and a lower peak stress ratio: an instability
  // capped by the rolling sliders, not a blow-up; the new bound is 1.48e-5 s.)
  const Threads one(1);
  BoxSpec spec;
  spec.nx = 8;
  spec.ny = 8;
  spec.spread = 0.0;
  spec.squeeze = 2e-5;
  spec.v_rand = 0.0;
  spec.w_rand = 0.0;
  spec.alpha = 1000.0;
  spec.seed = 4;
  System base = make_box(spec);
  base.params.specimen.mu = 10.0;
  for (WallSpec& w : base.walls) w.law.mu = 10.0;
  for (int n = 0; n < 5000; ++n) base.step();
  kick(base, 1e-3, 0.3, 4);
  const double k0 = base.kinetic_energy();
  const double bound = critical_time_step(base.params.specimen, base.particles, true);
  const double old_bound = spring_only_bound(base.params.specimen, base.particles, true);
  std::printf("Table 1 lattice: bound %.4g s, spring-only bound %.4g s\n", bound, old_bound);
  {
    System s = base;
    s.params.dt = 0.9 * old_bound;
    EnergyWatch watch;
    int n = 0;
    std::string msg;
    for (; n < 1000 && msg.empty(); ++n) {
      s.compute_forces();
      if (auto m = watch.sample(s.cycle, mechanical_energy(s))) msg = *m;
      s.integrate();
    }
    std::printf("  at 0.9 of the spring-only bound: after %d cycles: %s\n", n, msg.c_str());
    EXPECT_FALSE(msg.empty());
    EXPECT_LT(n, 100);
  }
  {
    System s = base;
    s.params.dt = 0.9 * bound;
    EnergyWatch watch;
    for (int n = 0; n < 5000; ++n) {
      s.compute_forces();
      ASSERT_FALSE(watch.sample(s.cycle, mechanical_energy(s)));
      s.integrate();
    }
    std::printf("  at 0.9 of the bound: kinetic energy %.3g J -> %.3g J\n", k0, s.kinetic_energy());
    EXPECT_LT(s.kinetic_energy(), 1e-6 * k0);
  }
}


// =============================================================================================
// static equilibrium to round-off (there is no gravity in the model: loads come from walls)

TEST(StabilityEquilibrium, ColumnPressedByAPlatenCarriesTheAnalyticLoadToRoundOff) {
  // Twelve discs of 4, 5, 6 mm stacked on one vertical line between a fixed floor and a platen
  // (walls, Table 1 law, mu_w = 0.36), first just touching; the platen moves down by D and stops.
  // Thirteen equal springs k_n in series: every contact carries F = k_n D/13 and each overlap is
  // F/k_n, whatever the radii. With Table 1 (friction, alpha = 5, dashpots) and Cundall local
  // damping 0.7, after convergence: every contact force, both wall loads and the overlaps equal
  // the analytic values, and every disc's net force vanishes, to round-off. Round-off: the
  // positions (up to 0.13 m) carry ulp(y) = 2.8e-17 m, so a contact force is known to k_n ulp(y)
  // a few times: 2.8e-9 N against F = 1000 N, 3e-12 relative; asserted: 8 k_n ulp(y_max).
  // The lateral direction stays exactly zero (the normals are exactly vertical).
  const Threads one(1);
  const int n = 12;
  const double radii[3] = {4e-3, 5e-3, 6e-3}, x0 = 0.05, delta = 1e-5;
  System s = test::table1_system();
  double y = 0.0;
  for (int k = 0; k < n; ++k) {
    const double r = radii[k % 3];
    y += (k == 0 ? 0.0 : radii[(k - 1) % 3]) + r;
    s.particles.add(x0, y, r, 2600.0);
  }
  const double top = y + radii[(n - 1) % 3];
  ContactParams wall_law = table1(0.0);
  wall_law.mu = 0.36;
  s.walls.push_back({Wall{0.0, 0.0, 0.0, 1.0, 0.0, 0.0}, wall_law, 1});
  s.walls.push_back({Wall{0.0, top, 0.0, -1.0, 0.0, 0.0}, wall_law, 1});
  s.params.specimen = table1(5.0);
  s.params.boundary = table1(0.0);
  s.params.local_damping = 0.7;
  s.params.dt = 1e-5;
  const double d = (n + 1) * delta, f = s.params.specimen.kn * d / (n + 1);  // m, N
  const int press = 1300;
  s.walls[1].wall.vy = -d / (press * s.params.dt);
  for (int c = 0; c < press; ++c) s.step();
  s.walls[1].wall.vy = 0.0;
  s.walls[1].wall.py = top - d;
  int cycles = 0;
  for (; cycles < 40000; ++cycles) s.step();
  s.compute_forces();
  const Particles& p = s.particles;
  const double tol = 8.0 * s.params.specimen.kn * (std::nextafter(top, 1.0) - top);
  double worst_contact = 0.0, worst_net = 0.0, worst_delta = 0.0;
  std::size_t n_touch = 0;
  for (std::size_t c = 0; c < s.contacts.size(); ++c) {
    if (!(s.contacts.state[c] & ContactState::touching)) continue;
    ++n_touch;
    worst_contact = std::max(worst_contact, std::abs(s.contacts.fn[c] - f));
    EXPECT_EQ(s.contacts.ft[c], 0.0);
    EXPECT_EQ(s.contacts.moment[c], 0.0);
    const std::uint32_t a = s.contacts.i[c], b = s.contacts.j[c];
    worst_delta = std::max(worst_delta, std::abs(p.radius[a] + p.radius[b] - std::abs(p.y[b] - p.y[a]) - delta));
  }
  for (std::size_t k = 0; k < p.size(); ++k) {
    worst_net = std::max(worst_net, std::abs(p.fy[k]));
    EXPECT_EQ(p.fx[k], 0.0);
    EXPECT_EQ(p.x[k], x0);
  }
  std::printf("column: F = %.6g N; worst |fn - F| %.3g N, |wall - F| %.3g / %.3g N, worst net force "
              "%.3g N, worst |delta - F/k_n| %.3g m (tolerance %.3g N, %.2g relative)\n",
              f, worst_contact, std::abs(s.wall_load(0) - f), std::abs(s.wall_load(1) - f), worst_net,
              worst_delta, tol, tol / f);
  EXPECT_EQ(n_touch, static_cast<std::size_t>(n - 1));
  EXPECT_LE(worst_contact, tol);
  EXPECT_NEAR(s.wall_load(0), f, tol);
  EXPECT_NEAR(s.wall_load(1), f, tol);
  EXPECT_LE(worst_net, 2.0 * tol);
  EXPECT_LE(worst_delta, tol / s.params.specimen.kn);
}

TEST(StabilityEquilibrium, DenseFrictionalColumnOnWallsBalancesToRoundOff) {
  // A dense column: 240 discs of 4, 5, 6 mm compacted to p0 in a frame four times as high as wide,
  // then Table 1 friction and alpha = 5 at the contacts, mu_w = 0.36 on all four walls, the walls
  // held, settled with local damping. In equilibrium the forces the discs exert on the four walls
  // sum to zero (the sum of the discs' net forces): the vertical balance includes the side walls'
  // friction, which carries part of the platen load (Janssen). Asserted after convergence: the
  // sum below 1e-12 of the platen load and each disc's net force below 1e-11 of the mean contact
  // force. Round-off: the positions (up to 0.2 m) carry ulp(x) = 2.8e-17 m, so a contact force is
  // resolved to k_n ulp(x) = 2.8e-9 N, 2e-12 of a mean contact force; asserted: 1e-11 for a disc,
  // 1e-12 of the platen load for the sum (measured 1.5e-13 and 1.2e-14).
  const Threads one(1);
  PackSpec ps;
  ps.count = 240;
  ps.aspect = 4.0;
  System s = compacted_packing(ps);
  // the mean-radius lever, with which the round-off bounds above were measured (with the overlap
  // chord the column creeps for longer: after 30000 cycles its wall forces sum to 5e-12 of the load)
  ContactParams law = table1(5.0);
  law.lever = RollingLever::mean_radius;
  set_law(s, law, 0.36);
  int cycles = 0;
  for (; cycles < 30000; ++cycles) s.step();
  s.compute_forces();
  double fx = 0.0, fy = 0.0, side_shear = 0.0;
  for (const auto& e : s.wall_contacts.entries) {
    if (!e.result.touching) continue;
    // the force on the wall: N n + T t with n from the disc to the wall, t = (-n_y, n_x)
    const double wfx = e.result.fn * e.nx - e.result.ft * e.ny, wfy = e.result.fn * e.ny + e.result.ft * e.nx;
    fx += wfx;
    fy += wfy;
    if (e.wall == wall_left || e.wall == wall_right) side_shear += wfy;
  }
  const BiaxialMeasures m = measure_biaxial(s);
  double worst_net = 0.0;
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    worst_net = std::max(worst_net, std::hypot(s.particles.fx[k], s.particles.fy[k]));
  const double top = s.wall_load(wall_top), bottom = s.wall_load(wall_bottom);
  std::printf("dense column: platen loads %.6g (top) %.6g (bottom) N, side-wall friction %.4g N "
              "(%.2g of the top load); sum of wall forces (%.3g, %.3g) N, %.2g of the top load; "
              "worst net force %.3g N, %.2g of the mean contact force %.4g N; %zu sliding/rolling\n",
              top, bottom, side_shear, side_shear / top, fx, fy, std::hypot(fx, fy) / top, worst_net,
              worst_net / m.mean_contact_force, m.mean_contact_force, sliding_or_rolling(s));
  EXPECT_LT(std::hypot(fx, fy), 1e-12 * top);
  EXPECT_LT(worst_net, 1e-11 * m.mean_contact_force);
  EXPECT_GT(std::abs(side_shear), 1e-3 * top);  // the side walls do carry some of it
}


// =============================================================================================
// membranes under large bulging

TEST(StabilityMembrane, InflatedRingStretchesToTheAnalyticEquilibrium) {
  // A closed chain of 40 membrane discs (8 mm, touching: spacing s0 = 16 mm), tension-only links
  // k = 1e7 N/m, loaded by its follower pressure from the inside. On the regular polygon each disc
  // gets p R sin(2 pi/n) outwards and 2 T sin(pi/n) inwards from its links: T = p s/(2 tan(pi/n))
  // with s = 2 R sin(pi/n), and T = k (s - s0) gives s = s0/(1 - p/p_c), p_c = 2 k tan(pi/n)
  // (above p_c no equilibrium: the ring runs away). At p = p_c/2 the links double in length, the
  // ring's radius doubles: after the link dashpots and the chain's local damping settle it, every
  // link length and tension matches to 1e-12 (measured 1e-14) and nothing is non-finite.
  const Threads one(1);
  const int n = 40;
  const double rc = 8e-3, s0 = 2.0 * rc, k = 1e7;
  const double r0 = s0 / (2.0 * std::sin(pi / n));
  const double p_c = 2.0 * k * std::tan(pi / n), p = 0.5 * p_c;
  System s = test::table1_system();
  MembraneChain ring;
  for (int q = 0; q < n; ++q) {
    const double a = 2.0 * pi * q / n;
    ring.ids.push_back(s.particles.add(0.3 + r0 * std::cos(a), 0.2 + r0 * std::sin(a), rc, 2600.0,
                                       Group::membrane_left, q));
  }
  ring.closed = true;
  ring.inside = +1;  // counter-clockwise ring, chord rotated by -90 degrees: outwards
  ring.k_link = k;
  ring.damping_ratio = test::table1_scene().membrane.damping_ratio;
  ring.local_damping = test::table1_scene().membrane.local_damping;
  ring.pressure = p;
  ring.reset_rest_lengths(s.particles);
  s.membranes.push_back(ring);
  s.params.pairs = biaxial_pair_classes();
  s.params.specimen = table1(0.0);
  s.params.boundary = table1(0.0);
  s.params.boundary.mu = 0.0;
  for (int c = 0; c < 40000; ++c) {
    s.step();
    if (c % 1000 == 0) {
      ASSERT_FALSE(first_non_finite(s)) << first_non_finite(s).message();
    }
  }
  s.compute_forces();
  const double s_eq = s0 / (1.0 - p / p_c), t_eq = p * s_eq / (2.0 * std::tan(pi / n));
  double worst_len = 0.0, worst_t = 0.0;
  const MembraneChain& m = s.membranes[0];
  for (std::size_t q = 0; q < static_cast<std::size_t>(n); ++q) {
    const std::uint32_t a = s.particles.index_of[m.ids[q]], b = s.particles.index_of[m.ids[(q + 1) % n]];
    const double len = std::hypot(s.particles.x[b] - s.particles.x[a], s.particles.y[b] - s.particles.y[a]);
    worst_len = std::max(worst_len, std::abs(len / s_eq - 1.0));
    worst_t = std::max(worst_t, std::abs(m.link_force(s.particles, q) / t_eq - 1.0));
    EXPECT_NEAR(m.rest[q], s0, 1e-15);  // tension only: the rest lengths never grew
  }
  std::printf("inflated ring at p = p_c/2 = %.4g Pa: links %.5g m (analytic %.5g, rest %.3g), "
              "tension %.5g N (analytic %.5g); worst relative errors %.2g (length), %.2g (tension); "
              "%zu contacts touching\n",
              p, m.length(s.particles) / n, s_eq, s0, m.link_force(s.particles, 0), t_eq, worst_len,
              worst_t, touching(s));
  EXPECT_LT(worst_len, 1e-12);
  EXPECT_LT(worst_t, 1e-12);
  EXPECT_EQ(touching(s), 0u);
}

TEST(StabilityMembrane, BarrellingSpecimenKeepsEveryDiscInsideAndTheLinksFinite) {
  // A 150-disc specimen (4, 5, 6 mm) between frictional platens (mu_w = 0.36) and two membranes
  // (the biaxial test's: 8 mm chain discs, k_link = 1e7 N/m, p0 = 1.32e5 Pa), sheared (mu = 0.49,
  // alpha = 0) to a 25 % axial strain in 25000 cycles: the specimen barrels, the membranes bulge
  // out (measured: 43 % wider; asserted: more than 20 %). Checked every 250 cycles: no disc escapes (the winding
  // number of the outline, as the app checks), nothing is non-finite, no link opens a gap a 4 mm
  // disc could pass (spacing below 2 (8 + 4) mm), and the energy watch stays silent.
  const Threads one(1);
  PackSpec ps;
  ps.count = 150;
  ps.aspect = 2.0;
  System s = compacted_packing(ps);
  attach_membranes(s, membrane_spec(test::table1_scene()));
  ContactParams law = table1(0.0);
  set_law(s, law, 0.36);
  s.params.local_damping = 0.0;
  const double h0 = specimen_height(s);
  auto width = [&] {
    double lo = 1e300, hi = -1e300;
    for (const MembraneChain& m : s.membranes)
      for (const std::uint32_t id : m.ids) {
        lo = std::min(lo, s.particles.x[s.particles.index_of[id]]);
        hi = std::max(hi, s.particles.x[s.particles.index_of[id]]);
      }
    return hi - lo;
  };
  const double w0 = width();
  const int cycles = 25000;
  const double v = 0.25 * h0 / (cycles * s.params.dt);
  s.walls[wall_bottom].wall.vy = 0.5 * v;
  s.walls[wall_top].wall.vy = -0.5 * v;
  s.compute_forces();
  EnergyWatch watch({.factor = 100, .window = 1000, .floor = elastic_energy(s)});
  double max_spacing = 0.0;
  for (int c = 0; c < cycles; ++c) {
    s.compute_forces();
    if (c % 250 == 0) {
      ASSERT_EQ(find_escaped(s), -1) << "cycle " << c;
      ASSERT_FALSE(first_non_finite(s)) << first_non_finite(s).message();
      ASSERT_FALSE(watch.sample(s.cycle, mechanical_energy(s)));
      for (const MembraneChain& m : s.membranes)
        for (std::size_t q = 0; q + 1 < m.ids.size(); ++q) {
          const std::uint32_t a = s.particles.index_of[m.ids[q]], b = s.particles.index_of[m.ids[q + 1]];
          max_spacing = std::max(max_spacing, std::hypot(s.particles.x[b] - s.particles.x[a],
                                                         s.particles.y[b] - s.particles.y[a]));
          ASSERT_TRUE(std::isfinite(m.link_force(s.particles, q)));
        }
    }
    s.integrate();
  }
  const double strain = (h0 - specimen_height(s)) / h0, bulge = width() / w0 - 1.0;
  std::printf("barrelling: eps11 %.3f, membranes %.1f %% wider, widest link spacing %.4g m (rest "
              "%.4g m, escape at %.3g m)\n", strain, 100.0 * bulge, max_spacing,
              s.membranes[0].rest[0], 2.0 * (8e-3 + 4e-3));
  EXPECT_NEAR(strain, 0.25, 1e-3);
  EXPECT_GT(bulge, 0.2);
  EXPECT_LT(max_spacing, 2.0 * (8e-3 + 4e-3));
}


// =============================================================================================
// discs created overlapping

TEST(StabilityOverlap, DiscsCreatedTwentyPercentOverlappingFlyApartWithinTheEnergyBound) {
  // 37 discs of 5 mm on a hexagonal patch with centres 8 mm apart: every neighbour pair overlaps
  // by 2 mm, 20 % of r_i + r_j (90 contacts storing E0 = 90 k_n delta^2/2 = 1.8e4 J), at rest, no
  // walls; frictionless and undamped (forces from a potential) at 0.9 and 0.1 of the critical
  // step, and Table 1 (friction, alpha = 5, dashpots) at 0.9. The patch explodes. Expected: every value stays finite; the total
  // momentum and angular momentum stay zero to round-off of the momenta reached; within 200
  // cycles no contact is left; no disc is faster than the whole stored energy allows,
  // sqrt(2 E0/m) = 420 m/s; the final kinetic energy is E0 without losses, up to the leapfrog's error
  // of order (w dt)^2 (the contacts open within 4 cycles at 0.9 of the step: measured +5.8 %,
  // asserted 10 %; at 0.1 of the step +0.07 %: 81 times less, asserted between 40 and 160 times),
  // less than E0 damped (measured 0.94 E0).
  const Threads one(1);
  const double r = 5e-3, spacing = 8e-3, delta = 2.0 * r - spacing;
  double gain[2] = {0.0, 0.0};  // (K_end - E0)/E0 undamped at 0.9 and 0.1
  for (const auto& [damped, f] : {std::pair{false, 0.9}, std::pair{true, 0.9}, std::pair{false, 0.1}}) {
    System s = test::table1_system();
    for (int q = -3; q <= 3; ++q)
      for (int t = -3; t <= 3; ++t) {
        if (std::abs(q) > 3 || std::abs(t) > 3 || std::abs(q + t) > 3) continue;
        s.particles.add(spacing * (q + 0.5 * t), spacing * std::sqrt(3.0) / 2.0 * t, r, 2600.0);
      }
    ASSERT_EQ(s.particles.size(), 37u);
    ContactParams smooth = undamped(table1(0.0));
    smooth.mu = 0.0;
    s.params.specimen = damped ? table1(5.0) : smooth;
    s.params.boundary = s.params.specimen;
    s.params.dt = f * critical_time_step(s.params.specimen, s.particles, damped);
    s.compute_forces();
    const double e0 = elastic_energy(s), m = s.particles.mass(0);
    const std::size_t contacts0 = touching(s);
    const double v_bound = std::sqrt(2.0 * e0 / m);
    double v_max = 0.0, p_max = 0.0, l_max = 0.0, mv_max = 0.0;
    int open_at = -1;
    for (int c = 0; c < 400; ++c) {
      s.compute_forces();
      ASSERT_FALSE(first_non_finite(s)) << first_non_finite(s).message();
      if (open_at < 0 && touching(s) == 0) open_at = c;
      s.integrate();
      const Particles& p = s.particles;
      double px = 0, py = 0, lz = 0;
      for (std::size_t k = 0; k < p.size(); ++k) {
        const double mk = p.mass(k), ik = 1.0 / p.inv_inertia[k];
        v_max = std::max(v_max, std::hypot(p.vx[k], p.vy[k]));
        mv_max = std::max(mv_max, mk * std::hypot(p.vx[k], p.vy[k]));
        px += mk * p.vx[k];
        py += mk * p.vy[k];
        lz += mk * (p.x[k] * p.vy[k] - p.y[k] * p.vx[k]) + ik * p.omega[k];
      }
      p_max = std::max(p_max, std::hypot(px, py));
      l_max = std::max(l_max, std::abs(lz));
    }
    const double k_end = s.kinetic_energy();
    std::printf("%s at %.1f dt_crit: %zu contacts of 20 %% overlap, E0 %.4g J; apart after %d cycles (dt %.3g s); "
                "v_max %.4g m/s (bound %.4g); final kinetic %.4g J (%.4f E0); |P| %.2g, |L| %.2g\n",
                damped ? "damped" : "undamped", f, contacts0, e0, open_at, s.params.dt, v_max, v_bound,
                k_end, k_end / e0, p_max, l_max);
    EXPECT_EQ(contacts0, 90u);
    EXPECT_NEAR(e0, 90 * 0.5 * s.params.specimen.kn * delta * delta, 1e-6 * e0);
    EXPECT_GE(open_at, 0);
    EXPECT_LT(open_at, 200);
    EXPECT_LT(v_max, v_bound);
    EXPECT_LT(p_max, 1e3 * eps * mv_max * 37);
    EXPECT_LT(l_max, 1e3 * eps * mv_max * 37 * 0.1);
    if (damped) {
      EXPECT_LT(k_end, e0);
    } else {
      EXPECT_NEAR(k_end, e0, 0.1 * e0);
      gain[f < 0.5] = k_end / e0 - 1.0;
    }
  }
  EXPECT_GT(gain[0] / gain[1], 40.0);
  EXPECT_LT(gain[0] / gain[1], 160.0);
}


// =============================================================================================
// model only what a scene needs: the kernel variants

TEST(StabilityVariants, EachPickedVariantGivesTheGeneralLawsNumbersOnItsScenes) {
  // The contact law is specialised at compile time (full, no_rolling, frictionless) and the variant
  // is picked once per force pass from the parameters (variant_for): alpha = 0 and M_c = 0 drop the
  // rolling work, mu = c = 0 as well the shear spring, dashpot and slider; cohesion and dashpots
  // are always computed. On a flowing packing (400 discs squeezed out sideways by a lid, a membrane
  // chain across it: contacts open, close, slide and roll at their caps), for each of sixteen
  // parameter sets (with and without friction, rolling, cohesion, dashpots), every cycle, from the
  // same history:
  //  - the picked variant's fast and reference kernels give the same bits;
  //  - the general law (fast and reference) gives the same bits as the picked variant, but for
  //    the sign of zero shear forces and springs without friction (the general law's slider caps
  //    them at +-0, the frictionless variant writes +0): there the values are compared with ==.
  // Both contact classes are compared: specimen (the set's law) and boundary (frictionless).
  EXPECT_EQ(variant_for(table1(0.0)), LawVariant::no_rolling);  // alpha = 0 scenes
  EXPECT_EQ(variant_for(table1(5.0)), LawVariant::full);        // alpha = 5
  {
    ContactParams smooth = table1(0.0);  // membrane contacts, frictionless preparation
    smooth.mu = 0.0;
    EXPECT_EQ(variant_for(smooth), LawVariant::frictionless);
  }
  const Threads one(1);
  const LawVariant general = LawVariant::full;
  // ulps between two doubles of the same sign (0 for +0 and -0)
  auto ulps = [](double x, double y) -> std::int64_t {
    if (x == y) return 0;
    if ((x < 0) != (y < 0)) return std::numeric_limits<std::int64_t>::max();
    const auto ix = std::bit_cast<std::int64_t>(std::abs(x)), iy = std::bit_cast<std::int64_t>(std::abs(y));
    return ix > iy ? ix - iy : iy - ix;
  };
  // bits: every value bit for bit; else the largest distance in ulps (states must be equal)
  auto distance = [&](const ContactList& a, const ContactList& b, std::size_t c, bool bits) -> std::int64_t {
    if (a.state[c] != b.state[c]) return std::numeric_limits<std::int64_t>::max();
    std::int64_t d = 0;
    for (const auto f : {&ContactList::fx, &ContactList::fy, &ContactList::fn, &ContactList::ft,
                         &ContactList::moment, &ContactList::u_s, &ContactList::theta_r}) {
      const double x = (a.*f)[c], y = (b.*f)[c];
      if (bits && !same_bits(x, y)) return std::numeric_limits<std::int64_t>::max();
      d = std::max(d, ulps(x, y));
    }
    for (const std::size_t t : {2 * c, 2 * c + 1}) {  // the torques on i and j
      if (bits && !same_bits(a.torque[t], b.torque[t])) return std::numeric_limits<std::int64_t>::max();
      d = std::max(d, ulps(a.torque[t], b.torque[t]));
    }
    return d;
  };
  for (int code = 0; code < 16; ++code) {
    const bool friction = code & 8, rolling = code & 4, cohesion = code & 2, damping = code & 1;
    ContactParams law = table1(rolling ? 1.5 : 0.0);
    law.mu = friction ? 0.49 : 0.0;
    // cohesion: c = 50 N with friction; without it (c = 0 by definition) the rolling M_c only
    law.cohesion = (cohesion && friction) ? 50.0 : 0.0;
    law.moment_cohesion = (cohesion && (rolling || !friction)) ? 0.01 : 0.0;
    if (!damping) law = undamped(law);
    const bool rolls = rolling || law.moment_cohesion > 0.0;
    const LawVariant expect =
        rolls ? LawVariant::full : (friction ? LawVariant::no_rolling : LawVariant::frictionless);
    ASSERT_EQ(variant_for(law), expect) << "code " << code;
    BoxSpec spec;
    spec.seed = 3 + code;
    spec.v_rand = 0.05;
    spec.w_rand = 10.0;
    spec.side_walls = false;
    spec.lid_speed = 0.2;
    spec.chain_row = 10;  // a membrane chain across the packing: boundary-class contacts
    System s = make_box(spec);
    s.params.specimen = law;
    if (!damping) s.params.boundary = undamped(s.params.boundary);
    std::size_t compared = 0, touch = 0, slide = 0, rslip = 0, differ_kernel = 0, differ_law = 0;
    std::int64_t max_ulps = 0;
    const int cycles = 150;
    for (int n = 0; n < cycles; ++n) {
      s.step();
      const ContactList& cl = s.contacts;
      ContactList fast = cl, ref = cl, full_fast = cl, full_ref = cl;
      bool bits[2] = {true, true};  // per class: compare the general law bit for bit
      int k = 0;
      for (const auto& [lo, hi, p] : {std::tuple{std::size_t{0}, cl.n_specimen, s.params.specimen},
                                      std::tuple{cl.n_specimen, cl.size(), s.params.boundary}}) {
        pair_forces(p, variant_for(p), s.particles, fast, lo, hi, s.params.dt, Kernel::fast);
        pair_forces(p, variant_for(p), s.particles, ref, lo, hi, s.params.dt, Kernel::reference);
        pair_forces(p, general, s.particles, full_fast, lo, hi, s.params.dt, Kernel::fast);
        pair_forces(p, general, s.particles, full_ref, lo, hi, s.params.dt, Kernel::reference);
        bits[k++] = variant_for(p) != LawVariant::frictionless;
      }
      for (std::size_t c = 0; c < cl.size(); ++c) {
        const bool b = bits[c < cl.n_specimen ? 0 : 1];
        differ_kernel += distance(fast, ref, c, true) != 0;
        for (const ContactList* g : {&full_fast, &full_ref}) {
          const std::int64_t d = distance(fast, *g, c, b);
          differ_law += d != 0;
          max_ulps = std::max(max_ulps, d);
        }
        ++compared;
        touch += (fast.state[c] & ContactState::touching) ? 1 : 0;
        slide += (fast.state[c] & ContactState::sliding) ? 1 : 0;
        rslip += (fast.state[c] & ContactState::rolling_slip) ? 1 : 0;
      }
    }
    std::printf("variant f%d r%d c%d d%d: %zu contact evaluations (%zu touching, %zu sliding, %zu "
                "rolling slip); fast vs reference: %zu differ; picked vs general: %zu differ, by "
                "%lld ulp at most\n",
                friction, rolls, cohesion, damping, compared, touch, slide, rslip,
                differ_kernel, differ_law, static_cast<long long>(max_ulps));
    EXPECT_EQ(differ_kernel, 0u) << "code " << code;
    EXPECT_EQ(differ_law, 0u) << "code " << code;
    EXPECT_GT(touch, cycles * 200u);
    EXPECT_GT(slide, cycles * 25u);
    if (rolls && law.alpha > 0.0) {
      EXPECT_GT(rslip, cycles * 2u);
    }
  }
}

}  // namespace
}  // namespace mdem
