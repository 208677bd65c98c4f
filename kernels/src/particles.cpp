#include "mdem/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mdem {

double disc_mass(double r, double rho) { return rho * std::numbers::pi * r * r * thickness; }

std::uint32_t Particles::add(double x0, double y0, double r, double density, Group g,
                             std::int32_t chain_pos) {
  const auto new_id = static_cast<std::uint32_t>(size());
  const double m = disc_mass(r, density);
  x.push_back(x0);
  y.push_back(y0);
  vx.push_back(0.0);
  vy.push_back(0.0);
  omega.push_back(0.0);
  theta.push_back(0.0);
  fx.push_back(0.0);
  fy.push_back(0.0);
  torque.push_back(0.0);
  radius.push_back(r);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.5 * m * r * r));
  id.push_back(new_id);
  group.push_back(static_cast<std::uint8_t>(g));
  chain.push_back(chain_pos);
  tracer.push_back(0);
  index_of.push_back(new_id);
  return new_id;
}

namespace {
// v reordered through `out`, which then holds v's old buffer: the next array of the same type
// (of the same size) reuses it, so a permute allocates one buffer of each type, not one for each
// of sixteen arrays
template <class V>
void apply_order(V& v, std::span<const std::uint32_t> order, V& out) {
  out.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
  v.swap(out);
}
}  // namespace

void Particles::permute(std::span<const std::uint32_t> order) {
  aligned_vector<double> d;
  for (auto* v : {&x, &y, &vx, &vy, &omega, &theta, &fx, &fy, &torque, &radius, &inv_mass, &inv_inertia})
    apply_order(*v, order, d);
  aligned_vector<std::uint8_t> b;
  apply_order(group, order, b);
  apply_order(tracer, order, b);
  aligned_vector<std::uint32_t> u;
  apply_order(id, order, u);
  aligned_vector<std::int32_t> c;
  apply_order(chain, order, c);
  for (std::size_t k = 0; k < id.size(); ++k) index_of[id[k]] = static_cast<std::uint32_t>(k);
}

void Particles::clear_forces() {
  std::fill(fx.begin(), fx.end(), 0.0);
  std::fill(fy.begin(), fy.end(), 0.0);
  std::fill(torque.begin(), torque.end(), 0.0);
}

}  // namespace mdem
