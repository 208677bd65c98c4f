#include "mdem/biaxial/membranes.hpp"

#include <cmath>
#include <stdexcept>

#include "mdem/biaxial/pair_classes.hpp"
#include "mdem/biaxial/platens.hpp"

namespace mdem {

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
  sys.params.pairs = biaxial_pair_classes();
  sys.invalidate();
}

void calibrate_membrane_offsets(System& sys) {
  require_measured(sys.contacts, "calibrate_membrane_offsets");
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

MembraneSpec membrane_spec(const Scene& sc) {
  MembraneSpec ms;
  ms.radius = sc.membrane.radius;
  ms.density = sc.membrane.density;
  ms.k_link = sc.membrane.k_link;
  ms.damping_ratio = sc.membrane.damping_ratio;
  ms.local_damping = sc.membrane.local_damping;
  ms.pressure = sc.loading.confining_pressure;
  return ms;
}

void reset_membrane_rest_lengths(System& sys) {
  for (MembraneChain& m : sys.membranes) m.reset_rest_lengths(sys.particles, true);
}

}  // namespace mdem
