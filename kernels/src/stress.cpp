#include "mdem/stress.hpp"

#include "mdem/threading.hpp"

#include <cmath>

namespace mdem {

std::vector<DiscStress> disc_stress_sums(const Particles& p, const ContactList& cl,
                                         const WallContacts& wc) {
  require_measured(cl, "disc_stress_sums");
  std::vector<DiscStress> out(p.size());
  const auto np = static_cast<std::ptrdiff_t>(p.size());
#pragma omp parallel for schedule(static) if (np > parallel_threshold)
  for (std::ptrdiff_t kk = 0; kk < np; ++kk) {
    const auto k = static_cast<std::size_t>(kk);
    DiscStress s;
    for (std::uint32_t e = cl.gather_start[k]; e < cl.gather_start[k + 1]; ++e) {
      const std::uint32_t c = cl.gather_entry[e] >> 1;
      if (!(cl.state[c] & ContactState::touching)) continue;
      const std::uint32_t a = cl.i[c], b = cl.j[c];
      const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
      const double len = std::sqrt(dx * dx + dy * dy);
      const Eigen::Vector2d n(dx / len, dy / len);
      const double delta = p.radius[a] + p.radius[b] - len;
      const double arm = p.radius[k] - 0.5 * delta;
      const Eigen::Vector2d f(cl.fx[c], cl.fy[c]);  // on j
      // -(x_c - x_p) (x) f_on_p = arm n (x) f_j for both ends; couple: -arm n M (M on i)
      s.sigma_v += arm * n * f.transpose();
      s.couple_v -= arm * n * cl.moment[c];
    }
    out[k] = s;
  }
  for (const auto& e : wc.entries) {
    if (!e.result.touching) continue;
    const std::size_t k = e.particle;
    const Eigen::Vector2d n(e.nx, e.ny), t(-e.ny, e.nx);
    const double arm = p.radius[k] - 0.5 * e.delta;  // contact point at arm n from the centre
    const Eigen::Vector2d f_wall = e.result.fn * n + e.result.ft * t;  // force on the wall
    out[k].sigma_v += arm * n * f_wall.transpose();
    out[k].couple_v -= arm * n * e.result.moment;
  }
  return out;
}

StressResult set_stress(const std::vector<DiscStress>& sums, const std::vector<std::uint8_t>& mask,
                        double volume, std::span<const std::uint32_t> order) {
  StressResult r;
  const std::size_t n = order.empty() ? sums.size() : order.size();
  for (std::size_t q = 0; q < n; ++q) {
    const std::size_t k = order.empty() ? q : order[q];
    if (!mask[k]) continue;
    r.sigma += sums[k].sigma_v;
    r.couple += sums[k].couple_v;
  }
  r.sigma /= volume;
  r.couple /= volume;
  return r;
}

StressResult pair_stress(const Particles& p, const ContactList& cl, std::size_t begin,
                         std::size_t end, double volume) {
  require_measured(cl, "pair_stress");
  StressResult r;
  for (std::size_t c = begin; c < end; ++c) {
    if (!(cl.state[c] & ContactState::touching)) continue;
    const std::uint32_t a = cl.i[c], b = cl.j[c];
    const Eigen::Vector2d l(p.x[b] - p.x[a], p.y[b] - p.y[a]);
    const Eigen::Vector2d f(cl.fx[c], cl.fy[c]);
    r.sigma += l * f.transpose();
    r.couple -= l * cl.moment[c];
  }
  r.sigma /= volume;
  r.couple /= volume;
  return r;
}

}  // namespace mdem
