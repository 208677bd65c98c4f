#include "mdem/boundaries.hpp"

#include <algorithm>
#include <cmath>

namespace mdem {

void WallContacts::rebuild(const Particles& p, const std::vector<WallSpec>& walls, double skin) {
  std::vector<Entry> next;
  for (std::uint32_t w = 0; w < walls.size(); ++w) {
    const WallSpec& ws = walls[w];
    std::vector<Entry> on_wall;
    for (std::uint32_t k = 0; k < p.size(); ++k) {
      if (!(ws.groups & (1u << p.group[k]))) continue;
      if (ws.wall.gap(p.x[k], p.y[k], p.radius[k]) < skin)
        on_wall.push_back(Entry{w, k, p.id[k], {}, {}, -ws.wall.nx, -ws.wall.ny, 0.0});
    }
    std::sort(on_wall.begin(), on_wall.end(), [](const Entry& a, const Entry& b) { return a.id < b.id; });
    next.insert(next.end(), on_wall.begin(), on_wall.end());
  }
  // carry history: both sequences are ordered by (wall, id)
  std::size_t a = 0;
  for (Entry& e : next) {
    while (a < entries.size() &&
           (entries[a].wall < e.wall || (entries[a].wall == e.wall && entries[a].id < e.id)))
      ++a;
    if (a < entries.size() && entries[a].wall == e.wall && entries[a].id == e.id)
      e.history = entries[a].history;
  }
  entries.swap(next);
}

void WallContacts::apply(Particles& p, const std::vector<WallSpec>& walls, double dt) {
  // entries are ordered by wall: one law variant per wall, chosen once
  std::size_t e0 = 0;
  while (e0 < entries.size()) {
    const std::uint32_t w = entries[e0].wall;
    std::size_t e1 = e0;
    while (e1 < entries.size() && entries[e1].wall == w) ++e1;
    const WallSpec& ws = walls[w];
    // the wall's contacts through the law at once (its constants set up once), then their forces
    const std::size_t n = e1 - e0;
    geometry_.resize(n);
    history_.resize(n);
    result_.resize(n);
    for (std::size_t q = 0; q < n; ++q) {
      Entry& e = entries[e0 + q];
      const std::uint32_t k = e.particle;
      geometry_[q] = disc_wall_geometry(ws.wall, p.x[k], p.y[k], p.vx[k], p.vy[k], p.omega[k], p.radius[k],
                                        1.0 / p.inv_mass[k]);
      history_[q] = e.history;
    }
    contact_laws(ws.law, variant_for(ws.law), n, geometry_.data(), history_.data(), result_.data(), dt);
    for (std::size_t q = 0; q < n; ++q) {
      Entry& e = entries[e0 + q];
      const std::uint32_t k = e.particle;
      const ContactGeometry& g = geometry_[q];
      e.delta = g.delta;
      e.history = history_[q];
      e.result = result_[q];
      const double tx = -g.ny, ty = g.nx;
      // the disc is body i: it receives -(N n + T t)
      p.fx[k] -= e.result.fn * g.nx + e.result.ft * tx;
      p.fy[k] -= e.result.fn * g.ny + e.result.ft * ty;
      p.torque[k] += e.result.torque_i;
    }
    e0 = e1;
  }
}

double WallContacts::wall_load(std::uint32_t w) const {
  double f = 0.0;
  for (const Entry& e : entries)
    if (e.wall == w) f += e.result.fn;
  return f;
}

std::size_t WallContacts::touching(std::uint32_t w) const {
  std::size_t n = 0;
  for (const Entry& e : entries)
    if (e.wall == w && e.result.touching) ++n;
  return n;
}

namespace {
struct Link {
  double ux, uy, force;  // unit vector from a to b, link force (tension positive), N
};
Link link_between(const Particles& p, std::uint32_t a, std::uint32_t b, double rest, double k_link,
                  double zeta, bool tension_only) {
  const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
  const double len = std::sqrt(dx * dx + dy * dy);
  const double ux = dx / len, uy = dy / len;
  if (tension_only && len <= rest) return {ux, uy, 0.0};  // slack (in a biaxial test, most links most cycles)
  const double rate = (p.vx[b] - p.vx[a]) * ux + (p.vy[b] - p.vy[a]) * uy;  // m/s, lengthening
  const double ma = 1.0 / p.inv_mass[a], mb = 1.0 / p.inv_mass[b];
  const double c = 2.0 * zeta * std::sqrt(ma * mb / (ma + mb) * k_link);
  return {ux, uy, k_link * (len - rest) + c * rate};
}
}  // namespace

void MembraneChain::apply(Particles& p) {
  const std::size_t n = ids.size();
  if (n < 2) return;
  const std::size_t nlinks = closed ? n : n - 1;
  for (std::size_t k = 0; k < nlinks; ++k) {
    const std::uint32_t a = p.index_of[ids[k]], b = p.index_of[ids[(k + 1) % n]];
    if (tension_only) rest[k] = std::min(rest[k], std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]));
    const Link l = link_between(p, a, b, rest[k], k_link, damping_ratio, tension_only);
    p.fx[a] += l.force * l.ux;
    p.fy[a] += l.force * l.uy;
    p.fx[b] -= l.force * l.ux;
    p.fy[b] -= l.force * l.uy;
  }
  if (pressure == 0.0) return;
  const double s = 0.5 * pressure * thickness * static_cast<double>(inside);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t self = p.index_of[ids[k]];
    std::uint32_t prev = self, next = self;
    if (k > 0 || closed) prev = p.index_of[ids[(k + n - 1) % n]];
    if (k + 1 < n || closed) next = p.index_of[ids[(k + 1) % n]];
    const double cx = p.x[next] - p.x[prev], cy = p.y[next] - p.y[prev];
    // inside = +1: rotate the chord by -90 deg, (cx, cy) -> (cy, -cx)
    p.fx[self] += s * cy;
    p.fy[self] -= s * cx;
  }
}

void MembraneChain::damp(Particles& p) const {
  if (!(local_damping > 0.0)) return;
  auto sgn = [](double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); };
  for (const std::uint32_t id : ids) {
    const std::uint32_t k = p.index_of[id];
    p.fx[k] -= local_damping * std::abs(p.fx[k]) * sgn(p.vx[k]);
    p.fy[k] -= local_damping * std::abs(p.fy[k]) * sgn(p.vy[k]);
  }
}

void MembraneChain::reset_rest_lengths(const Particles& p, bool cap_at_touching) {
  const std::size_t n = ids.size();
  rest.assign(closed ? n : (n > 0 ? n - 1 : 0), 0.0);
  for (std::size_t k = 0; k < rest.size(); ++k) {
    const std::uint32_t a = p.index_of[ids[k]], b = p.index_of[ids[(k + 1) % n]];
    const double len = std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]);
    rest[k] = cap_at_touching ? std::min(len, p.radius[a] + p.radius[b]) : len;
  }
}

double MembraneChain::link_force(const Particles& p, std::size_t k) const {
  const std::uint32_t a = p.index_of[ids[k]], b = p.index_of[ids[(k + 1) % ids.size()]];
  return link_between(p, a, b, rest[k], k_link, damping_ratio, tension_only).force;
}

double MembraneChain::length(const Particles& p) const {
  double len = 0.0;
  const std::size_t n = ids.size();
  const std::size_t nlinks = closed ? n : (n > 0 ? n - 1 : 0);
  for (std::size_t k = 0; k < nlinks; ++k) {
    const std::uint32_t a = p.index_of[ids[k]], b = p.index_of[ids[(k + 1) % n]];
    len += std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]);
  }
  return len;
}

double polygon_area(const std::vector<double>& xs, const std::vector<double>& ys) {
  double a = 0.0;
  const std::size_t n = xs.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t l = (k + 1) % n;
    a += xs[k] * ys[l] - xs[l] * ys[k];
  }
  return 0.5 * a;
}

}  // namespace mdem
