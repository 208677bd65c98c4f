#include "mdem/biaxial.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>

#include "mdem/stress.hpp"

namespace mdem {

std::vector<std::size_t> radius_counts(const SpecimenSpec& s) {
  const double total = std::accumulate(s.fractions.begin(), s.fractions.end(), 0.0);
  std::vector<std::size_t> n(s.radii.size());
  std::vector<std::pair<double, std::size_t>> rem;
  std::size_t used = 0;
  for (std::size_t k = 0; k < n.size(); ++k) {
    const double want = static_cast<double>(s.count) * s.fractions[k] / total;
    n[k] = static_cast<std::size_t>(std::floor(want));
    used += n[k];
    rem.emplace_back(want - std::floor(want), k);
  }
  std::stable_sort(rem.begin(), rem.end(), [](auto& a, auto& b) { return a.first > b.first; });
  for (std::size_t q = 0; used < s.count; ++q, ++used) ++n[rem[q % rem.size()].second];
  return n;
}

DiscSet random_discs(const SpecimenSpec& s) {
  Rng rng(s.seed);
  const auto counts = radius_counts(s);
  std::vector<double> r;
  for (std::size_t k = 0; k < counts.size(); ++k) r.insert(r.end(), counts[k], s.radii[k]);
  for (std::size_t k = r.size(); k > 1; --k) std::swap(r[k - 1], r[rng.below(k)]);  // shuffle

  // random sequential addition, largest first so that the last ones still fit; ids keep the
  // shuffled order
  std::vector<std::size_t> order(r.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r[a] > r[b]; });
  const double r_max = *std::max_element(r.begin(), r.end()) * s.initial_scale;
  const double cell = 2.0 * r_max;
  const int nx = std::max(1, static_cast<int>(s.width / cell)), ny = std::max(1, static_cast<int>(s.height / cell));
  const double cw = s.width / nx, ch = s.height / ny;
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nx) * ny);
  DiscSet d;
  d.x.assign(r.size(), 0.0);
  d.y.assign(r.size(), 0.0);
  d.r = r;
  const std::size_t max_tries = 200000;
  for (const std::size_t k : order) {
    const double rk = r[k] * s.initial_scale;
    bool placed = false;
    for (std::size_t t = 0; t < max_tries && !placed; ++t) {
      const double x = rk + rng.uniform() * (s.width - 2 * rk);
      const double y = rk + rng.uniform() * (s.height - 2 * rk);
      const int cx = std::min(nx - 1, static_cast<int>(x / cw)), cy = std::min(ny - 1, static_cast<int>(y / ch));
      bool free = true;
      for (int gy = std::max(0, cy - 1); gy <= std::min(ny - 1, cy + 1) && free; ++gy)
        for (int gx = std::max(0, cx - 1); gx <= std::min(nx - 1, cx + 1) && free; ++gx)
          for (const std::uint32_t q : grid[static_cast<std::size_t>(gy) * nx + gx]) {
            const double rq = r[q] * s.initial_scale;
            const double dx = d.x[q] - x, dy = d.y[q] - y;
            if (dx * dx + dy * dy < (rk + rq) * (rk + rq)) {
              free = false;
              break;
            }
          }
      if (free) {
        d.x[k] = x;
        d.y[k] = y;
        grid[static_cast<std::size_t>(cy) * nx + cx].push_back(static_cast<std::uint32_t>(k));
        placed = true;
      }
    }
    if (!placed)
      throw std::runtime_error("specimen generation: could not place disc " + std::to_string(k) +
                               " without overlap; lower preparation.initial_scale or enlarge the frame");
  }
  return d;
}

std::vector<WallSpec> frame_walls(double width, double height, const ContactParams& platen,
                                  const ContactParams& side) {
  const std::uint8_t inner = 1u << static_cast<unsigned>(Group::inner);
  std::vector<WallSpec> w(4);
  w[wall_bottom] = {Wall{0, 0, 0, 1, 0, 0}, platen, inner};
  w[wall_top] = {Wall{0, height, 0, -1, 0, 0}, platen, inner};
  w[wall_left] = {Wall{0, 0, 1, 0, 0, 0}, side, inner};
  w[wall_right] = {Wall{width, 0, -1, 0, 0, 0}, side, inner};
  return w;
}

void attach_membranes(System& sys, const MembraneSpec& m) {
  if (sys.walls.size() != 4) throw std::logic_error("attach_membranes: needs the four frame walls");
  const double y0 = sys.walls[wall_bottom].wall.py, y1 = sys.walls[wall_top].wall.py;
  const double xl = sys.walls[wall_left].wall.px, xr = sys.walls[wall_right].wall.px;
  const double h = y1 - y0;
  // neighbours overlap slightly (spacing <= 2 r): no gap anywhere, and no link starts stretched
  const auto n = static_cast<std::size_t>(std::ceil(h / (2.0 * m.radius))) + 1;
  const double spacing = h / static_cast<double>(n - 1);
  for (int side = 0; side < 2; ++side) {
    MembraneChain c;
    const Group g = side == 0 ? Group::membrane_left : Group::membrane_right;
    const double x = side == 0 ? xl - m.radius : xr + m.radius;
    for (std::size_t k = 0; k < n; ++k) {
      const double y = k + 1 == n ? y1 : y0 + spacing * static_cast<double>(k);
      c.ids.push_back(sys.particles.add(x, y, m.radius, m.density, g, static_cast<std::int32_t>(k)));
    }
    c.k_link = m.k_link;
    c.damping_ratio = m.damping_ratio;
    c.pressure = m.pressure;
    c.local_damping = m.local_damping;
    c.inside = side == 0 ? +1 : -1;
    c.wall_first = wall_bottom;
    c.wall_last = wall_top;
    c.reset_rest_lengths(sys.particles);
    sys.membranes.push_back(std::move(c));
  }
  sys.walls.resize(2);
  sys.invalidate();
}

namespace {
// bounding box of the inner discs (edges, not centres): xmin, xmax, ymin, ymax
std::array<double, 4> inner_box(const Particles& p) {
  std::array<double, 4> b = {1e300, -1e300, 1e300, -1e300};
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!p.is_inner(k)) continue;
    b[0] = std::min(b[0], p.x[k] - p.radius[k]);
    b[1] = std::max(b[1], p.x[k] + p.radius[k]);
    b[2] = std::min(b[2], p.y[k] - p.radius[k]);
    b[3] = std::max(b[3], p.y[k] + p.radius[k]);
  }
  return b;
}
}  // namespace

double specimen_height(const System& sys) {
  if (sys.walls.size() < 2) {
    const auto b = inner_box(sys.particles);
    return b[3] - b[2];
  }
  return sys.walls[wall_top].wall.py - sys.walls[wall_bottom].wall.py;
}

double specimen_area(const System& sys) {
  if (sys.walls.size() < 4 && sys.membranes.size() < 2) {
    const auto b = inner_box(sys.particles);
    return (b[1] - b[0]) * (b[3] - b[2]);
  }
  if (sys.membranes.size() < 2) {
    const double w = sys.walls[wall_right].wall.px - sys.walls[wall_left].wall.px;
    return w * specimen_height(sys);
  }
  const Particles& p = sys.particles;
  std::vector<double> xs, ys;
  const MembraneChain& left = sys.membranes[0];
  const MembraneChain& right = sys.membranes[1];
  // counter-clockwise: right chain upwards, then left chain downwards
  for (auto it = right.ids.begin(); it != right.ids.end(); ++it) {
    xs.push_back(p.x[p.index_of[*it]]);
    ys.push_back(p.y[p.index_of[*it]]);
  }
  for (auto it = left.ids.rbegin(); it != left.ids.rend(); ++it) {
    xs.push_back(p.x[p.index_of[*it]]);
    ys.push_back(p.y[p.index_of[*it]]);
  }
  auto offset = [&](const MembraneChain& c) {
    return c.surface_offset > 0 ? c.surface_offset : p.radius[p.index_of[c.ids.front()]];
  };
  const double r_left = offset(left);
  const double r_right = offset(right);
  return polygon_area(xs, ys) - r_left * left.length(p) - r_right * right.length(p);
}

BiaxialMeasures measure_biaxial(const System& sys) {
  BiaxialMeasures m;
  const Particles& p = sys.particles;
  const ContactList& cl = sys.contacts;
  m.height = specimen_height(sys);
  m.area = specimen_area(sys);
  std::vector<std::uint8_t> inner(p.size());
  std::size_t n_inner = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    inner[k] = p.is_inner(k) ? 1 : 0;
    n_inner += inner[k];
  }
  const auto sums = disc_stress_sums(p, cl, sys.wall_contacts);
  // every sum below in id order (discs) or key order (contacts): the same bits whatever the order
  // of the arrays, which changes with the rebuilds (the skin); the preparation's servo and its
  // equilibrium checks read these
  const StressResult s = set_stress(sums, inner, m.area * thickness, p.index_of);
  m.sigma = s.sigma;
  m.couple = s.couple;

  const double width = m.area / m.height;
  m.platen_load = 0.5 * (sys.wall_load(wall_bottom) + sys.wall_load(wall_top));
  m.platen_stress = m.platen_load / (width * thickness);
  m.membrane_load = 0.5 * (sys.membrane_wall_load(wall_bottom) + sys.membrane_wall_load(wall_top));
  if (sys.walls.size() >= 4)
    m.side_stress = 0.5 * (sys.wall_load(wall_left) + sys.wall_load(wall_right)) / (m.height * thickness);

  std::size_t contact_ends = 0, sliding = 0, rolling = 0, touching_all = 0;
  double force_sum = 0.0;
  for (const std::uint32_t c : cl.contacts_in_key_order()) {
    if (!(cl.state[c] & ContactState::touching)) continue;
    ++touching_all;
    force_sum += std::hypot(cl.fx[c], cl.fy[c]);
    if (c < cl.n_specimen) {
      ++m.touching;
      contact_ends += 2;
      sliding += (cl.state[c] & ContactState::sliding) ? 1 : 0;
      rolling += (cl.state[c] & ContactState::rolling_slip) ? 1 : 0;
    } else {
      contact_ends += 1;  // a membrane disc and an inner disc (or two membrane discs: rare)
    }
  }
  for (const auto& e : sys.wall_contacts.entries)
    if (e.result.touching) {
      ++contact_ends;
      ++touching_all;
      force_sum += std::hypot(e.result.fn, e.result.ft);
    }
  m.coordination = n_inner ? static_cast<double>(contact_ends) / static_cast<double>(n_inner) : 0.0;
  m.sliding_fraction = m.touching ? static_cast<double>(sliding) / static_cast<double>(m.touching) : 0.0;
  m.rolling_slip_fraction = m.touching ? static_cast<double>(rolling) / static_cast<double>(m.touching) : 0.0;
  m.mean_contact_force = touching_all ? force_sum / static_cast<double>(touching_all) : 0.0;

  double unbalanced = 0.0;
  for (const std::uint32_t k : p.index_of) {
    if (!inner[k]) continue;
    unbalanced += std::hypot(p.fx[k], p.fy[k]);
    if (p.inv_mass[k] > 0) m.kinetic_energy += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) / p.inv_mass[k];
    if (p.inv_inertia[k] > 0) m.kinetic_energy += 0.5 * p.omega[k] * p.omega[k] / p.inv_inertia[k];
  }
  m.unbalanced_ratio = (n_inner && m.mean_contact_force > 0)
                           ? unbalanced / static_cast<double>(n_inner) / m.mean_contact_force
                           : 0.0;
  return m;
}

AssemblyStats assembly_stats(const System& sys) {
  const Particles& p = sys.particles;
  const ContactList& cl = sys.contacts;
  AssemblyStats st;
  std::vector<std::uint32_t> contacts(p.size(), 0);
  double fxx = 0, fyy = 0, fxy = 0;
  for (const std::uint32_t c : cl.contacts_in_key_order()) {  // the same bits in any array order
    if (!(cl.state[c] & ContactState::touching)) continue;
    const std::uint32_t a = cl.i[c], b = cl.j[c];
    ++contacts[a];
    ++contacts[b];
    if (c >= cl.n_specimen) continue;
    const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
    const double len2 = dx * dx + dy * dy;
    fxx += dx * dx / len2;
    fyy += dy * dy / len2;
    fxy += dx * dy / len2;
    ++st.contacts;
  }
  for (const auto& e : sys.wall_contacts.entries)
    if (e.result.touching) ++contacts[e.particle];
  std::size_t n_inner = 0, ends = 0, rattlers = 0;
  double solid = 0.0;
  for (const std::uint32_t k : p.index_of) {
    if (!p.is_inner(k)) continue;
    ++n_inner;
    ends += contacts[k];
    rattlers += contacts[k] < 2 ? 1 : 0;
    solid += std::numbers::pi * p.radius[k] * p.radius[k];
  }
  if (n_inner == 0) return st;
  const auto n = static_cast<double>(n_inner);
  st.solid_fraction = solid * thickness / (specimen_area(sys) * thickness);
  st.coordination = static_cast<double>(ends) / n;
  st.coordination_inner = 2.0 * static_cast<double>(st.contacts) / n;
  st.rattlers = static_cast<double>(rattlers) / n;
  if (st.contacts > 0) {
    const auto nc = static_cast<double>(st.contacts);
    fxx /= nc, fyy /= nc, fxy /= nc;
    // eigenvalues of the 2x2 symmetric F (trace 1)
    const double half_diff = std::sqrt(0.25 * (fxx - fyy) * (fxx - fyy) + fxy * fxy);
    st.fabric_anisotropy = 2.0 * (2.0 * half_diff) / (fxx + fyy);
    st.fabric_yy_minus_xx = fyy - fxx;
  }
  return st;
}

void servo_walls(System& sys, bool sides, double target, double gain, double max_speed) {
  const double h = specimen_height(sys);
  const double width = specimen_area(sys) / h;
  // opposite walls move together, symmetrically, on their mean stress: two independent servos
  // would leave the rigid translation of the specimen uncontrolled (it drifts)
  auto pair = [&](std::uint32_t a, std::uint32_t b, double length, bool platens) {
    double load = sys.wall_load(a) + sys.wall_load(b);
    // a platen's load includes what the membrane end discs tied to it pass on
    if (platens) load += sys.membrane_wall_load(a) + sys.membrane_wall_load(b);
    const double stress = 0.5 * load / (length * thickness);
    const double nc = std::max<double>(
        1.0, 0.5 * static_cast<double>(sys.wall_contacts.touching(a) + sys.wall_contacts.touching(b)));
    double v = gain * (target - stress) * length * thickness / (sys.walls[a].law.kn * nc * sys.params.dt);
    v = std::clamp(v, -max_speed, max_speed);
    for (const std::uint32_t w : {a, b}) {
      Wall& wall = sys.walls[w].wall;
      wall.vx = v * wall.nx;
      wall.vy = v * wall.ny;
    }
  };
  pair(wall_bottom, wall_top, width, true);
  if (sides && sys.walls.size() >= 4) pair(wall_left, wall_right, h, false);
}

namespace {
// Winding number of the closed polygon (xs, ys) around (x, y): 0 outside. Robust where a chain
// folds back on itself, unlike a test against the chain's x at height y.
int winding_number(const std::vector<double>& xs, const std::vector<double>& ys, double x, double y) {
  int w = 0;
  const std::size_t n = xs.size();
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t b = (a + 1) % n;
    const double cross = (xs[b] - xs[a]) * (y - ys[a]) - (x - xs[a]) * (ys[b] - ys[a]);
    if (ys[a] <= y) {
      if (ys[b] > y && cross > 0) ++w;
    } else if (ys[b] <= y && cross < 0) {
      --w;
    }
  }
  return w;
}
}  // namespace

void calibrate_membrane_offsets(System& sys) {
  const Particles& p = sys.particles;
  const ContactList& cl = sys.contacts;
  for (MembraneChain& m : sys.membranes) {
    const auto g = p.group[p.index_of[m.ids.front()]];
    double moment = 0.0, force = 0.0;
    for (const std::uint32_t c : cl.contacts_in_key_order()) {  // the same bits in any array order
      if (c < cl.n_specimen || !(cl.state[c] & ContactState::touching)) continue;
      const std::uint32_t a = cl.i[c], b = cl.j[c];
      std::uint32_t mem = a, in = b;
      if (p.group[b] == g && p.is_inner(a)) std::swap(mem, in);
      if (p.group[mem] != g || !p.is_inner(in)) continue;
      const double dx = p.x[in] - p.x[mem], dy = p.y[in] - p.y[mem];
      const double len = std::hypot(dx, dy);
      const double arm = p.radius[mem] - 0.5 * (p.radius[mem] + p.radius[in] - len);
      const double fx = std::abs(cl.fx[c]);  // lateral force the contact carries
      moment += std::abs(arm * dx / len) * fx;
      force += fx;
    }
    if (force > 0) m.surface_offset = moment / force;
  }
}

std::int64_t find_escaped(const System& sys) {
  const Particles& p = sys.particles;
  if (sys.walls.size() < 2) {  // no boundaries: only non-finite positions count
    for (std::size_t k = 0; k < p.size(); ++k)
      if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k])) return p.id[k];
    return -1;
  }
  const double y0 = sys.walls[wall_bottom].wall.py, y1 = sys.walls[wall_top].wall.py;
  // the specimen outline: the right chain upwards, the left chain downwards (closed by the platens)
  std::vector<double> poly_x, poly_y;
  if (sys.membranes.size() >= 2) {
    for (const auto id : sys.membranes[1].ids) {
      poly_x.push_back(p.x[p.index_of[id]]);
      poly_y.push_back(p.y[p.index_of[id]]);
    }
    for (auto it = sys.membranes[0].ids.rbegin(); it != sys.membranes[0].ids.rend(); ++it) {
      poly_x.push_back(p.x[p.index_of[*it]]);
      poly_y.push_back(p.y[p.index_of[*it]]);
    }
  }
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!p.is_inner(k)) continue;
    const double x = p.x[k], y = p.y[k];
    if (!std::isfinite(x) || !std::isfinite(y) || y < y0 || y > y1) return p.id[k];
    if (sys.membranes.size() >= 2) {
      if (winding_number(poly_x, poly_y, x, y) == 0) return p.id[k];
    } else if (sys.walls.size() >= 4) {
      if (x < sys.walls[wall_left].wall.px || x > sys.walls[wall_right].wall.px) return p.id[k];
    }
  }
  return -1;
}

std::size_t flag_tracers(System& sys, double spacing, double half_width) {
  Particles& p = sys.particles;
  double xmin = 1e300, xmax = -1e300;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.is_inner(k)) {
      xmin = std::min(xmin, p.x[k]);
      xmax = std::max(xmax, p.x[k]);
    }
  const double xc = 0.5 * (xmin + xmax);
  const auto box = inner_box(p);
  const double yc = sys.walls.size() >= 2
                        ? 0.5 * (sys.walls[wall_bottom].wall.py + sys.walls[wall_top].wall.py)
                        : 0.5 * (box[2] + box[3]);
  std::size_t n = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.tracer[k] = 0;
    if (!p.is_inner(k)) continue;
    const double dx = std::remainder(p.x[k] - xc, spacing), dy = std::remainder(p.y[k] - yc, spacing);
    if (std::abs(dx) <= half_width || std::abs(dy) <= half_width) {
      p.tracer[k] = 1;
      ++n;
    }
  }
  return n;
}

}  // namespace mdem
