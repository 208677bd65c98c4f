#include "mdem/biaxial/measures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "mdem/biaxial/platens.hpp"
#include "mdem/stress.hpp"

namespace mdem {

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
  require_measured(sys.contacts, "measure_biaxial");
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
  require_measured(sys.contacts, "assembly_stats");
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

/// Where the winding test of find_escaped (~13 ms on 16k discs and a 464-vertex outline) cannot
/// find a disc: with both chains finite and running from the bottom platen (first disc at or below
/// it) to the top one (last disc at or above it; the tied end discs sit on the platens), every
/// point strictly between the platens and strictly between the left chain's innermost centre and
/// the right chain's: a horizontal ray from it crosses the right chain once upwards and neither the
/// left chain nor the outline's edges along the platens, winding number 1. `valid` false: nowhere.
struct InnerBand {
  bool valid = false;
  double left = 0, right = 0, y0 = 0, y1 = 0;  // m
  [[nodiscard]] bool holds(double x, double y) const { return valid && x > left && x < right && y > y0 && y < y1; }
};

InnerBand inner_band(const System& sys, double y0, double y1) {
  const Particles& p = sys.particles;
  const auto spans = [&](const MembraneChain& m) {
    return !m.ids.empty() && p.y[p.index_of[m.ids.front()]] <= y0 && p.y[p.index_of[m.ids.back()]] >= y1;
  };
  bool valid = spans(sys.membranes[0]) && spans(sys.membranes[1]);  // NaN compares false: not valid
  double left = -std::numeric_limits<double>::infinity(), right = std::numeric_limits<double>::infinity();
  for (const std::uint32_t id : sys.membranes[0].ids) {
    const std::uint32_t k = p.index_of[id];
    valid = valid && std::isfinite(p.x[k]) && std::isfinite(p.y[k]);
    left = std::max(left, p.x[k]);
  }
  for (const std::uint32_t id : sys.membranes[1].ids) {
    const std::uint32_t k = p.index_of[id];
    valid = valid && std::isfinite(p.x[k]) && std::isfinite(p.y[k]);
    right = std::min(right, p.x[k]);
  }
  return {valid, left, right, y0, y1};
}
}  // namespace

std::int64_t find_escaped(const System& sys) {
  const Particles& p = sys.particles;
  if (sys.walls.size() < 2) {  // no boundaries: only non-finite positions count
    for (std::size_t k = 0; k < p.size(); ++k)
      if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k])) return p.id[k];
    return -1;
  }
  const double y0 = sys.walls[wall_bottom].wall.py, y1 = sys.walls[wall_top].wall.py;
  // the discs in the inner band need no winding test (once the specimen barrels, only those near
  // the membranes are left for it): the same disc found, at a fraction of the cost
  const InnerBand band = sys.membranes.size() >= 2 ? inner_band(sys, y0, y1) : InnerBand{};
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
    if (band.holds(x, y)) continue;
    if (!std::isfinite(x) || !std::isfinite(y) || y < y0 || y > y1) return p.id[k];
    if (sys.membranes.size() >= 2) {
      if (winding_number(poly_x, poly_y, x, y) == 0) return p.id[k];
    } else if (sys.walls.size() >= 4) {
      if (x < sys.walls[wall_left].wall.px || x > sys.walls[wall_right].wall.px) return p.id[k];
    }
  }
  return -1;
}

}  // namespace mdem
