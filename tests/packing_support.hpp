// Shared test fixtures: seeded packings of discs in a box of four walls, and helpers to compare
// two systems disc by disc (by id) and contact by contact (by key). Not a test file itself
// (tests/CMakeLists.txt builds test_*.cpp only).
#pragma once

#include <omp.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "mdem/biaxial/laws.hpp"
#include "mdem/scene.hpp"
#include "mdem/health.hpp"
#include "mdem/system.hpp"
#include "mdem/threading.hpp"

namespace mdem::test {

/// The paper's Table 1: the default scene, the one source of the fixtures' parameters.
inline const Scene& table1_scene() {
  static const Scene s;
  return s;
}

/// Table 1 contact parameters, with rolling resistance alpha. The fixtures were calibrated with
/// B = the mean radius (the rolling spring governs); the scene's default B, the overlap chord, is
/// set where a test is about it.
inline ContactParams table1(double alpha) {
  ContactParams c = table1_law(alpha);
  c.lever = RollingLever::mean_radius;
  return c;
}

/// A System with the default scene's time step, skin, kernel, reordering and pair classes, no discs.
inline System table1_system() { return scene_system(table1_scene()); }

struct BoxSpec {
  int nx = 20, ny = 20;               // discs per row, rows
  double r_max = 5e-3;                // m, largest radius
  double spread = 4e-5;               // m, radii uniform in [r_max - spread, r_max]
  double squeeze = 2e-5;              // m, lattice spacing 2 r_max - squeeze (largest overlap)
  double v_rand = 0.3;                // m/s, uniform random velocity components in +-v_rand
  double w_rand = 30.0;               // rad/s, uniform random spin in +-w_rand
  int chain_row = -1;                 // >= 0: that row is a linked membrane chain (Group left)
  double alpha = 1.0;                 // specimen rolling resistance
  bool side_walls = true;             // false: only floor and lid, the packing can spread sideways
  double lid_speed = 0.0;             // m/s, the lid (wall 1) moves down at this speed
  unsigned seed = 1;
};

/// A dense, slightly polydisperse packing: discs on a triangular lattice (odd rows shifted by half
/// a spacing) whose spacing is a little below the largest diameter, so that about half the
/// neighbour pairs overlap by up to `squeeze` and the rest have gaps of a few squeezes; random
/// velocities and spins make them rattle, collide, slide and roll in their cages. A box of four
/// walls (or only floor and lid) touches the outermost discs; the walls touch every group. A
/// moving lid squeezes the packing out sideways: contacts then open, close and slide all the time.
inline System make_box(const BoxSpec& b) {
  System s = table1_system();
  const Scene& t1 = table1_scene();
  std::mt19937_64 rng(b.seed);
  std::uniform_real_distribution<double> ur(b.r_max - b.spread, b.r_max), uv(-b.v_rand, b.v_rand),
      uw(-b.w_rand, b.w_rand);
  const double spacing = 2.0 * b.r_max - b.squeeze;
  const double row = spacing * std::sqrt(3.0) / 2.0;
  MembraneChain chain;
  for (int j = 0; j < b.ny; ++j)
    for (int i = 0; i < b.nx; ++i) {
      const double x = (i + 0.5 + 0.5 * (j % 2)) * spacing;
      const double y = b.r_max - 0.5 * b.squeeze + j * row;  // overlaps floor and lid by squeeze/2
      std::uint32_t id;
      if (j == b.chain_row) {
        id = s.particles.add(x, y, 0.5 * spacing, t1.membrane.density, Group::membrane_left, i);
        chain.ids.push_back(id);
      } else {
        id = s.particles.add(x, y, ur(rng), t1.specimen.density);
      }
      s.particles.vx[id] = uv(rng);
      s.particles.vy[id] = uv(rng);
      s.particles.omega[id] = uw(rng);
    }
  const double w = (b.nx + 0.5) * spacing, h = 2.0 * b.r_max - b.squeeze + (b.ny - 1) * row;
  const ContactParams wall_law = [&] {
    ContactParams c = table1(0.0);
    c.mu = t1.wall.mu;
    return c;
  }();
  auto wall = [&](double px, double py, double nx, double ny) {
    WallSpec ws;
    ws.wall.px = px;
    ws.wall.py = py;
    ws.wall.nx = nx;
    ws.wall.ny = ny;
    ws.law = wall_law;
    ws.groups = 0b111;
    s.walls.push_back(ws);
  };
  wall(0.0, 0.0, 0.0, 1.0);
  wall(0.0, h, 0.0, -1.0);
  s.walls.back().wall.vy = -b.lid_speed;
  if (b.side_walls) {
    wall(0.0, 0.0, 1.0, 0.0);
    wall(w, 0.0, -1.0, 0.0);
  }
  if (!chain.ids.empty()) {
    chain.reset_rest_lengths(s.particles);
    chain.k_link = 1.0e6;  // softer than Table 1's: the links stretch visibly
    chain.damping_ratio = t1.membrane.damping_ratio;
    chain.local_damping = t1.membrane.local_damping;
    s.membranes.push_back(chain);
  }
  s.params.specimen = table1(b.alpha);
  s.params.boundary = smooth_law(t1);  // the chain row: boundary pairs, links excluded
  return s;
}

// A square lattice of n x n equal discs, spacing s = 2r - delta, every neighbour pair and the
// four walls overlapping by delta: every contact carries k_n delta and every disc is in
// equilibrium. Each disc sums four contacts at arm a = s/2 (walls too: their overlap is delta),
// S_p = 2 a k_n delta (e_x e_x + e_y e_y) = s k_n delta I; over n^2 discs in V = (n s)^2 the
// stress is k_n delta/s I, isotropic, compression positive.
inline System square_lattice(int n, double r, double delta) {
  System s = table1_system();
  const double sp = 2.0 * r - delta;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) s.particles.add(0.01 + i * sp, 0.02 + j * sp, r, table1_scene().specimen.density);
  const double d = r - delta;  // centre to wall
  const double x0 = 0.01 - d, x1 = 0.01 + (n - 1) * sp + d, y0 = 0.02 - d, y1 = 0.02 + (n - 1) * sp + d;
  ContactParams wl = table1(0.0);
  wl.mu = table1_scene().wall.mu;
  for (const auto& w : {Wall{0, y0, 0, 1}, Wall{0, y1, 0, -1}, Wall{x0, 0, 1, 0}, Wall{x1, 0, -1, 0}}) {
    WallSpec ws;
    ws.wall = w;
    ws.law = wl;
    s.walls.push_back(ws);
  }
  s.params.specimen = table1(1.0);
  return s;
}

/// One cycle, returning the leapfrog's conserved energy at x^n: elastic energy at x^n (health.hpp)
/// plus (1/2) m v^{n-1/2} . v^{n+1/2}, exact for linear springs; the plain half-step kinetic energy
/// would oscillate by O(w dt) around it.
struct Energy {
  double total, kinetic, elastic;
};
inline Energy step_with_energy(System& s) {
  s.compute_forces();
  const double elastic = elastic_energy(s);
  const Particles& p = s.particles;
  const std::vector<double> vx(p.vx.begin(), p.vx.end()), vy(p.vy.begin(), p.vy.end()),
      w(p.omega.begin(), p.omega.end());
  s.integrate();
  double kinetic = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.inv_mass[k] > 0) kinetic += 0.5 * (vx[k] * p.vx[k] + vy[k] * p.vy[k]) / p.inv_mass[k];
    if (p.inv_inertia[k] > 0) kinetic += 0.5 * w[k] * p.omega[k] / p.inv_inertia[k];
  }
  return {kinetic + elastic, kinetic, elastic};
}

inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// "" if every disc (by id) of a and b has the same bits in x, y, vx, vy, omega, theta, fx, fy and
/// torque (with `forces` false, the first six: System::step() does not store most discs' forces),
/// else the first difference with both values.
inline std::string first_disc_difference(const System& a, const System& b, bool forces = true) {
  const Particles &pa = a.particles, &pb = b.particles;
  if (pa.size() != pb.size()) return "sizes differ";
  for (std::uint32_t id = 0; id < pa.size(); ++id) {
    const std::uint32_t ka = pa.index_of[id], kb = pb.index_of[id];
    const double va[9] = {pa.x[ka], pa.y[ka], pa.vx[ka], pa.vy[ka], pa.omega[ka],
                          pa.theta[ka], pa.fx[ka], pa.fy[ka], pa.torque[ka]};
    const double vb[9] = {pb.x[kb], pb.y[kb], pb.vx[kb], pb.vy[kb], pb.omega[kb],
                          pb.theta[kb], pb.fx[kb], pb.fy[kb], pb.torque[kb]};
    for (int f = 0; f < (forces ? 9 : 6); ++f)
      if (!same_bits(va[f], vb[f])) {
        std::ostringstream why;
        why << "disc " << id << " field " << f << ": " << va[f] << " vs " << vb[f] << " (diff " << va[f] - vb[f] << ")";
        return why.str();
      }
  }
  return {};
}

/// Per-contact record, by key.
struct ContactRecord {
  double u_s, theta_r, fn, ft, moment, fx, fy, torque_i, torque_j;
  std::uint8_t state;
};
inline std::map<std::uint64_t, ContactRecord> contacts_by_key(const ContactList& cl) {
  std::map<std::uint64_t, ContactRecord> m;
  for (std::size_t c = 0; c < cl.size(); ++c)
    m[cl.key[c]] = {cl.u_s[c], cl.theta_r[c], cl.fn[c], cl.ft[c], cl.moment[c], cl.fx[c],
                    cl.fy[c], cl.torque_i(c), cl.torque_j(c), cl.state[c]};
  return m;
}
inline std::map<std::pair<std::uint32_t, std::uint32_t>, WallContacts::Entry> wall_contacts_by_id(
    const WallContacts& wc) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, WallContacts::Entry> m;
  for (const auto& e : wc.entries) m[{e.wall, e.id}] = e;
  return m;
}

/// Runs with the given number of OpenMP threads for the scope.
struct Threads {
  int previous = omp_get_max_threads();
  explicit Threads(int n) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(previous); }
  Threads(const Threads&) = delete;
  Threads& operator=(const Threads&) = delete;
};

/// Whether every loop is threaded, even a small system's: parallel_threshold is a constant of the
/// process, 0 when it starts with MDEM_PARALLEL_THRESHOLD=0, which tests/CMakeLists.txt sets for
/// test_system and test_contacts. A test that needs threaded loops asserts it.
inline bool every_loop_threaded() { return parallel_threshold == 0; }

}  // namespace mdem::test
