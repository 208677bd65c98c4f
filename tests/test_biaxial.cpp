// The biaxial protocol (biaxial/, mdem/biaxial/*.hpp), piece by piece and against independent
// expectations: the specimen generator, the frame shrink, the membranes, the pair classes, the
// measures on lattices whose contacts are known, the servo's speed, its target correction and the
// equilibrium test, the reference key, the loading schedules (constant_rate stages and rows,
// step_relax steps landed on their targets), and the phases and the compression on the small scene
// through a recording observer (no files).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "mdem/biaxial/compression.hpp"
#include "mdem/biaxial/laws.hpp"
#include "mdem/biaxial/loading.hpp"
#include "mdem/biaxial/measures.hpp"
#include "mdem/biaxial/membranes.hpp"
#include "mdem/biaxial/pair_classes.hpp"
#include "mdem/biaxial/phases.hpp"
#include "mdem/biaxial/platens.hpp"
#include "mdem/biaxial/reference.hpp"
#include "mdem/biaxial/servo.hpp"
#include "mdem/biaxial/specimen.hpp"
#include "mdem/integrate.hpp"
#include "mdem/contacts.hpp"
#include "mdem/particles.hpp"
#include "mdem/scene.hpp"
#include "packing_support.hpp"

namespace mdem {
namespace {

constexpr double pi = std::numbers::pi;

std::filesystem::path source_dir() {
  const char* s = std::getenv("MDEM_SOURCE_DIR");
  return s ? std::filesystem::path(s) : std::filesystem::path(MDEM_SOURCE_DIR_FALLBACK);
}

/// The small scene of scenes/ (500 discs), with overrides.
Scene small_scene(std::vector<std::string> sets = {}) {
  return load_scene(source_dir() / "scenes" / "small_biaxial.toml", sets);
}

// ---------------------------------------------------------------------------------------------
// the specimen

TEST(BiaxialGeneration, SameSeedSameSpecimenBitForBit) {
  SpecimenSpec s = specimen_spec(Scene{});
  s.count = 400;
  s.initial_scale = 0.7;  // 400 discs at 0.75 x their radii do not fit this frame
  s.width = 0.15;
  s.height = 0.15 * 1.85 / 0.85 * 0.6;
  s.seed = 7;
  const DiscSet a = random_discs(s), b = random_discs(s);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.r, b.r);
  s.seed = 8;
  const DiscSet c = random_discs(s);
  EXPECT_NE(a.x, c.x);
  // equal numbers of each radius, no overlap at the placement scale, inside the frame
  const auto counts = radius_counts(s);
  EXPECT_EQ(counts, (std::vector<std::size_t>{134, 133, 133}));
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    const double ri = a.r[i] * s.initial_scale;
    EXPECT_GE(a.x[i], ri);
    EXPECT_LE(a.x[i], s.width - ri);
    for (std::size_t j = i + 1; j < a.x.size(); ++j) {
      const double rj = a.r[j] * s.initial_scale;
      ASSERT_GE(std::hypot(a.x[i] - a.x[j], a.y[i] - a.y[j]), ri + rj) << i << " " << j;
    }
  }
}

// specimen_spec generates in the frame shrunk (same aspect ratio) so that the discs at full size fill
// preparation.frame_solid_fraction of it: the expected disc area over the frame is that fraction.
TEST(BiaxialSpecimen, TheFrameShrinksToTheSolidFractionAndKeepsItsAspect) {
  const Scene sc;
  const SpecimenSpec s = specimen_spec(sc);
  const auto counts = radius_counts(s);
  double disc_area = 0.0;
  for (std::size_t k = 0; k < counts.size(); ++k) disc_area += static_cast<double>(counts[k]) * pi * s.radii[k] * s.radii[k];
  // 15840 discs, 5280 of each radius: the expected area is the area exactly
  EXPECT_NEAR(disc_area / (s.width * s.height), sc.preparation.frame_solid_fraction, 1e-12);
  EXPECT_NEAR(s.height / s.width, sc.specimen.height / sc.specimen.width, 1e-14);
  EXPECT_EQ(s.initial_scale, sc.preparation.initial_scale);
  EXPECT_EQ(s.count, 15840u);
  // a target below the frame's own solid fraction keeps the frame
  const Scene loose = parse_scene("", "t", {"preparation.frame_solid_fraction=0.5"});
  EXPECT_EQ(specimen_spec(loose).width, loose.specimen.width);
  EXPECT_EQ(specimen_spec(loose).height, loose.specimen.height);
}

// A particle file's discs stay where the file puts them (negative coordinates too), with their
// velocities; the walls go around their bounding box.
TEST(BiaxialSpecimen, FileDiscsKeepTheirCoordinatesAndVelocities) {
  System sys = scene_system(Scene{});
  DiscSet d;
  d.x = {10.10, 10.13};
  d.y = {-0.20, -0.21};
  d.r = {0.005, 0.004};
  d.vx = {1.0, -1.0};
  d.vy = {0.5, 0.0};
  d.omega = {3.0, 0.0};
  const Box b = add_discs(sys, d, 2600.0);
  EXPECT_EQ(b.x0, 10.10 - 0.005);
  EXPECT_EQ(b.x1, 10.13 + 0.004);
  EXPECT_EQ(b.y0, -0.21 - 0.004);
  EXPECT_EQ(b.y1, -0.20 + 0.005);
  for (std::uint32_t id = 0; id < 2; ++id) {
    const std::uint32_t k = sys.particles.index_of[id];
    EXPECT_EQ(sys.particles.x[k], d.x[id]);
    EXPECT_EQ(sys.particles.y[k], d.y[id]);
    EXPECT_EQ(sys.particles.vx[k], d.vx[id]);
    EXPECT_EQ(sys.particles.omega[k], d.omega[id]);
  }
  const auto walls = frame_walls(b.x0, b.y0, b.x1, b.y1, table1_law(0.0), smooth_law(Scene{}));
  // every disc inside, the two extreme ones touching their walls (gap 0 to rounding)
  for (const WallSpec& w : walls)
    for (std::size_t k = 0; k < 2; ++k) EXPECT_GE(w.wall.gap(d.x[k], d.y[k], d.r[k]), -1e-15);
  EXPECT_NEAR(walls[wall_left].wall.gap(d.x[0], d.y[0], d.r[0]), 0.0, 1e-15);
  EXPECT_NEAR(walls[wall_right].wall.gap(d.x[1], d.y[1], d.r[1]), 0.0, 1e-15);
  EXPECT_NEAR(walls[wall_bottom].wall.gap(d.x[1], d.y[1], d.r[1]), 0.0, 1e-15);
  EXPECT_NEAR(walls[wall_top].wall.gap(d.x[0], d.y[0], d.r[0]), 0.0, 1e-15);
}

// The compaction's walls have nothing to push until they reach the discs: for the paper's frame
// (generated at the packed density) no travel; for 800 discs in the paper's frame as given
// (frame_solid_fraction = 0) both wall pairs close by d with (0.85 - d)(1.85 - d) = A / 0.835, at
// 2 x 0.05 m/s. (Measured at main 553ac83: no equilibrium in 400000 cycles, the walls at
// 0.0716 m x 1.1221 m.)
TEST(BiaxialSpecimen, TheCompactionEstimateClosesTheFrameOntoThePackedDiscs) {
  const double dt = 2e-5;
  const CompactionEstimate paper = estimate_compaction(Scene{}, dt);
  EXPECT_NEAR(paper.travel, 0.0, 1e-9);
  EXPECT_NEAR(paper.cycles, 0.0, 1e-2);
  EXPECT_NEAR(paper.solid_fraction, 0.835, 1e-12);

  const Scene loose = parse_scene("", "t", {"specimen.count=800", "specimen.width=0.85", "specimen.height=1.85",
                                            "preparation.frame_solid_fraction=0"});
  const CompactionEstimate e = estimate_compaction(loose, dt);
  const double area = 800.0 * pi * (16e-6 + 25e-6 + 36e-6) / 3.0;  // the discs' expected area
  EXPECT_NEAR(e.solid_fraction, area / (0.85 * 1.85), 1e-12);
  EXPECT_NEAR((0.85 - e.travel) * (1.85 - e.travel), area / 0.835, 1e-12);
  EXPECT_NEAR(e.packed_width, 0.85 - e.travel, 1e-15);
  EXPECT_NEAR(e.cycles, e.travel / (2 * 0.05 * dt), 1e-6);
  EXPECT_NEAR(e.packed_width, 0.0716, 0.002);  // the measured compaction
  EXPECT_GT(e.cycles, 350000.0);
}

// ---------------------------------------------------------------------------------------------
// the membranes and the pair classes

// ---------------------------------------------------------------------------------------------
// the critical time steps of a scene: every stiffness it has

// (sqrt(l_c^2 + 4 l_k) - l_c)/l_k: the largest step of x'' + l_c x' + l_k x = 0 under the leapfrog
double leapfrog_root(double l_k, double l_c) { return (std::sqrt(l_c * l_c + 4.0 * l_k) - l_c) / l_k; }

TEST(BiaxialTimeSteps, TheDefaultSceneKeepsItsStepsAndNamesTheirKeys) {
  const Scene sc;
  const TimeSteps t = time_steps(sc, sc.specimen.radii);
  const double r = 0.004, m = disc_mass(r, 2600.0), inertia = 0.5 * m * r * r;
  // the compression: the 4 mm disc's rotation with its rolling spring and dashpot (1.4802e-5 s,
  // test_integrate), set by the rolling dashpot eta_r; the preparation's: its translation (2.3134e-5 s)
  EXPECT_EQ(t.critical, critical_time_step(specimen_law(sc), m, inertia, r, true, 4));
  EXPECT_EQ(t.limit.key, "contact.eta_r");
  EXPECT_NEAR(t.critical, 1.4802e-5, 0.0001e-5);
  Particles probe;
  for (double ri : sc.specimen.radii) probe.add(0, 0, ri, 2600.0);
  EXPECT_EQ(t.preparation_critical, critical_time_step(preparation_law(sc), probe, false, 4));  // the membranes do not limit it
  EXPECT_EQ(t.preparation_limit.key, "contact.kn");
  EXPECT_EQ(t.preparation, 0.85 * t.preparation_critical);  // 1.97e-5 s < 2 time.dt
  EXPECT_NEAR(t.preparation, 1.966e-5, 0.001e-5);
}

// membrane.k_link = 1e10 N/m: a chain disc (8 mm, 2600 kg/m^3) between two links, with four
// frictionless contacts with the specimen: l_k = (4 k + 8 k_n)/m, l_c = (4 c_link + 8 c_n)/m with
// c = 2 zeta sqrt((m/2) k): 6.58e-6 s, below time.dt; the preparation's step follows it.
TEST(BiaxialTimeSteps, StiffMembraneLinksSetTheCriticalStep) {
  const Scene sc = parse_scene("", "t", {"membrane.k_link=1e10"});
  const TimeSteps t = time_steps(sc, sc.specimen.radii);
  const double m = disc_mass(0.008, 2600.0), k = 1e10, kn = 1e8;
  const double c_link = 2 * 0.05 * std::sqrt(0.5 * m * k), cn = 2 * 0.05 * std::sqrt(0.5 * m * kn);
  const double expected = leapfrog_root((4 * k + 8 * kn) / m, (4 * c_link + 8 * cn) / m);
  EXPECT_NEAR(t.critical, expected, 1e-12 * expected);
  EXPECT_NEAR(t.critical, 6.58e-6, 0.01e-6);
  EXPECT_LT(t.critical, std::sqrt(m / k));  // below the undamped links' own bound
  EXPECT_EQ(t.limit.key, "membrane.k_link");
  EXPECT_EQ(t.preparation_limit.key, "membrane.k_link");
  EXPECT_NEAR(t.preparation_critical, expected, 1e-12 * expected);  // the consolidation has the links too
  EXPECT_EQ(t.preparation, 0.85 * t.preparation_critical);
  Particles discs;  // generate() sets its step from the specimen's discs: the links still count
  for (double ri : sc.specimen.radii) discs.add(0, 0, ri, 2600.0);
  EXPECT_EQ(preparation_dt(sc, discs), t.preparation);
  // light chain discs against the specimen's k_n: the key is their size
  const TimeSteps light = time_steps(parse_scene("", "t", {"membrane.density=10"}), sc.specimen.radii);
  EXPECT_EQ(light.limit.key, "membrane.radius");
}

// wall.alpha gives the platen contacts a rolling spring and dashpot (contact.kr, contact.eta_r) that
// the discs' contacts lack when contact.alpha = 0: a disc at a platen, 3 disc contacts and the
// platen, rotates with l_k = (6 k_s r^2 + k_r + k_s r^2)/I, l_c = (6 c_s r^2 + eta_r + c_sw r^2)/I
// (c_s = 2 zeta sqrt((m/2) k_s), c_sw = 2 zeta sqrt(m k_s)).
TEST(BiaxialTimeSteps, PlatenRollingResistanceCountsWhereTheDiscsHaveNone) {
  const std::vector<std::string> stiff = {"contact.alpha=0", "contact.kr=1e5"};
  std::vector<std::string> with_wall = stiff;
  with_wall.push_back("wall.alpha=1");
  const Scene sc = parse_scene("", "t", with_wall);
  const TimeSteps t = time_steps(sc, sc.specimen.radii);
  const double r = 0.004, m = disc_mass(r, 2600.0), inertia = 0.5 * m * r * r, ks = 1e7, kr = 1e5, eta = 0.01;
  const double cs = 2 * 0.05 * std::sqrt(0.5 * m * ks), csw = 2 * 0.05 * std::sqrt(m * ks);
  const double expected = leapfrog_root((6 * ks * r * r + kr + ks * r * r) / inertia,
                                        (6 * cs * r * r + eta + csw * r * r) / inertia);
  EXPECT_NEAR(t.critical, expected, 1e-12 * expected);
  EXPECT_LT(t.critical, sc.time.dt);
  EXPECT_EQ(t.limit.key, "wall.alpha");
  // without the platens' rolling resistance kr acts nowhere: the discs' own bound, above time.dt
  const TimeSteps free = time_steps(parse_scene("", "t", stiff), sc.specimen.radii);
  EXPECT_GT(free.critical, sc.time.dt);
  EXPECT_NE(free.limit.key, "wall.alpha");
  // the preparation's platens never roll: its step is the same
  EXPECT_EQ(t.preparation_critical, free.preparation_critical);
}

TEST(BiaxialMembranes, ChainsReplaceTheSideWallsFromPlatenToPlaten) {
  System sys = scene_system(Scene{});
  const double w = 0.2, h = 0.3;
  sys.walls = frame_walls(w, h, table1_law(0.0), smooth_law(Scene{}));
  const MembraneSpec ms = membrane_spec(Scene{});
  EXPECT_EQ(ms.pressure, Scene{}.loading.confining_pressure);
  EXPECT_EQ(ms.k_link, Scene{}.membrane.k_link);
  attach_membranes(sys, ms);
  ASSERT_EQ(sys.walls.size(), 2u);
  ASSERT_EQ(sys.membranes.size(), 2u);
  const auto n = static_cast<std::size_t>(std::ceil(h / (2.0 * ms.radius))) + 1;  // spacing <= 2 r
  const Particles& p = sys.particles;
  for (int side = 0; side < 2; ++side) {
    const MembraneChain& m = sys.membranes[static_cast<std::size_t>(side)];
    ASSERT_EQ(m.ids.size(), n);
    EXPECT_EQ(m.inside, side == 0 ? +1 : -1);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t q = p.index_of[m.ids[k]];
      EXPECT_DOUBLE_EQ(p.x[q], side == 0 ? -ms.radius : w + ms.radius);
      EXPECT_EQ(p.chain[q], static_cast<std::int32_t>(k));
      if (k > 0) {
        EXPECT_LE(p.y[q] - p.y[p.index_of[m.ids[k - 1]]], 2.0 * ms.radius * (1 + 1e-15));
      }
    }
    EXPECT_EQ(p.y[p.index_of[m.ids.front()]], 0.0);
    EXPECT_EQ(p.y[p.index_of[m.ids.back()]], h);
  }
  // the pairs take the biaxial classes: linked neighbours excluded
  EXPECT_EQ(sys.params.pairs.of(p, p.index_of[sys.membranes[0].ids[0]], p.index_of[sys.membranes[0].ids[1]]),
            PairClass::excluded);
}

// find_escaped: the inner discs against the outline of the two chains between the platens. Its
// shortcut (no winding test for a disc strictly between the chains' innermost centres and the
// platens) must not change the answer: a disc in a bulge of a chain is inside, one beside the
// bulge is not, while every other disc takes the shortcut.
TEST(BiaxialMeasures, FindEscapedFindsTheDiscOutsideTheChainsAndNoneInsideABulge) {
  System sys = scene_system(Scene{});
  const double w = 0.2, h = 0.3;
  sys.walls = frame_walls(w, h, table1_law(0.0), smooth_law(Scene{}));
  const MembraneSpec ms = membrane_spec(Scene{});
  attach_membranes(sys, ms);
  Particles& p = sys.particles;
  std::vector<std::uint32_t> inner;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 6; ++j) inner.push_back(p.add(0.02 + 0.05 * i, 0.02 + 0.05 * j, 0.005, 2600.0));
  EXPECT_EQ(find_escaped(sys), -1);
  auto at = [&](std::uint32_t id, double x, double y) {
    p.x[p.index_of[id]] = x;
    p.y[p.index_of[id]] = y;
  };
  const std::uint32_t d = inner[7];
  at(d, w + 2.0 * ms.radius, 0.15);  // beyond the right chain
  EXPECT_EQ(find_escaped(sys), static_cast<std::int64_t>(d));
  at(d, 0.1, -0.001);  // below the bottom platen
  EXPECT_EQ(find_escaped(sys), static_cast<std::int64_t>(d));
  at(d, 0.1, h + 0.001);  // above the top one
  EXPECT_EQ(find_escaped(sys), static_cast<std::int64_t>(d));
  at(d, std::nan(""), 0.15);
  EXPECT_EQ(find_escaped(sys), static_cast<std::int64_t>(d));
  // the right chain bulges out by 5 cm between y = 0.1 and 0.2 m (linearly from 0.05 and 0.25)
  const MembraneChain& right = sys.membranes[1];
  for (const std::uint32_t id : right.ids) {
    const double y = p.y[p.index_of[id]];
    p.x[p.index_of[id]] += 0.05 * std::clamp(std::min(y - 0.05, 0.25 - y) / 0.05, 0.0, 1.0);
  }
  at(d, w + 0.03, 0.15);  // in the bulge: past the chain's innermost centre, inside the outline
  EXPECT_EQ(find_escaped(sys), -1);
  at(d, w + 0.03, 0.03);  // as far out, below the bulge
  EXPECT_EQ(find_escaped(sys), static_cast<std::int64_t>(d));
}

TEST(BiaxialPairClasses, MembraneLinkNeighboursExcludedMembraneInnerIsBoundary) {
  const PairClasses classes = biaxial_pair_classes();
  Particles p;
  const std::uint32_t in0 = p.add(0.0, 0.0, 5e-3, 2600.0);
  const std::uint32_t in1 = p.add(0.01, 0.0, 5e-3, 2600.0);
  std::uint32_t left[4], right[3];
  for (int k = 0; k < 4; ++k) left[k] = p.add(-0.02, 0.016 * k, 8e-3, 2600.0, Group::membrane_left, k);
  for (int k = 0; k < 3; ++k) right[k] = p.add(0.05, 0.016 * k, 8e-3, 2600.0, Group::membrane_right, k);
  auto cls = [&](std::uint32_t a, std::uint32_t b) {
    const PairClass c = classes.of(p, p.index_of[a], p.index_of[b]);
    EXPECT_EQ(c, classes.of(p, p.index_of[b], p.index_of[a])) << "symmetric";
    return c;
  };
  EXPECT_EQ(cls(in0, in1), PairClass::specimen);
  EXPECT_EQ(cls(in0, left[0]), PairClass::boundary);
  EXPECT_EQ(cls(left[2], in1), PairClass::boundary);
  EXPECT_EQ(cls(in1, right[1]), PairClass::boundary);
  EXPECT_EQ(cls(left[0], left[1]), PairClass::excluded);  // linked neighbours
  EXPECT_EQ(cls(left[2], left[1]), PairClass::excluded);
  EXPECT_EQ(cls(right[1], right[2]), PairClass::excluded);
  EXPECT_EQ(cls(left[0], left[2]), PairClass::boundary);  // same chain, not neighbours
  EXPECT_EQ(cls(left[0], left[3]), PairClass::boundary);
  EXPECT_EQ(cls(left[1], right[0]), PairClass::boundary);  // positions 1 and 0 of two chains
  EXPECT_EQ(cls(left[0], right[0]), PairClass::boundary);
  // the same after a reorder of the arrays: the classes follow the discs
  std::vector<std::uint32_t> order(p.size());
  std::iota(order.rbegin(), order.rend(), 0u);
  p.permute(order);
  EXPECT_EQ(cls(left[0], left[1]), PairClass::excluded);
  EXPECT_EQ(cls(in0, left[0]), PairClass::boundary);
  EXPECT_EQ(cls(in0, in1), PairClass::specimen);

  // the list: excluded pairs are dropped, specimen pairs first, then boundary pairs
  std::vector<PairIndex> pairs;
  for (std::uint32_t a = 0; a < p.size(); ++a)
    for (std::uint32_t b = 0; b < p.size(); ++b)
      if (p.id[a] < p.id[b]) pairs.push_back({a, b});
  ContactList cl;
  cl.rebuild(p, pairs, classes);
  const std::size_t n_excluded = 3 + 2;  // links of the two chains
  EXPECT_EQ(cl.size(), pairs.size() - n_excluded);
  EXPECT_EQ(cl.n_specimen, 1u);
  EXPECT_EQ(cl.key[0], contact_key(in0, in1));
  for (std::size_t c = 0; c < cl.size(); ++c) {
    EXPECT_LT(p.id[cl.i[c]], p.id[cl.j[c]]);
    EXPECT_EQ(cl.key[c], contact_key(p.id[cl.i[c]], p.id[cl.j[c]]));
    EXPECT_NE(classes.of(p, cl.i[c], cl.j[c]), PairClass::excluded);
    EXPECT_EQ(classes.of(p, cl.i[c], cl.j[c]) == PairClass::specimen, c < cl.n_specimen);
  }
}


// ---------------------------------------------------------------------------------------------
// the measures

// The assembly statistics of two lattices whose contacts are known by construction.
TEST(AssemblyStats, SquareLatticeIsIsotropicAndAColumnIsAllVertical) {
  const double r = 0.005, delta = 1e-5;
  {
    const int n = 6;
    System s = test::square_lattice(n, r, delta);
    s.compute_forces();
    const AssemblyStats st = assembly_stats(s);
    // 2 n (n - 1) disc-disc contacts, half of them horizontal: F = I/2 exactly; 4 n wall contacts
    EXPECT_EQ(st.contacts, static_cast<std::size_t>(2 * n * (n - 1)));
    EXPECT_EQ(st.fabric_anisotropy, 0.0);
    EXPECT_EQ(st.fabric_yy_minus_xx, 0.0);
    EXPECT_DOUBLE_EQ(st.coordination_inner, 2.0 * 2 * n * (n - 1) / (n * n));
    EXPECT_DOUBLE_EQ(st.coordination, (2.0 * 2 * n * (n - 1) + 4 * n) / (n * n));
    EXPECT_EQ(st.rattlers, 0.0);
    const double w = s.walls[3].wall.px - s.walls[2].wall.px, h = s.walls[1].wall.py - s.walls[0].wall.py;
    EXPECT_NEAR(st.solid_fraction, n * n * std::numbers::pi * r * r / (w * h), 1e-14);
    EXPECT_NEAR(st.solid_fraction, std::numbers::pi / 4.0, 0.01);  // a square lattice: pi/4 to O(delta/r, 1/n)
  }
  {
    System s = test::table1_system();  // a vertical column of 5 touching discs, no walls
    const int n = 5;
    for (int k = 0; k < n; ++k) s.particles.add(0.1, 0.1 + k * (2 * r - delta), r, test::table1_scene().specimen.density);
    s.params.specimen = test::table1(0.0);
    s.compute_forces();
    const AssemblyStats st = assembly_stats(s);
    EXPECT_EQ(st.contacts, 4u);
    EXPECT_DOUBLE_EQ(st.fabric_anisotropy, 2.0);  // every normal vertical: F = diag(0, 1)
    EXPECT_DOUBLE_EQ(st.fabric_yy_minus_xx, 1.0);
    EXPECT_DOUBLE_EQ(st.coordination_inner, 8.0 / 5.0);
    EXPECT_DOUBLE_EQ(st.rattlers, 2.0 / 5.0);  // the two ends have one contact each
    // no walls: the discs' bounding box
    EXPECT_NEAR(st.solid_fraction, n * std::numbers::pi * r * r / (2 * r * ((n - 1) * (2 * r - delta) + 2 * r)), 1e-14);
  }
}


// ---------------------------------------------------------------------------------------------
// the servo and the equilibrium test

// A square lattice of n x n discs in four walls, every contact k_n delta: each wall carries n k_n
// delta over the lattice's side L = n s - delta (s = 2r - delta); the servo moves each pair of
// walls at v = gain (target - n k_n delta / L) L / (k_n n dt) along its inward normal, capped.
TEST(BiaxialServo, WallSpeedFromTheStressErrorAndCapped) {
  const int n = 6;
  const double r = 0.005, delta = 1e-5, s = 2 * r - delta;
  System sys = test::square_lattice(n, r, delta);
  sys.compute_forces();
  const double kn = sys.walls[0].law.kn, dt = sys.params.dt, L = n * s - delta;
  const double stress = n * kn * delta / L;
  for (const double target : {0.9 * stress, 1.1 * stress}) {
    const double gain = 0.5, cap = 10.0;
    servo_walls(sys, true, target, gain, cap);
    const double v = gain * (target - stress) * L / (kn * n * dt);
    EXPECT_NEAR(sys.walls[wall_bottom].wall.vy, v, 1e-9 * std::abs(v));
    EXPECT_NEAR(sys.walls[wall_top].wall.vy, -v, 1e-9 * std::abs(v));
    EXPECT_NEAR(sys.walls[wall_left].wall.vx, v, 1e-9 * std::abs(v));
    EXPECT_NEAR(sys.walls[wall_right].wall.vx, -v, 1e-9 * std::abs(v));
    EXPECT_EQ(sys.walls[wall_bottom].wall.vx, 0.0);
    servo_walls(sys, false, target, gain, 1e-3 * std::abs(v));  // capped; the sides left alone
    EXPECT_DOUBLE_EQ(sys.walls[wall_bottom].wall.vy, std::copysign(1e-3 * std::abs(v), v));
  }
}

TEST(BiaxialServo, TargetMovesByHalfTheRelativeErrorWithinTwentyPercent) {
  const double p0 = 1e5;
  BiaxialMeasures m;
  m.height = 1.0;
  m.area = 0.5;
  m.platen_stress = p0;
  m.sigma(1, 1) = 0.9 * p0;
  EXPECT_DOUBLE_EQ(corrected_target(p0, p0, m), p0 * (1 + 0.5 * (1 / 0.9 - 1)));
  m.sigma(1, 1) = 0.5 * p0;  // half: 1.5 p0 wanted, 1.2 p0 allowed
  EXPECT_DOUBLE_EQ(corrected_target(p0, p0, m), 1.2 * p0);
  m.sigma(1, 1) = 4.0 * p0;
  EXPECT_DOUBLE_EQ(corrected_target(p0, p0, m), 0.8 * p0);
  m.sigma(1, 1) = 0.0;  // nothing measured yet: unchanged
  EXPECT_EQ(corrected_target(1.1 * p0, p0, m), 1.1 * p0);
  m.sigma(1, 1) = p0;
  m.platen_stress = 0.0;  // no boundary load: unchanged
  EXPECT_EQ(corrected_target(0.9 * p0, p0, m), 0.9 * p0);
}

TEST(BiaxialServo, EquilibriumTolerancesOfEachPhase) {
  const Scene sc;
  const double p0 = sc.loading.confining_pressure;
  const Equilibrium rigid = equilibrium_criterion(sc, false), confined = equilibrium_criterion(sc, true);
  // the compaction only comes near p0; the membranes' grooves limit sigma22
  EXPECT_EQ(rigid.stress_tolerance, sc.preparation.compact_tolerance);
  EXPECT_EQ(rigid.lateral_tolerance, sc.preparation.compact_tolerance);
  EXPECT_EQ(rigid.unbalanced_tolerance, std::max(sc.preparation.compact_tolerance, sc.preparation.unbalanced_tolerance));
  EXPECT_EQ(confined.stress_tolerance, sc.preparation.stress_tolerance);
  EXPECT_EQ(confined.lateral_tolerance, sc.preparation.lateral_tolerance);
  EXPECT_EQ(confined.unbalanced_tolerance, sc.preparation.unbalanced_tolerance);
  BiaxialMeasures m;
  m.sigma(0, 0) = m.sigma(1, 1) = m.platen_stress = m.side_stress = p0;
  EXPECT_TRUE(rigid.holds(m, p0));
  EXPECT_TRUE(confined.holds(m, p0));
  m.sigma(0, 0) = 1.005 * p0;  // sigma22 0.5 % off: within both
  EXPECT_TRUE(confined.holds(m, p0));
  m.sigma(1, 1) = 1.005 * p0;  // sigma11 too: only the compaction's tolerance
  EXPECT_TRUE(rigid.holds(m, p0));
  EXPECT_FALSE(confined.holds(m, p0));
  m.sigma(1, 1) = p0;
  m.platen_stress = 0.5 * p0;  // with membranes the platen stress is not checked
  EXPECT_FALSE(rigid.holds(m, p0));
  EXPECT_TRUE(confined.holds(m, p0));
  m.unbalanced_ratio = 2e-3;
  EXPECT_FALSE(confined.holds(m, p0));
}

// ---------------------------------------------------------------------------------------------
// the reference key

TEST(BiaxialReference, KeyHasWhatShapesTheAssemblyOnly) {
  const Scene d;
  const std::string k = reference_key(d);
  for (const char* same : {"contact.alpha=1", "contact.rolling_lever=min_radius", "wall.alpha=1", "loading.cycles=1000",
                           "loading.mode=step_relax", "output.record_every=7", "run.threads=2", "run.kernel=reference",
                           "tracers.spacing=0.2", "analysis.bands=4", "output.checkpoint_every=0"})
    EXPECT_EQ(reference_key(parse_scene("", "t", {same})), k) << same;
  for (const char* other : {"loading.confining_pressure=1e5", "specimen.seed=2", "contact.mu=0.5", "time.dt=5e-6",
                            "preparation.friction=0.1", "membrane.k_link=1e6", "neighbour.skin=2e-3"})
    EXPECT_NE(reference_key(parse_scene("", "t", {other})), k) << other;
  // the keys that do not shape the assembly are not in it at all, so that not even a change of
  // their defaults changes the key
  for (const char* absent : {"rolling_lever", "rolling_length", "checkpoint_every", "[analysis]", "[run]",
                             "step_strain", "axial_strain"})
    EXPECT_EQ(k.find(absent), std::string::npos) << absent;
  EXPECT_NE(k.find("confining_pressure = 132000"), std::string::npos) << k;
}

// ---------------------------------------------------------------------------------------------
// the loading

// Two platens h0 apart with one free disc between them (nothing touches): the platen motion alone.
System platens_only(double h0) {
  System sys = scene_system(Scene{});
  sys.walls = frame_walls(0.2, h0, table1_law(0.0), table1_law(0.0));
  sys.walls.resize(2);
  sys.particles.add(0.1, 0.5 * h0, 0.005, 2600.0);
  return sys;
}

TEST(BiaxialLoading, ConstantRateStagesAtTheNearestCycleAndRowsEveryRecordInterval) {
  const Scene sc = parse_scene("", "t", {"loading.cycles=100", "output.record_every=10", "output.stages=[0, 0.011, 0.0385, 0.055]"});
  const double h0 = 1.0, v = sc.loading.axial_strain * h0 / (100 * sc.time.dt);
  // half a cycle's strain either side of a stage: the first cycle past stage - half of v dt / h0
  const double half = 0.5 * v * sc.time.dt / h0;
  EXPECT_TRUE(stage_reached(0.011 - 0.999 * half, 0.011, v, h0, sc.time.dt));
  EXPECT_FALSE(stage_reached(0.011 - 1.001 * half, 0.011, v, h0, sc.time.dt));
  System sys = platens_only(h0);
  Loading loading(sc, true, h0, v, {});
  std::vector<std::int64_t> stages, rows;
  std::size_t next = 0;
  for (std::int64_t c = 0;; ++c) {
    const double eps11 = static_cast<double>(c) * sc.loading.axial_strain / 100.0;  // the strain at constant speed
    // nothing due after the force pass: the cycle may run as one System::step
    const bool quiet = loading.nothing_due(c, eps11, next);
    const CycleEvents e = loading.after_forces(sys, c, eps11, next);
    EXPECT_EQ(quiet, !e.record && !e.stage && !e.finished) << "cycle " << c;
    EXPECT_FALSE(e.measured);
    if (e.stage) stages.push_back(c), ++next;
    if (e.record) rows.push_back(c);
    EXPECT_DOUBLE_EQ(loading.fraction(c), static_cast<double>(c) / 100.0);
    if (e.finished) {
      EXPECT_EQ(c, 100);
      break;
    }
  }
  // 0.011 at cycle 20; 0.0385 at 70; 0.055 at 100
  EXPECT_EQ(stages, (std::vector<std::int64_t>{0, 20, 70, 100}));
  EXPECT_EQ(rows, (std::vector<std::int64_t>{0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100}));
  EXPECT_FALSE(loading.steps());
}

// step_relax: the platens close by step_strain h0 at the constant-rate speed, landing exactly on
// each step's target, then hold for relax_check cycles (nothing touches: the first check finds the
// specimen relaxed), then go on; a row at the reference and at the end of every hold.
TEST(BiaxialLoading, StepRelaxLandsEveryStepOnItsTargetAndHoldsUntilRelaxed) {
  const Scene sc = parse_scene("", "t", {"loading.mode=step_relax", "loading.axial_strain=0.01", "loading.step_strain=0.0025",
                                         "loading.cycles=101", "loading.relax_check=5", "output.stages=[0, 0.005, 0.01]"});
  const double h0 = 1.0, dt = sc.time.dt, v = sc.loading.axial_strain * h0 / (101 * dt);
  System sys = platens_only(h0);
  Loading loading(sc, true, h0, v, {});
  ASSERT_TRUE(loading.steps());
  EXPECT_EQ(loading.n_steps(), 4);
  std::vector<double> closing_at_rows;
  std::vector<std::int64_t> row_cycles, stages;
  std::size_t next = 0;
  std::int64_t c = 0;
  for (;; ++c) {
    sys.compute_forces();
    const double closing = h0 - specimen_height(sys);
    const CycleEvents e = loading.after_forces(sys, c, closing / h0, next);
    if (e.record) closing_at_rows.push_back(closing), row_cycles.push_back(c);
    if (e.stage) stages.push_back(static_cast<std::int64_t>(next)), ++next;
    if (e.finished) break;
    ASSERT_LT(c, 1000);
    loading.before_integrate(sys);
    sys.integrate();
  }
  ASSERT_EQ(closing_at_rows.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k)
    EXPECT_NEAR(closing_at_rows[k], 0.0025 * static_cast<double>(k) * h0, 16 * 2.2e-16 * h0) << k;  // wall positions of size h0
  EXPECT_EQ(stages, (std::vector<std::int64_t>{0, 1, 2}));
  // a step of 0.0025 m at v dt = 0.01/101 m per cycle: 25.25 cycles, landed on the 26th; then
  // the cycle that finds it loaded and 5 held
  for (std::size_t k = 1; k < row_cycles.size(); ++k) {
    const std::int64_t d = row_cycles[k] - row_cycles[k - 1];
    EXPECT_GE(d, 26 + 5);
    EXPECT_LE(d, 27 + 6);
  }
  EXPECT_EQ(loading.state().holds_at_max, 0);
  EXPECT_EQ(loading.state().step, 4);
}

// ---------------------------------------------------------------------------------------------
// the phases and the compression, on the small scene, through an observer

struct Recorder : RunObserver {
  std::vector<std::string> lines, progress_phases;
  std::vector<Record> rows;
  std::vector<int> stages;
  std::int64_t cycles_seen = 0, last_cycle = 0;
  std::string stop_in;  // after_preparation_cycle throws in this phase
  void log(const std::string& line) override { lines.push_back(line); }
  void progress(const std::string& phase, double fraction, double remaining, const std::string&, double) override {
    if (progress_phases.empty() || progress_phases.back() != phase) progress_phases.push_back(phase);
    EXPECT_GE(fraction, 0.0);
    EXPECT_LE(fraction, 1.0);
    EXPECT_GE(remaining, 0.0);
  }
  void after_preparation_cycle(System&, const PreparationState& s) override {
    if (phase_name(s.phase) == stop_in) throw std::runtime_error("stopped in " + stop_in);
  }
  void record(const System&, const Record& r) override { rows.push_back(r); }
  void snapshot(const System&, const Record&, int stage) override { stages.push_back(stage); }
  void after_cycle(System&, const CompressionState& s) override {
    ++cycles_seen;
    EXPECT_EQ(s.cycle, last_cycle + 1);
    last_cycle = s.cycle;
  }
};

TEST(BiaxialPhases, ThePreparationEndsInEquilibriumAtP0AndTheObserverStopsIt) {
  const Scene sc = small_scene();
  const double p0 = sc.loading.confining_pressure;
  System sys = scene_system(sc);
  Recorder rec;
  prepare_reference(sys, sc, nullptr, rec);
  // the phases in order, each ending in equilibrium
  std::vector<std::string> ends;
  for (const std::string& l : rec.lines)
    if (l.find(": equilibrium after") != std::string::npos) ends.push_back(l.substr(0, l.find(':')));
  EXPECT_EQ(ends, (std::vector<std::string>{"compact", "consolidate", "relax"}));
  EXPECT_EQ(rec.progress_phases.front(), "generate");
  ASSERT_EQ(sys.walls.size(), 2u);
  ASSERT_EQ(sys.membranes.size(), 2u);
  EXPECT_EQ(sys.params.dt, sc.time.dt);  // the compression's step restored
  EXPECT_EQ(sys.particles.size(), static_cast<std::size_t>(sc.specimen.count) + sys.membranes[0].ids.size() * 2);
  // what the relaxed assembly measures, after a force pass on a copy: relax's criterion
  const ReferenceDescription ref = describe_reference(sys, sc);
  EXPECT_LT(std::abs(ref.measures.sigma(1, 1) / p0 - 1), sc.preparation.stress_tolerance);
  EXPECT_LT(std::abs(ref.measures.sigma(0, 0) / p0 - 1), sc.preparation.lateral_tolerance);
  EXPECT_LT(ref.measures.unbalanced_ratio, sc.preparation.unbalanced_tolerance);
  EXPECT_GT(ref.stats.solid_fraction, 0.8);
  EXPECT_LT(ref.stats.solid_fraction, 0.9);
  // an observer that throws at the end of a cycle stops the preparation there
  System again = scene_system(sc);
  Recorder stop;
  stop.stop_in = "consolidate";
  EXPECT_THROW(prepare_reference(again, sc, nullptr, stop), std::runtime_error);
  EXPECT_EQ(again.membranes.size(), 2u);  // it got as far as the membranes
}

TEST(BiaxialCompression, RowsStagesAndTheFinalStrainFromTheObserver) {
  const Scene sc = small_scene({"loading.cycles=2000", "output.record_every=250"});
  System sys = scene_system(sc);
  Recorder prep;
  prepare_reference(sys, sc, nullptr, prep);
  const CompressionStart cs = begin_compression(sys, sc);
  EXPECT_NEAR(cs.platen_speed, sc.loading.axial_strain * cs.h0 / (2000 * sc.time.dt), 1e-15);
  set_compression_laws(sys, sc);
  CompressionState s = compression_state(sys, cs);
  Recorder rec;
  const CompressionResult res = run_compression(sys, sc, s, rec);
  EXPECT_EQ(res.cycles, 2000);
  EXPECT_EQ(rec.cycles_seen, 2000);
  // rows every 250 cycles, and at each of the six stages (four of them between rows)
  ASSERT_FALSE(rec.rows.empty());
  EXPECT_EQ(rec.stages, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(rec.rows.front().cycle, 0.0);
  EXPECT_EQ(rec.rows.back().cycle, 2000.0);
  EXPECT_NEAR(rec.rows.back().eps11, sc.loading.axial_strain, 1e-12);  // the platens at constant speed
  for (const Record& r : rec.rows) {
    EXPECT_NEAR(r.eps11, r.cycle * sc.loading.axial_strain / 2000.0, 1e-12);
    EXPECT_NEAR(r.time, r.cycle * sc.time.dt, 1e-18);
    EXPECT_NEAR(r.boundary_ratio, r.m.platen_stress / sc.loading.confining_pressure, 1e-15);
  }
  // the peak is the largest ratio recorded
  double peak = 0.0;
  for (const Record& r : rec.rows) peak = std::max(peak, r.ratio);
  EXPECT_EQ(s.peak_ratio, peak);
  EXPECT_GT(s.peak_ratio, 1.5);  // the specimen was sheared
}

}  // namespace
}  // namespace mdem
