#include "mdem/system.hpp"

#include "mdem/threading.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "mdem/integrate.hpp"

namespace mdem {

namespace {
// Interleaves the bits of x and y (16 bits each): the Z-order index of a cell.
std::uint32_t morton(std::uint32_t x, std::uint32_t y) {
  auto spread = [](std::uint32_t v) {
    v &= 0xffffu;
    v = (v | (v << 8)) & 0x00ff00ffu;
    v = (v | (v << 4)) & 0x0f0f0f0fu;
    v = (v | (v << 2)) & 0x33333333u;
    v = (v | (v << 1)) & 0x55555555u;
    return v;
  };
  return spread(x) | (spread(y) << 1);
}

// The discs in the order of their cells along the Z curve (cells in row-major order when the
// grid exceeds 65536 cells a side), keeping the counting-sort order inside each cell.
std::vector<std::uint32_t> morton_order(const CellList& cl) {
  const auto ncell = static_cast<std::uint32_t>(cl.nx) * static_cast<std::uint32_t>(cl.ny);
  std::vector<std::uint32_t> cells(ncell);
  std::iota(cells.begin(), cells.end(), 0u);
  if (cl.nx <= 65536 && cl.ny <= 65536) {
    std::vector<std::uint32_t> code(ncell);
    for (std::uint32_t c = 0; c < ncell; ++c)
      code[c] = morton(c % static_cast<std::uint32_t>(cl.nx), c / static_cast<std::uint32_t>(cl.nx));
    std::stable_sort(cells.begin(), cells.end(), [&](std::uint32_t a, std::uint32_t b) { return code[a] < code[b]; });
  }
  std::vector<std::uint32_t> order;
  order.reserve(cl.sorted.size());
  for (const std::uint32_t c : cells)
    order.insert(order.end(), cl.sorted.begin() + cl.cell_start[c], cl.sorted.begin() + cl.cell_start[c + 1]);
  return order;
}
}  // namespace

void System::rebuild() {
  Particles& p = particles;
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const double cell = 2.0 * r_max + params.skin;
  cells_.build(p, cell);
  if (params.reorder) {
    // discs sorted along a Z-order (Morton) curve of their cells: neighbours in space are close in
    // memory in both directions; each cell stays contiguous. Results do not depend on the order.
    p.permute(morton_order(cells_));
    cells_.build(p, cell);
  }
  const auto pairs = candidate_pairs(p, cells_, params.skin);
  contacts.rebuild(p, pairs, params.pairs);
  wall_contacts.rebuild(p, walls, params.skin);
  x_build_.assign(p.x.begin(), p.x.end());
  y_build_.assign(p.y.begin(), p.y.end());
  wall_x_build_.resize(walls.size());
  wall_y_build_.resize(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    wall_x_build_[w] = walls[w].wall.px;
    wall_y_build_[w] = walls[w].wall.py;
  }
  stale_ = false;
  growth_since_build_ = 0.0;
  ++rebuilds;
}

System::BuildState System::build_state() const {
  BuildState b;
  b.x.assign(x_build_.begin(), x_build_.end());
  b.y.assign(y_build_.begin(), y_build_.end());
  b.wall_x = wall_x_build_;
  b.wall_y = wall_y_build_;
  b.growth = growth_since_build_;
  b.stale = stale_;
  return b;
}

void System::restore_build_state(const BuildState& b) {
  const std::size_t n = particles.size();
  bool fits = b.x.size() == n && b.y.size() == n && b.wall_x.size() == walls.size() &&
              b.wall_y.size() == walls.size() && contacts.i.size() == contacts.key.size() &&
              contacts.j.size() == contacts.key.size() && contacts.n_specimen <= contacts.size();
  for (std::size_t c = 0; fits && c < contacts.size(); ++c)
    fits = contacts.i[c] < n && contacts.j[c] < n &&
           contacts.key[c] == contact_key(particles.id[contacts.i[c]], particles.id[contacts.j[c]]);
  if (!fits) {
    stale_ = true;
    return;
  }
  x_build_.assign(b.x.begin(), b.x.end());
  y_build_.assign(b.y.begin(), b.y.end());
  wall_x_build_ = b.wall_x;
  wall_y_build_ = b.wall_y;
  growth_since_build_ = b.growth;
  contacts.rebuild_gather(particles);
  for (WallContacts::Entry& e : wall_contacts.entries) {
    e.particle = particles.index_of[e.id];
    e.nx = -walls[e.wall].wall.nx;
    e.ny = -walls[e.wall].wall.ny;
  }
  stale_ = b.stale;
}

bool System::needs_rebuild() const {
  if (stale_ || x_build_.size() != particles.size()) return true;
  const auto n = static_cast<std::ptrdiff_t>(particles.size());
  const double* x = particles.x.data();
  const double* y = particles.y.data();
  const double* xb = x_build_.data();
  const double* yb = y_build_.data();
  double d2 = 0.0;
#pragma omp parallel for simd reduction(max : d2) schedule(static) if (n > parallel_threshold)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const double dx = x[k] - xb[k], dy = y[k] - yb[k];
    d2 = std::max(d2, dx * dx + dy * dy);
  }
  const double d_disc = std::sqrt(d2) + growth_since_build_;
  double d_wall = 0.0;
  for (std::size_t w = 0; w < walls.size(); ++w)
    d_wall = std::max(d_wall, std::hypot(walls[w].wall.px - wall_x_build_[w],
                                         walls[w].wall.py - wall_y_build_[w]));
  // a pair closes its gap by at most 2 d_disc, a disc and a wall by d_disc + d_wall (d_disc
  // includes any radius growth)
  return 2.0 * d_disc > params.skin || d_disc + d_wall > params.skin;
}

void System::compute_forces() {
  if (needs_rebuild()) rebuild();
  const double dt = params.dt;
  pair_forces(params.specimen, variant_for(params.specimen), particles, contacts, 0,
              contacts.n_specimen, dt, params.kernel);
  pair_forces(params.boundary, variant_for(params.boundary), particles, contacts,
              contacts.n_specimen, contacts.size(), dt, params.kernel);
  gather_forces(particles, contacts);
  wall_contacts.apply(particles, walls, dt);
  for (MembraneChain& m : membranes) m.apply(particles);

  // the load the membrane end discs pass to the walls they are tied to
  end_load_.assign(walls.size(), 0.0);
  for_each_tied_end([&](std::uint32_t k, std::size_t w) {
    const Wall& wall = walls[w].wall;
    end_load_[w] -= particles.fx[k] * wall.nx + particles.fy[k] * wall.ny;
  });
  for (const MembraneChain& m : membranes) m.damp(particles);
}

void System::apply_end_constraints() {
  for_each_tied_end([&](std::uint32_t k, std::size_t w) {
    const Wall& wall = walls[w].wall;
    particles.vy[k] = wall.vy;
    particles.y[k] = wall.py;
  });
}

void System::integrate() {
  leapfrog(particles, params.dt, params.local_damping);
  for (WallSpec& ws : walls) {
    ws.wall.px += params.dt * ws.wall.vx;
    ws.wall.py += params.dt * ws.wall.vy;
  }
  apply_end_constraints();
  ++cycle;
}

double System::membrane_wall_load(std::uint32_t w) const {
  return w < end_load_.size() ? end_load_[w] : 0.0;
}

double System::kinetic_energy(int group) const {
  const Particles& p = particles;
  double e = 0.0;
  for (const std::uint32_t k : p.index_of) {  // id order: the same bits in any array order
    if (group >= 0 && p.group[k] != group) continue;
    if (p.inv_mass[k] > 0) e += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) / p.inv_mass[k];
    if (p.inv_inertia[k] > 0) e += 0.5 * p.omega[k] * p.omega[k] / p.inv_inertia[k];
  }
  return e;
}

}  // namespace mdem
