// The analysis of a run (analysis.hpp) against independent expectations: exact strain of affine
// fields, zero strain of rigid rotations, the tessellation's areas, band detection on synthetic
// fields with a known band (and a conjugate one), band stress against the boundary stress and the
// contact-based sums, couple stress without rolling resistance.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "mdem/biaxial/analysis.hpp"
#include "mdem/stress.hpp"
#include "packing_support.hpp"

namespace mdem {
namespace {

using analysis::Frame;

/// A frame of n x m inner discs on a jittered square lattice (spacing s, jitter +-j s) in a box.
Frame jittered_frame(int n, int m, double s, double jitter, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * s, jitter * s), ur(0.35 * s, 0.5 * s);
  Frame f;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      f.x.push_back((i + 0.5) * s + u(rng));
      f.y.push_back((j + 0.5) * s + u(rng));
      f.r.push_back(ur(rng));
    }
  const std::size_t k = f.x.size();
  for (auto* v : {&f.vx, &f.vy, &f.omega, &f.theta, &f.sxx, &f.sxy, &f.syx, &f.syy, &f.mx, &f.my}) v->assign(k, 0.0);
  f.group.assign(k, 0);
  f.tracer.assign(k, 0);
  f.coordination.assign(k, 0);
  f.box[0] = 0, f.box[1] = n * s, f.box[2] = 0, f.box[3] = m * s;
  return f;
}

/// frame a mapped by x -> F (x - c) + c + t
Frame mapped(const Frame& a, const Eigen::Matrix2d& F, const Eigen::Vector2d& t) {
  Frame b = a;
  const Eigen::Vector2d c(0.3, 0.7);
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Eigen::Vector2d x = F * (Eigen::Vector2d(a.x[k], a.y[k]) - c) + c + t;
    b.x[k] = x(0), b.y[k] = x(1);
  }
  return b;
}

TEST(LocalStrain, AffineFieldGivesTheExactLagrangeStrainEverywhere) {
  const Frame a = jittered_frame(40, 60, 0.01, 0.3, 1);
  Eigen::Matrix2d F;
  F << 1.012, 0.031, -0.017, 0.962;  // stretch, shear and rotation together
  const Frame b = mapped(a, F, {0.004, -0.002});
  const Eigen::Matrix2d E = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
  // rounding: positions of ~0.5 m carry 1e-16 m, over neighbourhoods ~5 mm across, times the
  // conditioning of small neighbourhoods: ~1e-12
  const double tol = 1e-11;
  for (double radius : {0.012, 0.018, 0.035}) {  // any neighbourhood
    const analysis::StrainField s = analysis::local_strain(a, b, radius);
    std::size_t checked = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (!std::isfinite(s.exx[k])) continue;
      ++checked;
      ASSERT_NEAR(s.exx[k], E(0, 0), tol) << "disc " << k << " radius " << radius;
      ASSERT_NEAR(s.exy[k], E(0, 1), tol);
      ASSERT_NEAR(s.eyy[k], E(1, 1), tol);
      ASSERT_NEAR(s.ev[k], -(E(0, 0) + E(1, 1)), tol);
    }
    // a circle of 1.2 spacings may hold only 2 centres; from ~10 centres on, nearly every disc has a fit
    if (radius > 0.015) {
      EXPECT_GE(checked, a.size() - a.size() / 100) << "strain undefined for > 1 % of the discs";
    }
  }
  // about 10 centres in the circle that neighbour_radius gives for 10
  const std::vector<double> areas = analysis::cell_areas(a);
  const double r10 = analysis::neighbour_radius(a, areas, 10.0);
  EXPECT_NEAR(r10, std::sqrt(10.0 * 0.01 * 0.01 / std::numbers::pi), 1e-12);  // cells tile the box
  const analysis::StrainField s10 = analysis::local_strain(a, b, r10);
  double mean = 0;
  for (auto c : s10.neighbours) mean += c;
  mean /= static_cast<double>(a.size());
  EXPECT_NEAR(mean, 10.0, 1.5);
}

TEST(LocalStrain, RigidRotationGivesZeroStrainAndTheRotation) {
  const Frame a = jittered_frame(30, 30, 0.01, 0.3, 2);
  for (double angle : {0.1, 30.0, -75.0}) {
    const double t = angle * std::numbers::pi / 180.0;
    Eigen::Matrix2d R;
    R << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
    const analysis::StrainField s = analysis::local_strain(a, mapped(a, R, {0.01, 0.02}), 0.02);
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (!std::isfinite(s.exx[k])) continue;
      ASSERT_NEAR(s.exx[k], 0.0, 1e-13);  // exact: E = (R^T R - I)/2 = 0 (small strain would give 1 - cos)
      ASSERT_NEAR(s.exy[k], 0.0, 1e-13);
      ASSERT_NEAR(s.eyy[k], 0.0, 1e-13);
      ASSERT_NEAR(s.spin[k], t, 1e-12);
    }
  }
}

TEST(LocalStrain, UndefinedForMembraneDiscsAndLonelyDiscs) {
  Frame a = jittered_frame(10, 10, 0.01, 0.0, 3);
  a.group[0] = static_cast<std::uint8_t>(Group::membrane_left);
  a.x[99] = 5.0;  // far from every other disc
  const analysis::StrainField s = analysis::local_strain(a, a, 0.015);
  EXPECT_TRUE(std::isnan(s.ev[0]));
  EXPECT_TRUE(std::isnan(s.ev[99]));
  EXPECT_EQ(s.neighbours[99], 1);
  EXPECT_EQ(s.ev[55], 0.0);
}

TEST(Tessellation, CellsTileTheBoxAndEqualTheLatticeCells) {
  // a square lattice of equal discs: every cell is the lattice square
  const Frame sq = jittered_frame(12, 9, 0.01, 0.0, 4);
  Frame eq = sq;
  for (auto& r : eq.r) r = 0.004;
  for (double a : analysis::cell_areas(eq)) ASSERT_NEAR(a, 1e-4, 1e-15);
  // random positions and radii: the radical cells still tile the box
  const Frame j = jittered_frame(40, 25, 0.01, 0.45, 5);
  double sum = 0;
  for (double a : analysis::cell_areas(j)) {
    ASSERT_GT(a, 0.0);
    sum += a;
  }
  EXPECT_NEAR(sum, 0.4 * 0.25, 1e-12);
  // radical, not plain Voronoi: two discs of radii 2 and 1 (cm) 4 cm apart split the box at the
  // power line (d^2 + r1^2 - r2^2)/(2 d) = 2.375 cm from the big one
  Frame two = jittered_frame(2, 1, 0.04, 0.0, 6);
  two.r = {0.02, 0.01};
  two.box[0] = 0, two.box[1] = 0.08, two.box[2] = 0, two.box[3] = 0.04;
  two.x = {0.02, 0.06};
  const auto ar = analysis::cell_areas(two);
  EXPECT_NEAR(ar[0], (0.02 + 0.02375) * 0.04, 1e-15);
  EXPECT_NEAR(ar[1], (0.08 - 0.04375) * 0.04, 1e-15);
}

// Synthetic field: background 1 with noise, a main band of known direction, offset and width, and
// a conjugate band of the same strength that stops half way.
struct SyntheticBand {
  std::vector<double> x, y, g;
  double d50 = 0.01;
};
SyntheticBand synthetic(double angle_deg, double offset, double fwhm, bool conjugate, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, 0.83), uy(0.0, 1.83), noise(-0.4, 0.4);
  SyntheticBand s;
  const double a = angle_deg * std::numbers::pi / 180.0;
  const double nx = std::sin(a), ny = -std::cos(a);
  const double ac = (180.0 - angle_deg) * std::numbers::pi / 180.0;
  const double cnx = std::sin(ac), cny = -std::cos(ac), ctx = std::cos(ac), cty = std::sin(ac);
  const double sigma = fwhm / (2.0 * std::sqrt(2.0 * std::log(2.0)));
  for (int k = 0; k < 16000; ++k) {
    const double x = ux(rng), y = uy(rng);
    const double d = (x - 0.415) * nx + (y - 0.915) * ny - offset;
    double g = 1.0 + 3.0 * std::exp(-d * d / (2 * sigma * sigma));
    if (conjugate) {
      const double dc = (x - 0.415) * cnx + (y - 0.915) * cny;
      const double along = (x - 0.415) * ctx + (y - 0.915) * cty;
      if (along > -0.1 && along < 0.35) g += 3.0 * std::exp(-dc * dc / (2 * sigma * sigma));
    }
    s.x.push_back(x);
    s.y.push_back(y);
    s.g.push_back(g + noise(rng));
  }
  return s;
}

TEST(BandDetection, FindsAKnownBandAndIgnoresAConjugateOne) {
  struct Case {
    double angle, offset, fwhm;
    bool conjugate;
  };
  for (const Case c : {Case{58.0, 0.0, 0.10, false}, Case{58.0, 0.05, 0.10, true}, Case{121.0, -0.08, 0.07, true},
                       Case{45.0, 0.02, 0.14, true}}) {
    const SyntheticBand s = synthetic(c.angle, c.offset, c.fwhm, c.conjugate, 7);
    analysis::BandSearch q;
    q.d50 = s.d50;
    q.window = Scene{}.analysis.search_window;
    const analysis::BandLine L = analysis::detect_band(s.x, s.y, s.g, q);
    SCOPED_TRACE(testing::Message() << "band at " << c.angle << " deg, offset " << c.offset);
    EXPECT_NEAR(L.angle, c.angle, 1.0);
    EXPECT_NEAR(L.inclination, c.angle <= 90 ? c.angle : 180 - c.angle, 1.0);
    // the true centre line passes through (0.415, 0.915) + offset n: its distance from the found line
    EXPECT_NEAR(L.distance(0.415 + c.offset * std::sin(c.angle * std::numbers::pi / 180),
                           0.915 - c.offset * std::cos(c.angle * std::numbers::pi / 180)),
                0.0, s.d50);
    EXPECT_NEAR(L.thickness, c.fwhm, 0.15 * c.fwhm);
    EXPECT_GT(L.nx, 0.0);
    EXPECT_NEAR(L.nx * L.tx + L.ny * L.ty, 0.0, 1e-15);
    EXPECT_NEAR(L.nx * L.ty - L.ny * L.tx, 1.0, 1e-15);  // right-handed band axes
    EXPECT_GT(L.contrast, 1.5);
  }
}

TEST(BandDetection, ObservationBandNumbering) {
  EXPECT_EQ(analysis::band_index(-0.001, 0.03, 8), 4);  // the 4|5 boundary is the centre line
  EXPECT_EQ(analysis::band_index(0.0, 0.03, 8), 5);
  EXPECT_EQ(analysis::band_index(-0.119, 0.03, 8), 1);
  EXPECT_EQ(analysis::band_index(-0.121, 0.03, 8), 0);
  EXPECT_EQ(analysis::band_index(0.119, 0.03, 8), 8);
  EXPECT_EQ(analysis::band_index(0.121, 0.03, 8), 0);
  EXPECT_EQ(analysis::band_index(0.01, 0.0, 8), 0);
  // bands of a finite length along the main band: square cells (length = width) across it
  EXPECT_EQ(analysis::band_index(-0.001, 0.0149, 0.03, 0.03, 8), 4);
  EXPECT_EQ(analysis::band_index(-0.001, -0.0149, 0.03, 0.03, 8), 4);
  EXPECT_EQ(analysis::band_index(-0.001, 0.0151, 0.03, 0.03, 8), 0);
  EXPECT_EQ(analysis::band_index(0.119, -0.0151, 0.03, 0.03, 8), 0);
  EXPECT_EQ(analysis::band_index(0.119, 0.119, 0.03, 0.24, 8), 8);  // one square of 8 bands
  EXPECT_EQ(analysis::band_index(0.119, 0.121, 0.03, 0.24, 8), 0);
  EXPECT_EQ(analysis::band_index(0.05, 1e3, 0.03, 0.0, 8), 6);      // length 0: strips
  const analysis::BandLine L{.angle = 30, .cx = 1.0, .cy = 2.0, .nx = 0.5, .ny = -std::sqrt(0.75),
                             .tx = std::sqrt(0.75), .ty = 0.5};
  EXPECT_NEAR(L.along(1.0 + 3 * L.tx + 2 * L.nx, 2.0 + 3 * L.ty + 2 * L.ny), 3.0, 1e-15);
  EXPECT_NEAR(L.distance(1.0 + 3 * L.tx + 2 * L.nx, 2.0 + 3 * L.ty + 2 * L.ny), 2.0, 1e-15);
}


TEST(BandStress, OneBandOverAUniformSpecimenGivesTheGlobalStress) {
  const int n = 12;
  const double r = 5e-3, delta = 1e-5, kn = 1e8;
  System s = test::square_lattice(n, r, delta);
  s.compute_forces();
  const Frame f = analysis::capture_frame(s);
  const std::vector<double> areas = analysis::cell_areas(f);
  double total = 0;
  for (double a : areas) total += a;
  const double sp = 2.0 * r - delta, side = n * sp - delta;  // the walls' box
  ASSERT_NEAR(total, side * side, 1e-15);
  const std::vector<int> band(f.size(), 1);
  analysis::BandLine axes;
  axes.nx = 1, axes.ny = 0, axes.tx = 0, axes.ty = 1;
  const auto b = analysis::band_stresses(f, areas, band, 1, axes, 2 * r);
  ASSERT_EQ(b.size(), 1u);
  ASSERT_EQ(b[0].discs, static_cast<std::size_t>(n * n));
  // the global (boundary) stress of the same volume: (1/V) sum over wall contacts x_c (x) f_wall
  Eigen::Matrix2d boundary = Eigen::Matrix2d::Zero();
  for (const auto& e : s.wall_contacts.entries) {
    if (!e.result.touching) continue;
    const Eigen::Vector2d nrm(e.nx, e.ny), t(-e.ny, e.nx);
    const Eigen::Vector2d xc = Eigen::Vector2d(s.particles.x[e.particle], s.particles.y[e.particle]) +
                               (r - 0.5 * e.delta) * nrm;
    boundary += xc * (e.result.fn * nrm + e.result.ft * t).transpose();
  }
  boundary /= total;
  const double sigma0 = kn * delta / sp;
  EXPECT_NEAR((b[0].sigma - boundary).norm(), 0.0, 1e-9 * sigma0);
  EXPECT_NEAR(b[0].sigma(0, 0), sigma0, 2e-4 * sigma0);  // the contact points lie delta/2 beyond the walls
  EXPECT_NEAR(b[0].sigma_1, b[0].sigma_2, 1e-9 * sigma0);
  EXPECT_EQ(b[0].couple_band(0), 0.0);
  // band axes rotated by 30 deg: an isotropic stress stays the same in any axes
  axes.nx = std::cos(0.5236), axes.ny = std::sin(0.5236), axes.tx = -axes.ny, axes.ty = axes.nx;
  const auto b30 = analysis::band_stresses(f, areas, band, 1, axes, 2 * r);
  EXPECT_NEAR(b30[0].sigma_band(0, 0), sigma0, 2e-4 * sigma0);
  EXPECT_NEAR(b30[0].sigma_band(0, 1), 0.0, 1e-9 * sigma0);
}

TEST(BandStress, ContactAndParticleSumsAgreeAndCoupleStressVanishesWithoutRolling) {
  for (double alpha : {0.0, 5.0}) {
    test::BoxSpec spec;
    spec.nx = 24, spec.ny = 24, spec.alpha = alpha, spec.lid_speed = 0.05;
    System s = test::make_box(spec);
    for (int c = 0; c < 300; ++c) s.step();  // flowing, far from equilibrium
    s.compute_forces();
    const Frame f = analysis::capture_frame(s);
    const std::vector<double> areas = analysis::cell_areas(f);
    // two bands: the halves on either side of an inclined line through the middle
    analysis::BandLine L;
    const double a = 1.0;  // rad
    L.tx = std::cos(a), L.ty = std::sin(a), L.nx = L.ty, L.ny = -L.tx;
    L.cx = 0.5 * (f.box[0] + f.box[1]), L.cy = 0.5 * (f.box[2] + f.box[3]);
    std::vector<int> band(f.size());
    for (std::size_t k = 0; k < f.size(); ++k) band[k] = L.distance(f.x[k], f.y[k]) < 0 ? 1 : 2;
    const auto bs = analysis::band_stresses(f, areas, band, 2, L, 0.01);
    const auto records = analysis::contact_records(s);
    for (int k = 1; k <= 2; ++k) {
      std::vector<std::uint8_t> in(f.size());
      for (std::size_t id = 0; id < f.size(); ++id) in[id] = band[id] == k;
      const Eigen::Matrix2d pair = analysis::contact_stress_sum(f, records, in) / bs[k - 1].volume;
      const double scale = bs[k - 1].sigma.norm();
      ASSERT_GT(scale, 1e3);
      EXPECT_NEAR((pair - bs[k - 1].sigma).norm(), 0.0, 1e-11 * scale) << "band " << k;
      if (alpha == 0.0) {
        EXPECT_EQ(bs[k - 1].couple(0), 0.0);
        EXPECT_EQ(bs[k - 1].couple(1), 0.0);
        EXPECT_EQ(bs[k - 1].couple_norm, 0.0);
      } else {
        EXPECT_GT(bs[k - 1].couple.norm(), 0.0);  // the control: moments do enter when alpha > 0
      }
    }
    // the two bands' volumes tile the box
    EXPECT_NEAR(bs[0].volume + bs[1].volume, (f.box[1] - f.box[0]) * (f.box[3] - f.box[2]), 1e-12);
  }
}

TEST(BandStress, PrincipalDirectionOfARotatedUniaxialStress) {
  // one disc with a stress sum of a uniaxial compression along a direction 20 deg CCW from vertical
  Frame f = jittered_frame(1, 1, 0.01, 0.0, 8);
  const double t = 20.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d d(-std::sin(t), std::cos(t));
  const Eigen::Matrix2d S = 1e-4 * 3e5 * d * d.transpose() + 1e-4 * 1e5 * Eigen::Matrix2d::Identity();
  f.sxx[0] = S(0, 0), f.sxy[0] = S(0, 1), f.syx[0] = S(1, 0), f.syy[0] = S(1, 1);
  analysis::BandLine axes;
  axes.nx = 1, axes.ny = 0, axes.tx = 0, axes.ty = 1;
  const std::vector<double> areas{1e-4};
  const std::vector<int> band{1};
  const auto b = analysis::band_stresses(f, areas, band, 1, axes, 0.01);
  EXPECT_NEAR(b[0].sigma_1, 4e5, 1e-6);
  EXPECT_NEAR(b[0].sigma_2, 1e5, 1e-6);
  EXPECT_NEAR(b[0].major_from_vertical, 20.0, 1e-9);
}

}  // namespace
}  // namespace mdem
