// Tests of the stress and couple stress (kernels/include/mdem/stress.hpp): a uniformly compressed
// square lattice against its analytic stress and its wall stress, the particle sums against the
// pair sums and against the boundary for any state, a set of discs against the pair form of its
// own contacts, the couple stress with and without rolling resistance, the non-symmetric part of
// a sheared pair, and the signs (compression positive).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "mdem/stress.hpp"
#include "mdem/system.hpp"
#include "packing_support.hpp"

namespace mdem {
namespace {

using test::BoxSpec;
using test::make_box;
using test::Threads;

constexpr double eps = std::numeric_limits<double>::epsilon();

std::vector<std::uint8_t> all_discs(const Particles& p) { return std::vector<std::uint8_t>(p.size(), 1); }

// Boundary sum: sum over the touching wall contacts of x_c (x) f_wall, x_c the contact point
// (arm r - delta/2 from the centre along the normal to the wall), f_wall the force on the wall.
Eigen::Matrix2d wall_sum(const System& s) {
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  for (const auto& e : s.wall_contacts.entries) {
    if (!e.result.touching) continue;
    const std::size_t k = e.particle;
    const Eigen::Vector2d n(e.nx, e.ny), t(-e.ny, e.nx);
    const Eigen::Vector2d xc = Eigen::Vector2d(s.particles.x[k], s.particles.y[k]) +
                               (s.particles.radius[k] - 0.5 * e.delta) * n;
    m += xc * (e.result.fn * n + e.result.ft * t).transpose();
  }
  return m;
}


TEST(StressLattice, CompressedSquareLatticeAnalyticAndWallStress) {
  const int n = 10;
  const double r = 5e-3, delta = 1e-5, kn = 1e8;
  System s = test::square_lattice(n, r, delta);
  s.compute_forces();
  const Particles& p = s.particles;
  // overlaps are recovered from positions of ~0.1 m: force rounding k_n 4 eps 0.1 m
  const double f_round = kn * 4.0 * eps * 0.1;
  for (std::size_t k = 0; k < p.size(); ++k) {  // static equilibrium: the premise
    ASSERT_NEAR(p.fx[k], 0.0, 8 * f_round);
    ASSERT_NEAR(p.fy[k], 0.0, 8 * f_round);
  }
  ASSERT_EQ(s.contacts.touching_count(0, s.contacts.size()), static_cast<std::size_t>(2 * n * (n - 1)));
  ASSERT_EQ(s.wall_contacts.touching(0) + s.wall_contacts.touching(2), static_cast<std::size_t>(2 * n));

  const double sp = 2.0 * r - delta, volume = (n * sp) * (n * sp);
  const auto sums = disc_stress_sums(p, s.contacts, s.wall_contacts);
  const StressResult all = set_stress(sums, all_discs(p), volume);
  const double sigma0 = kn * delta / sp;  // Pa, 1.0e5
  const double tol = sigma0 * 1e-9;  // the overlap's relative rounding eps 0.1 m/delta = 2e-12, and sums
  EXPECT_NEAR(all.sigma(0, 0), sigma0, tol);  // sigma_xx = the paper's sigma_22
  EXPECT_NEAR(all.sigma(1, 1), sigma0, tol);  // sigma_yy = the paper's sigma_11
  EXPECT_NEAR(all.sigma(0, 1), 0.0, tol);
  EXPECT_NEAR(all.sigma(1, 0), 0.0, tol);
  EXPECT_GT(all.sigma(0, 0), 0.0);  // compression positive
  EXPECT_EQ(all.couple(0), 0.0);    // no relative rotation: no rolling moment
  EXPECT_EQ(all.couple(1), 0.0);

  // the boundary stress: (1/V) sum over wall contacts of x_c (x) f_wall, and the same from the
  // wall loads: sigma_xx = load(left) (x_c,right - x_c,left)/V with x_c delta/2 beyond the walls
  const Eigen::Matrix2d boundary = wall_sum(s) / volume;
  EXPECT_NEAR((boundary - all.sigma).norm(), 0.0, tol);
  const double span = n * sp;  // between the contact points on opposite walls
  EXPECT_NEAR(s.wall_load(2) * span / volume, sigma0, tol);
  EXPECT_NEAR(s.wall_load(0) * span / volume, sigma0, tol);
  EXPECT_NEAR(s.wall_load(2), n * kn * delta, n * f_round);

  // a band of rows (a set of discs) sees the same uniform stress in its own volume k n s^2
  std::vector<std::uint8_t> band(p.size(), 0);
  int members = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const int row = static_cast<int>(std::lround((p.y[k] - 0.02) / sp));
    if (row >= 3 && row < 6) {
      band[k] = 1;
      ++members;
    }
  }
  ASSERT_EQ(members, 3 * n);
  const StressResult b = set_stress(sums, band, members * sp * sp);
  EXPECT_NEAR(b.sigma(0, 0), sigma0, tol);
  EXPECT_NEAR(b.sigma(1, 1), sigma0, tol);
  EXPECT_NEAR(b.sigma(0, 1), 0.0, tol);

  // anisotropic: squeeze only vertically (lid lowered by another 1e-5 m): the rows press harder
  s.walls[1].wall.py -= 1e-5;
  s.compute_forces();
  const auto sums2 = disc_stress_sums(p, s.contacts, s.wall_contacts);
  const StressResult aniso = set_stress(sums2, all_discs(p), volume);
  // not in equilibrium any more (only the top row feels the lid): check against the boundary
  // identity below instead; here only the signs and the order
  EXPECT_GT(aniso.sigma(1, 1), aniso.sigma(0, 0));
  EXPECT_GT(aniso.sigma(0, 0), 0.0);
}

// Any state: sum_p S_p = sum_walls x_c (x) f_wall + sum_p x_p (x) F_p, F_p the contact force on
// disc p (-(x_c - x_p) (x) f summed: the disc-disc terms share x_c and cancel). In equilibrium
// (F_p = 0) the particle sum is the boundary stress.
TEST(StressIdentity, ParticleSumsEqualBoundaryPlusNetForceMoments) {
  const Threads one(1);
  BoxSpec spec;
  spec.nx = 12;
  spec.ny = 10;
  spec.seed = 31;
  spec.lid_speed = 0.3;  // a loaded, moving state
  System s = make_box(spec);
  for (int n = 0; n < 300; ++n) s.step();
  s.compute_forces();
  const Particles& p = s.particles;
  const auto sums = disc_stress_sums(p, s.contacts, s.wall_contacts);
  const StressResult lhs = set_stress(sums, all_discs(p), 1.0);
  Eigen::Matrix2d rhs = wall_sum(s);
  for (std::size_t k = 0; k < p.size(); ++k)
    rhs += Eigen::Vector2d(p.x[k], p.y[k]) * Eigen::Vector2d(p.fx[k], p.fy[k]).transpose();
  // rounding: each contact force enters with a lever of up to |x| ~ 0.1 m and cancels between
  // its ends; 16 eps x 0.2 m x sum |f|
  double sum_f = 0.0;
  for (std::size_t c = 0; c < s.contacts.size(); ++c) sum_f += std::hypot(s.contacts.fx[c], s.contacts.fy[c]);
  for (const auto& e : s.wall_contacts.entries) sum_f += std::abs(e.result.fn) + std::abs(e.result.ft);
  const double tol = 16.0 * eps * 0.2 * sum_f;
  EXPECT_NEAR((lhs.sigma - rhs).norm(), 0.0, tol) << lhs.sigma << "\nvs\n" << rhs;
  // the net-force term is not negligible here (the test says something): the state is dynamic
  EXPECT_GT((lhs.sigma - wall_sum(s)).norm(), 1e6 * tol);
  EXPECT_GT(s.contacts.touching_count(0, s.contacts.size()), 100u);
}

TEST(StressIdentity, SetStressOfAllDiscsEqualsPairStress) {
  // No walls: every contact is a disc-disc contact, split between its two discs at the contact
  // point (arms a_i + a_j = l), so the particle sums add up to the pair sum l (x) f exactly up to
  // rounding, the couple stress likewise (-l M). Friction and rolling resistance on, after some
  // cycles: shear forces and rolling moments present, the tensor not symmetric.
  const Threads one(1);
  BoxSpec spec;
  spec.nx = 12;
  spec.ny = 12;
  spec.seed = 32;
  spec.alpha = 1.0;
  System s = make_box(spec);
  s.walls.clear();
  for (int n = 0; n < 200; ++n) s.step();
  s.compute_forces();
  const Particles& p = s.particles;
  const double volume = 0.013;  // any: both sides divide by it
  const auto sums = disc_stress_sums(p, s.contacts, s.wall_contacts);
  const StressResult a = set_stress(sums, all_discs(p), volume);
  const StressResult b = pair_stress(p, s.contacts, 0, s.contacts.size(), volume);
  double scale_f = 0.0, scale_m = 0.0;  // sum of l |f| and l |M| over the contacts
  for (std::size_t c = 0; c < s.contacts.size(); ++c) {
    const double l = std::hypot(p.x[s.contacts.j[c]] - p.x[s.contacts.i[c]], p.y[s.contacts.j[c]] - p.y[s.contacts.i[c]]);
    scale_f += l * std::hypot(s.contacts.fx[c], s.contacts.fy[c]);
    scale_m += l * std::abs(s.contacts.moment[c]);
  }
  const double tol_s = 16.0 * eps * scale_f / volume, tol_m = 16.0 * eps * scale_m / volume;
  EXPECT_NEAR((a.sigma - b.sigma).norm(), 0.0, tol_s) << a.sigma << "\nvs\n" << b.sigma;
  EXPECT_NEAR((a.couple - b.couple).norm(), 0.0, tol_m) << a.couple << "\nvs\n" << b.couple;
  // the sums were not trivial
  EXPECT_GT(std::abs(b.sigma(0, 1) - b.sigma(1, 0)), 1e6 * tol_s);  // non-symmetric part
  EXPECT_GT(b.couple.norm(), 1e6 * tol_m);
}

TEST(StressIdentity, SetOfDiscsEqualsPairStressOfItsContacts) {
  // Two clusters that never meet, in one system; and the first cluster alone in another. The
  // first cluster's discs move identically in both (contacts are computed on their own and
  // summed in partner-id order), so the particle-based stress of that set in the big system
  // equals the pair form over the contacts of the small one.
  const Threads one(1);
  BoxSpec spec;
  spec.nx = 8;
  spec.ny = 8;
  spec.seed = 33;
  spec.v_rand = 0.02;  // slow: the free cluster stays in contact for the run
  spec.w_rand = 5.0;
  System single = make_box(spec);
  single.walls.clear();
  // without walls the squeezed lattice flies apart; an inward drift keeps it together a while
  for (std::size_t k = 0; k < single.particles.size(); ++k) {
    single.particles.vx[k] -= 20.0 * (single.particles.x[k] - 0.04);
    single.particles.vy[k] -= 20.0 * (single.particles.y[k] - 0.035);
  }
  System both = single;
  const std::size_t n_a = both.particles.size();
  {
    BoxSpec other = spec;
    other.seed = 34;
    const System b = make_box(other);
    for (std::size_t k = 0; k < b.particles.size(); ++k) {
      const std::uint32_t id = both.particles.add(b.particles.x[k] + 1.0, b.particles.y[k],
                                                  b.particles.radius[k], 2600.0);
      both.particles.vx[id] = b.particles.vx[k];
      both.particles.vy[id] = b.particles.vy[k];
      both.particles.omega[id] = b.particles.omega[k];
    }
  }
  for (int n = 0; n < 25; ++n) {  // the implosion peaks after 20 to 30 cycles, then rebounds
    single.step();
    both.step();
  }
  single.compute_forces();
  both.compute_forces();
  std::vector<std::uint8_t> mask(both.particles.size(), 0);
  for (std::size_t k = 0; k < both.particles.size(); ++k) mask[k] = both.particles.id[k] < n_a ? 1 : 0;
  const double volume = 0.005;
  const StressResult set = set_stress(disc_stress_sums(both.particles, both.contacts, both.wall_contacts), mask, volume);
  const StressResult pair = pair_stress(single.particles, single.contacts, 0, single.contacts.size(), volume);
  double scale = 0.0;
  for (std::size_t c = 0; c < single.contacts.size(); ++c) scale += 0.01 * std::hypot(single.contacts.fx[c], single.contacts.fy[c]);
  EXPECT_NEAR((set.sigma - pair.sigma).norm(), 0.0, 16.0 * eps * scale / volume);
  EXPECT_NEAR((set.couple - pair.couple).norm(), 0.0, 16.0 * eps * scale / volume);
  EXPECT_GT(single.contacts.touching_count(0, single.contacts.size()), 50u);
  EXPECT_GT(pair.sigma.norm(), 1e3);  // Pa: the cluster was loaded
  EXPECT_GT(pair.couple.norm(), 0.0);
  // and the two sets together are the whole
  std::vector<std::uint8_t> rest(mask.size());
  for (std::size_t k = 0; k < mask.size(); ++k) rest[k] = 1 - mask[k];
  const auto sums = disc_stress_sums(both.particles, both.contacts, both.wall_contacts);
  const StressResult whole = set_stress(sums, all_discs(both.particles), volume);
  const StressResult other = set_stress(sums, rest, volume);
  EXPECT_NEAR((whole.sigma - set.sigma - other.sigma).norm(), 0.0, 1e-9 * whole.sigma.norm());
}

TEST(StressCouple, ZeroWithoutRollingResistance) {
  // alpha = 0 (free rolling): the rolling element is absent, every moment is zero, the couple
  // stress is exactly zero, while friction (and so the torques -a T) are there.
  for (const double alpha : {0.0, 1.0}) {
    const Threads one(1);
    BoxSpec spec;
    spec.nx = 10;
    spec.ny = 10;
    spec.seed = 35;
    spec.alpha = alpha;
    spec.lid_speed = 0.3;
    System s = make_box(spec);
    for (int n = 0; n < 300; ++n) s.step();
    s.compute_forces();
    const auto sums = disc_stress_sums(s.particles, s.contacts, s.wall_contacts);
    const StressResult set = set_stress(sums, all_discs(s.particles), 0.01);
    const StressResult pair = pair_stress(s.particles, s.contacts, 0, s.contacts.size(), 0.01);
    double max_torque = 0.0;
    for (std::size_t c = 0; c < s.contacts.size(); ++c) max_torque = std::max(max_torque, std::abs(s.contacts.torque_i(c)));
    EXPECT_GT(max_torque, 1e-3);  // N m: sliding friction acts on the rotations
    if (alpha == 0.0) {
      EXPECT_EQ(set.couple(0), 0.0);
      EXPECT_EQ(set.couple(1), 0.0);
      EXPECT_EQ(pair.couple(0), 0.0);
      EXPECT_EQ(pair.couple(1), 0.0);
    } else {
      EXPECT_GT(set.couple.norm(), 1.0);  // N/m: with rolling resistance it is there
    }
  }
}

TEST(StressPair, ShearedPairNonSymmetricAndCoupleSigns) {
  // Two discs along x (i at the origin, j at +l), a shear spring u_s and a rolling spring
  // theta_r: N = k_n delta, T = -k_s u_s (on j along t = +y), M = -k_r theta_r (on i).
  // sigma = (1/V) l n (x) (N n + T t) = (1/V) [[l N, l T], [0, 0]]: the shear shows up in
  // sigma_xy only, sigma_yx = 0; couple m = (1/V) l n (-M) = (l k_r theta_r/V, 0).
  System s = test::table1_system();
  const double r = 5e-3, delta = 1e-5, l = 2 * r - delta;
  s.particles.add(0.0, 0.0, r, 2600.0);
  s.particles.add(l, 0.0, r, 2600.0);
  s.params.specimen = test::table1(5.0);
  s.params.reorder = false;
  s.compute_forces();
  ASSERT_EQ(s.contacts.size(), 1u);
  const double u_s = 2e-6, theta_r = 1e-4;
  s.contacts.u_s[0] = u_s;
  s.contacts.theta_r[0] = theta_r;
  s.compute_forces();  // at rest: the springs keep their values
  const ContactParams& c = s.params.specimen;
  const double N = c.kn * delta, T = -c.ks * u_s, M = -c.kr * theta_r;
  ASSERT_NEAR(s.contacts.fn[0], N, N * 1e-9);
  ASSERT_NEAR(s.contacts.ft[0], T, std::abs(T) * 1e-12);
  ASSERT_NEAR(s.contacts.moment[0], M, std::abs(M) * 1e-12);
  const double volume = 2e-4;
  const StressResult pr = pair_stress(s.particles, s.contacts, 0, 1, volume);
  const StressResult st = set_stress(disc_stress_sums(s.particles, s.contacts, s.wall_contacts),
                                     all_discs(s.particles), volume);
  const double tol = 1e-9 * l * N / volume;
  for (const StressResult* x : {&pr, &st}) {
    EXPECT_NEAR(x->sigma(0, 0), l * N / volume, tol);
    EXPECT_NEAR(x->sigma(0, 1), l * T / volume, tol);  // plane normal x, force along y
    EXPECT_NEAR(x->sigma(1, 0), 0.0, tol);
    EXPECT_NEAR(x->sigma(1, 1), 0.0, tol);
    EXPECT_NEAR(x->couple(0), -l * M / volume, 1e-9 * std::abs(l * M / volume));
    EXPECT_NEAR(x->couple(1), 0.0, 1e-9 * std::abs(l * M / volume));
  }
  EXPECT_GT(pr.sigma(0, 0), 0.0);  // a compressed pair: compression positive
  EXPECT_LT(pr.sigma(0, 1), 0.0);  // T < 0 for u_s > 0
  // a pair in tension cannot occur (no-tension joint): separated by a gap, nothing at all
  s.particles.x[1] = 2 * r + 1e-5;
  s.compute_forces();
  const StressResult apart = pair_stress(s.particles, s.contacts, 0, s.contacts.size(), volume);
  EXPECT_EQ(apart.sigma.norm(), 0.0);
}

}  // namespace
}  // namespace mdem
