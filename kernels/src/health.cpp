#include "mdem/health.hpp"

#include <algorithm>
#include <cmath>

#include "mdem/format.hpp"

namespace mdem {

std::string NonFinite::message() const {
  if (!*this) return "all values finite";
  std::string where;
  if (quantity.rfind("wall contact", 0) == 0)
    where = "contact of disc " + std::to_string(id) + " with wall " + std::to_string(other);
  else if (quantity.rfind("contact", 0) == 0)
    where = "contact of discs " + std::to_string(id) + " and " + std::to_string(other);
  else if (quantity.rfind("wall", 0) == 0)
    where = "wall " + std::to_string(other);
  else if (quantity.rfind("membrane", 0) == 0)
    where = "membrane " + std::to_string(other) + " at disc " + std::to_string(id);
  else
    where = "disc " + std::to_string(id);
  return where + ": " + quantity + " = " + format("%.6g", value);
}

NonFinite first_non_finite(const Particles& p) {
  const std::pair<const char*, const aligned_vector<double>*> fields[] = {
      {"x", &p.x},   {"y", &p.y},         {"vx", &p.vx}, {"vy", &p.vy},         {"omega", &p.omega},
      {"theta", &p.theta}, {"fx", &p.fx}, {"fy", &p.fy}, {"torque", &p.torque}};
  NonFinite r;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (r.id >= 0 && p.id[k] >= r.id) continue;  // only a lower id can replace the one found
    for (const auto& [name, v] : fields) {
      if (!std::isfinite((*v)[k])) {
        r.id = p.id[k];
        r.quantity = name;
        r.value = (*v)[k];
        break;
      }
    }
  }
  return r;
}

NonFinite first_non_finite(const System& s) {
  if (NonFinite r = first_non_finite(s.particles)) return r;
  const Particles& p = s.particles;
  const ContactList& cl = s.contacts;
  const std::pair<const char*, const aligned_vector<double>*> fields[] = {
      {"contact u_s", &cl.u_s}, {"contact theta_r", &cl.theta_r}, {"contact fn", &cl.fn},
      {"contact ft", &cl.ft},   {"contact moment", &cl.moment}};
  NonFinite r;
  std::uint64_t best = ~std::uint64_t{0};
  for (std::size_t c = 0; c < cl.size(); ++c) {
    if (cl.key[c] >= best) continue;  // the lowest key (lower id, then the other) wins
    for (const auto& [name, v] : fields) {
      if (!std::isfinite((*v)[c])) {
        best = cl.key[c];
        r.id = p.id[cl.i[c]];
        r.other = p.id[cl.j[c]];
        r.quantity = name;
        r.value = (*v)[c];
        break;
      }
    }
  }
  if (r) return r;
  for (const auto& e : s.wall_contacts.entries) {  // ordered by wall, then id
    const std::pair<const char*, double> values[] = {{"wall contact u_s", e.history.u_s},
                                                     {"wall contact theta_r", e.history.theta_r},
                                                     {"wall contact fn", e.result.fn},
                                                     {"wall contact ft", e.result.ft}};
    for (const auto& [name, v] : values)
      if (!std::isfinite(v)) return NonFinite{e.id, e.wall, name, v};
  }
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const Wall& wl = s.walls[w].wall;
    const std::pair<const char*, double> values[] = {
        {"wall px", wl.px}, {"wall py", wl.py}, {"wall vx", wl.vx}, {"wall vy", wl.vy}};
    for (const auto& [name, v] : values)
      if (!std::isfinite(v)) return NonFinite{-1, static_cast<std::int64_t>(w), name, v};
  }
  for (std::size_t m = 0; m < s.membranes.size(); ++m) {
    const MembraneChain& mc = s.membranes[m];
    for (std::size_t k = 0; k < mc.rest.size(); ++k)
      if (!std::isfinite(mc.rest[k]))
        return NonFinite{mc.ids[k], static_cast<std::int64_t>(m), "membrane link rest length",
                         mc.rest[k]};
  }
  return {};
}

double elastic_energy(const System& s) {
  require_measured(s.contacts, "elastic_energy");
  const Particles& p = s.particles;
  const ContactList& cl = s.contacts;
  double e = 0.0;
  for (std::size_t c = 0; c < cl.size(); ++c) {
    if (!(cl.state[c] & ContactState::touching)) continue;
    const std::uint32_t a = cl.i[c], b = cl.j[c];
    const double delta = p.radius[a] + p.radius[b] - std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]);
    const ContactParams& law = c < cl.n_specimen ? s.params.specimen : s.params.boundary;
    e += contact_elastic_energy(law, delta, ContactHistory{cl.u_s[c], cl.theta_r[c]});
  }
  for (const auto& w : s.wall_contacts.entries)
    if (w.result.touching) e += contact_elastic_energy(s.walls[w.wall].law, w.delta, w.history);
  for (const MembraneChain& m : s.membranes) {
    const std::size_t n = m.ids.size();
    for (std::size_t k = 0; k < m.rest.size(); ++k) {
      const std::uint32_t a = p.index_of[m.ids[k]], b = p.index_of[m.ids[(k + 1) % n]];
      const double stretch = std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]) - m.rest[k];
      if (stretch > 0.0 || !m.tension_only) e += 0.5 * m.k_link * stretch * stretch;
    }
  }
  return e;
}

double mechanical_energy(const System& s) { return s.kinetic_energy() + elastic_energy(s); }

std::optional<std::string> EnergyWatch::sample(std::uint64_t cycle, double energy) {
  if (!std::isfinite(energy))
    return "energy blow-up at cycle " + std::to_string(cycle) + ": the mechanical energy is " +
           format("%.6g", energy) + " J/m";
  while (!recent_.empty() && recent_.front().first + s_.window < cycle) recent_.pop_front();
  std::optional<std::string> msg;
  if (!recent_.empty() || s_.floor > 0.0) {
    const bool from_floor = recent_.empty() || recent_.front().second < s_.floor;
    const double ref = from_floor ? s_.floor : recent_.front().second;
    // a reference of exactly 0 (everything at rest, nothing overlapping) has no round-off that an
    // unstable step could amplify: motion from there is not a blow-up
    if (ref > 0.0 && energy > s_.factor * ref) {
      std::string why = from_floor ? "the floor " + format("%.6g", ref) + " J/m"
                                   : "its least value " + format("%.6g", ref) + " J/m at cycle " +
                                         std::to_string(recent_.front().first) + " (within " +
                                         std::to_string(s_.window) + " cycles)";
      msg = "energy blow-up at cycle " + std::to_string(cycle) + ": the mechanical energy " +
            format("%.6g", energy) + " J/m is " + format("%.6g", energy / ref) + " times " + why +
            "; an unstable time step (above the critical one) gives this runaway growth";
    }
  }
  while (!recent_.empty() && recent_.back().second >= energy) recent_.pop_back();
  recent_.emplace_back(cycle, energy);
  return msg;
}

}  // namespace mdem
