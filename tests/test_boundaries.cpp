// Tests of the boundaries (kernels/include/mdem/boundaries.hpp): the membrane's follower pressure
// on a ring and on a straight chain against the pressure x projected length, the links in tension
// and compression with their dashpot, polygon areas, and the disc-wall contacts (history carried
// over a rebuild, the wall load). SI units, t = 1 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <vector>

#include "mdem/biaxial/laws.hpp"
#include "mdem/boundaries.hpp"
#include "mdem/contact_law.hpp"
#include "mdem/particles.hpp"

namespace mdem {
namespace {

constexpr double eps = std::numeric_limits<double>::epsilon();
constexpr double pi = std::numbers::pi;

// n chain discs on a circle of radius R about (cx, cy), counter-clockwise, the first at angle
// pi/n (so that no disc sits on the x axis through the centre), as a closed chain.
MembraneChain ring(Particles& p, int n, double radius, double cx, double cy, double r_disc) {
  MembraneChain m;
  for (int k = 0; k < n; ++k) {
    const double a = pi / n + 2.0 * pi * k / n;
    m.ids.push_back(p.add(cx + radius * std::cos(a), cy + radius * std::sin(a), r_disc, 2600.0,
                          Group::membrane_right, k));
  }
  m.closed = true;
  m.inside = -1;  // CCW ring: the inside is to the left of the chain direction
  m.k_link = Scene{}.membrane.k_link;  // Table 1's links
  m.damping_ratio = Scene{}.membrane.damping_ratio;
  m.reset_rest_lengths(p);
  return m;
}

TEST(MembranePressure, RingForcesPointInwardAndSumToPressureTimesProjection) {
  const double p0 = 1.32e5, R = 0.1, cx = 0.3, cy = -0.2;  // Pa, m
  for (const int n : {6, 24, 116}) {
    Particles p;
    MembraneChain m = ring(p, n, R, cx, cy, 4e-3);
    m.pressure = p0;
    p.clear_forces();
    m.apply(p);  // links at rest length, discs at rest: pressure forces only
    // Each disc carries p t (1/2)|x_{k+1} - x_{k-1}| = p R sin(2 pi/n) along the inward radius
    // (the chord of its two neighbours is perpendicular to its radius on a regular polygon).
    const double f_disc = p0 * R * std::sin(2.0 * pi / n);
    const double f_tol = 16.0 * eps * p0 * (R + std::abs(cx) + std::abs(cy));  // positions' rounding
    double sum_fx = 0, sum_fy = 0, sum_abs = 0, upper_fx = 0, upper_fy = 0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double rx = p.x[k] - cx, ry = p.y[k] - cy, rl = std::hypot(rx, ry);
      const double f = std::hypot(p.fx[k], p.fy[k]);
      EXPECT_NEAR(f, f_disc, f_tol) << "n " << n << " disc " << k;
      EXPECT_NEAR((p.fx[k] * rx + p.fy[k] * ry) / rl, -f_disc, f_tol);  // inward
      EXPECT_NEAR((p.fx[k] * ry - p.fy[k] * rx) / rl, 0.0, f_tol);      // radial
      sum_fx += p.fx[k];
      sum_fy += p.fy[k];
      sum_abs += f;
      if (ry > 0) {
        upper_fx += p.fx[k];
        upper_fy += p.fy[k];
      }
    }
    const double sum_tol = n * f_tol;
    // a closed surface under uniform pressure: no net force
    EXPECT_NEAR(sum_fx, 0.0, sum_tol);
    EXPECT_NEAR(sum_fy, 0.0, sum_tol);
    // the upper half: its discs carry the polygon from the midpoint of the edge cut at the right
    // to that at the left, whose projection on x is 2 R cos(pi/n) (the inscribed diameter of
    // the polygon, the diameter 2R as n grows): p t 2 R cos(pi/n), pointing down
    EXPECT_NEAR(upper_fy, -p0 * 2.0 * R * std::cos(pi / n), sum_tol);
    EXPECT_NEAR(upper_fx, 0.0, sum_tol);
    // magnitudes: n p R sin(2 pi/n) = p P cos(pi/n), P = 2 n R sin(pi/n) the polygon perimeter
    const double perimeter = 2.0 * n * R * std::sin(pi / n);
    EXPECT_NEAR(m.length(p), perimeter, n * 8.0 * eps * R);
    EXPECT_NEAR(sum_abs, p0 * m.length(p) * std::cos(pi / n), sum_tol);
    if (n == 116) {  // about the paper's chain length: within 0.04 % of p x diameter
      EXPECT_NEAR(upper_fy / (-p0 * 2.0 * R), 1.0, 4e-4);
    }
  }
}

TEST(MembranePressure, StraightChainCarriesPressureTimesLength) {
  // A left membrane running bottom -> top (inside = +1: the specimen to its right, +x): each
  // inner disc carries p s, the two end discs p s/2 (their single neighbour), all along +x.
  const double p0 = 1.32e5, s = 0.016;  // Pa, m
  const int n = 12;
  Particles p;
  MembraneChain m;
  for (int k = 0; k < n; ++k) m.ids.push_back(p.add(-0.05, 0.01 + k * s, 8e-3, 2600.0, Group::membrane_left, k));
  m.inside = +1;
  m.pressure = p0;
  m.k_link = Scene{}.membrane.k_link;
  m.damping_ratio = Scene{}.membrane.damping_ratio;
  m.reset_rest_lengths(p);
  p.clear_forces();
  m.apply(p);
  double total = 0.0;
  for (int k = 0; k < n; ++k) {
    const double expected = p0 * s * ((k == 0 || k == n - 1) ? 0.5 : 1.0);
    EXPECT_NEAR(p.fx[k], expected, 16 * eps * p0 * 0.2) << k;
    EXPECT_NEAR(p.fy[k], 0.0, 16 * eps * p0 * 0.2) << k;
    total += p.fx[k];
  }
  EXPECT_NEAR(total, p0 * m.length(p), n * 16 * eps * p0 * 0.2);
  // the right membrane (inside = -1) mirrors it
  m.inside = -1;
  p.clear_forces();
  m.apply(p);
  for (int k = 0; k < n; ++k) EXPECT_NEAR(p.fx[k], -p0 * s * ((k == 0 || k == n - 1) ? 0.5 : 1.0), 16 * eps * p0 * 0.2);
}

TEST(MembraneLinks, TensionAndCompressionWithDashpot) {
  const int n = 24;
  const double R = 0.1, cx = 0.0, cy = 0.0;
  for (const double strain : {1e-3, -1e-3}) {
    for (const bool tension_only : {false, true}) {
      Particles p;
      MembraneChain m = ring(p, n, R, cx, cy, 4e-3);
      m.k_link = 1.0e6;  // N/m
      m.damping_ratio = 0.0;
      m.tension_only = tension_only;
      const double rest = m.rest[0];
      EXPECT_NEAR(rest, 2.0 * R * std::sin(pi / n), 8 * eps * R);
      // stretch (or shrink) the ring uniformly
      for (std::size_t k = 0; k < p.size(); ++k) {
        p.x[k] *= 1.0 + strain;
        p.y[k] *= 1.0 + strain;
      }
      const bool slack = tension_only && strain < 0;
      const double t_expected = slack ? 0.0 : m.k_link * strain * rest;  // N, tension positive
      const double tol = m.k_link * 16 * eps * R;  // lengths from positions of size R
      for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k)
        EXPECT_NEAR(m.link_force(p, k), t_expected, tol) << "link " << k;
      p.clear_forces();
      m.apply(p);  // no pressure: link forces only
      // each disc: two links of tension T at angles pi/n off the tangent give 2 T sin(pi/n)
      // towards the centre (outwards in compression)
      for (std::size_t k = 0; k < p.size(); ++k) {
        const double rl = std::hypot(p.x[k], p.y[k]);
        const double radial = (p.fx[k] * p.x[k] + p.fy[k] * p.y[k]) / rl;
        EXPECT_NEAR(radial, -2.0 * t_expected * std::sin(pi / n), 4 * tol) << "disc " << k;
        EXPECT_NEAR((p.fx[k] * p.y[k] - p.fy[k] * p.x[k]) / rl, 0.0, 4 * tol);
      }
    }
  }
  // the dashpot: a ring expanding at radial speed v lengthens its links at 2 v sin(pi/n); the
  // link force is k_link (len - rest) + c (d len/dt), c = 2 zeta sqrt(m_eff k_link)
  for (const double strain : {0.0, 1e-3}) {
    for (const bool tension_only : {false, true}) {
      if (tension_only && strain == 0.0) continue;  // a tension-only link at its rest length is slack
      Particles p;
      MembraneChain m = ring(p, n, R, cx, cy, 4e-3);
      m.k_link = 1.0e6;
      m.damping_ratio = 0.05;
      m.tension_only = tension_only;
      const double v = 0.01;  // m/s
      for (std::size_t k = 0; k < p.size(); ++k) {
        p.x[k] *= 1.0 + strain;
        p.y[k] *= 1.0 + strain;
        const double rl = std::hypot(p.x[k], p.y[k]);
        p.vx[k] = v * p.x[k] / rl;
        p.vy[k] = v * p.y[k] / rl;
      }
      const double c = 2.0 * m.damping_ratio * std::sqrt(0.5 * p.mass(0) * m.k_link);
      const double expected = m.k_link * strain * m.rest[0] + c * 2.0 * v * std::sin(pi / n);
      for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) {
        // the spring part from positions of size R: k_link 16 eps R
        EXPECT_NEAR(m.link_force(p, k), expected, m.k_link * 16 * eps * R + 1e-12 * c * v)
            << "strain " << strain << " tension_only " << tension_only << " link " << k;
      }
    }
  }
}

TEST(MembraneLinks, FollowIdsAcrossPermute) {
  // Link and pressure forces land on the same discs (by id) whatever the array order.
  Particles p;
  MembraneChain m = ring(p, 10, 0.05, 0.0, 0.0, 4e-3);
  m.pressure = 1e5;
  for (std::size_t k = 0; k < p.size(); ++k) p.x[k] *= 1.002;  // stretch unevenly: link forces
  p.clear_forces();
  m.apply(p);
  const std::vector<double> fx(p.fx.begin(), p.fx.end()), fy(p.fy.begin(), p.fy.end());
  std::vector<std::uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937_64 rng(2);
  std::shuffle(order.begin(), order.end(), rng);
  p.permute(order);
  p.clear_forces();
  m.apply(p);
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    EXPECT_EQ(p.fx[p.index_of[id]], fx[id]);
    EXPECT_EQ(p.fy[p.index_of[id]], fy[id]);
  }
}

TEST(PolygonArea, KnownPolygons) {
  EXPECT_DOUBLE_EQ(polygon_area({0, 1, 1, 0}, {0, 0, 1, 1}), 1.0);     // unit square, CCW
  EXPECT_DOUBLE_EQ(polygon_area({0, 0, 1, 1}, {0, 1, 1, 0}), -1.0);    // the same, CW
  EXPECT_DOUBLE_EQ(polygon_area({0, 4, 0}, {0, 0, 3}), 6.0);           // 3-4-5 triangle
  EXPECT_DOUBLE_EQ(polygon_area({10, 14, 10}, {-5, -5, -2}), 6.0);     // translated
  EXPECT_DOUBLE_EQ(polygon_area({0, 2, 2, 1, 0}, {0, 0, 2, 1, 2}), 3.0);  // non-convex: square minus a notch
  EXPECT_EQ(polygon_area({}, {}), 0.0);
  for (const int n : {3, 7, 100}) {
    std::vector<double> xs, ys;
    for (int k = 0; k < n; ++k) {
      xs.push_back(0.85 + 0.3 * std::cos(2 * pi * k / n));
      ys.push_back(1.85 + 0.3 * std::sin(2 * pi * k / n));
    }
    const double exact = 0.5 * n * 0.09 * std::sin(2 * pi / n);
    // shoelace with coordinates near 2 m: cancellation of terms of size 2 x 2, n of them
    EXPECT_NEAR(polygon_area(xs, ys), exact, 8.0 * n * eps * 4.0) << n;
  }
}

// ---------------------------------------------------------------------------------------------
// disc-wall contacts

TEST(WallContacts, HistoryCarriedOverRebuildAndPermute) {
  ContactParams law = table1_law(0.0);
  law.mu = 10.0;  // stick: the history only grows
  law.damping_ratio = 0.0;
  std::vector<WallSpec> walls(2);
  walls[0].wall = Wall{0.0, 0.0, 0.0, 1.0};  // floor y = 0
  walls[0].law = law;
  walls[1].wall = Wall{0.0, 0.0, 1.0, 0.0};  // left wall x = 0
  walls[1].law = law;
  const double r = 5e-3, delta = 1e-5, dt = 1e-5;
  Particles p;
  for (int k = 0; k < 8; ++k) p.add(0.02 + 0.011 * k, r - delta, r, 2600.0);  // on the floor
  p.add(r - delta, 0.05, r, 2600.0);                                          // on the left wall
  p.add(r - delta, r - delta, r, 2600.0);                                     // in the corner
  p.add(0.5, 0.5, r, 2600.0);                                                 // far away
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.vx[k] = 0.01 * static_cast<double>(k + 1);
    p.vy[k] = -0.003 * static_cast<double>(k);
  }
  const double skin = 1e-3;
  WallContacts wc;
  wc.rebuild(p, walls, skin);
  EXPECT_EQ(wc.entries.size(), 8u + 1u + 2u);
  // ordered by wall, then id
  for (std::size_t e = 1; e < wc.entries.size(); ++e) {
    const auto &a = wc.entries[e - 1], &b = wc.entries[e];
    EXPECT_TRUE(a.wall < b.wall || (a.wall == b.wall && a.id < b.id));
  }
  for (int n = 0; n < 10; ++n) {
    p.clear_forces();
    wc.apply(p, walls, dt);  // positions fixed: the velocities only load the shear springs
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> us;
  for (const auto& e : wc.entries) {
    us[{e.wall, e.id}] = e.history.u_s;
    // 10 steps of v_t dt; on the floor n = -(wall normal) = (0, -1), t = (-n_y, n_x) = (1, 0):
    // v_t = (v_wall - v).t = -v_x
    if (e.wall == 0) {
      EXPECT_NEAR(e.history.u_s, -10 * p.vx[e.particle] * dt, 1e-15) << e.id;
    }
  }
  // reorder the arrays, rebuild: the same contacts keep their springs
  std::vector<std::uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937_64 rng(5);
  std::shuffle(order.begin(), order.end(), rng);
  p.permute(order);
  // move disc 3 (by id) away beyond the skin and disc 10 (the far one) onto the floor
  p.y[p.index_of[3]] += 0.1;
  p.x[p.index_of[10]] = 0.3;
  p.y[p.index_of[10]] = r - delta;
  wc.rebuild(p, walls, skin);
  EXPECT_EQ(wc.entries.size(), 8u + 1u + 2u);
  for (const auto& e : wc.entries) {
    ASSERT_EQ(p.id[e.particle], e.id) << "entry points at its disc after the permute";
    if (e.id == 10) {
      EXPECT_EQ(e.history.u_s, 0.0);  // new contact
    } else {
      EXPECT_EQ(e.history.u_s, (us[{e.wall, e.id}])) << "wall " << e.wall << " id " << e.id;
    }
    EXPECT_NE(e.id, 3u);
  }
  // and back: disc 3 starts afresh
  p.y[p.index_of[3]] -= 0.1;
  wc.rebuild(p, walls, skin);
  for (const auto& e : wc.entries) {
    if (e.id == 3) {
      EXPECT_EQ(e.history.u_s, 0.0);
    }
  }
  // a gap below the skin is a candidate, not a contact: no force, history forgotten
  p.y[p.index_of[4]] += 5e-4;  // gap 0.49 mm
  wc.rebuild(p, walls, skin);
  p.clear_forces();
  wc.apply(p, walls, dt);
  bool found = false;
  for (const auto& e : wc.entries)
    if (e.id == 4) {
      found = true;
      EXPECT_FALSE(e.result.touching);
      EXPECT_EQ(e.history.u_s, 0.0);
      EXPECT_EQ(p.fx[e.particle], 0.0);
      EXPECT_EQ(p.fy[e.particle], 0.0);
    }
  EXPECT_TRUE(found);
}

TEST(WallContacts, WallLoadIsTheSumOfNormalForces) {
  ContactParams law = table1_law(0.0);  // Table 1, zeta = 0.05, mu_w below
  law.mu = 0.36;
  std::vector<WallSpec> walls(2);
  walls[0].wall = Wall{0.0, 0.0, 0.0, 1.0};  // floor
  walls[0].law = law;
  walls[1].wall = Wall{0.0, 0.2, 0.0, -1.0};  // lid y = 0.2, moving down at 1 cm/s
  walls[1].wall.vy = -0.01;
  walls[1].law = law;
  walls[1].groups = 1;  // inner discs only
  Particles p;
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double expected_floor = 0.0, expected_lid = 0.0;
  const double dt = 1e-5;
  for (int k = 0; k < 20; ++k) {
    const double r = 4e-3 + 2e-3 * u(rng), delta = 2e-5 * u(rng);
    const bool floor = k % 2 == 0;
    const double y = floor ? r - delta : 0.2 - r + delta;
    const std::uint32_t id = p.add(0.02 * k, y, r, 2600.0);
    p.vx[id] = 0.1 * (u(rng) - 0.5);
    p.vy[id] = 0.1 * (u(rng) - 0.5);
    // by hand: N = k_n delta + c_n d(delta)/dt, clipped at 0; d(delta)/dt = -v_y on the floor
    // and v_y - v_lid under the lid
    const double m = p.mass(id);
    const double cn = 2.0 * law.damping_ratio * std::sqrt(m * law.kn);
    const double rate = floor ? -p.vy[id] : p.vy[id] - walls[1].wall.vy;
    (floor ? expected_floor : expected_lid) += std::max(0.0, law.kn * delta + cn * rate);
  }
  // a membrane disc pressed into the lid: the lid does not see it (groups = inner only)
  p.add(0.5, 0.2 - 7e-3, 8e-3, 2600.0, Group::membrane_left, 0);
  WallContacts wc;
  wc.rebuild(p, walls, 1e-3);
  p.clear_forces();
  wc.apply(p, walls, dt);
  EXPECT_EQ(wc.touching(0) + wc.touching(1), 20u);
  // overlaps from positions of 0.2 m: eps 0.2 m k_n per disc; dashpot product rounding
  const double tol = 20 * (law.kn * 4 * eps * 0.2 + 1e-12 * 2e3);
  EXPECT_NEAR(wc.wall_load(0), expected_floor, tol);
  EXPECT_NEAR(wc.wall_load(1), expected_lid, tol);
  // the wall load is also minus the normal force on the discs, summed
  double on_discs_floor = 0.0, on_discs_lid = 0.0;
  for (const auto& e : wc.entries) {
    const Wall& w = walls[e.wall].wall;
    (e.wall == 0 ? on_discs_floor : on_discs_lid) += p.fx[e.particle] * w.nx + p.fy[e.particle] * w.ny;
  }
  EXPECT_NEAR(wc.wall_load(0), on_discs_floor, tol);
  EXPECT_NEAR(wc.wall_load(1), on_discs_lid, tol);
  EXPECT_GT(expected_floor, 1e3);
  EXPECT_GT(expected_lid, 1e3);
}

}  // namespace
}  // namespace mdem
