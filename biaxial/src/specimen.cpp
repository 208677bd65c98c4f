#include "mdem/biaxial/specimen.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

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

SpecimenSpec specimen_spec(const Scene& sc) {
  SpecimenSpec s;
  // preparation.frame_solid_fraction: the discs are generated in the frame shrunk (same aspect
  // ratio) so that at full size they fill that fraction of it; a frame already as dense is kept
  const double phi = solid_fraction(sc), target = sc.preparation.frame_solid_fraction;
  const double shrink = target > phi ? std::sqrt(phi / target) : 1.0;
  s.count = static_cast<std::size_t>(sc.specimen.count);
  s.radii = sc.specimen.radii;
  s.fractions = sc.specimen.fractions;
  s.density = sc.specimen.density;
  s.seed = static_cast<std::uint64_t>(sc.specimen.seed);
  s.width = sc.specimen.width * shrink;
  s.height = sc.specimen.height * shrink;
  s.initial_scale = sc.preparation.initial_scale;
  return s;
}

CompactionEstimate estimate_compaction(const Scene& sc, double dt) {
  const SpecimenSpec spec = specimen_spec(sc);
  CompactionEstimate e;
  e.width = spec.width;
  e.height = spec.height;
  const double disc_area = solid_fraction(sc) * sc.specimen.width * sc.specimen.height;
  e.solid_fraction = disc_area / (e.width * e.height);
  e.packed_solid_fraction = std::max(Scene{}.preparation.frame_solid_fraction, e.solid_fraction);
  // (W - d)(H - d) = A / phi_packed, the smaller root
  const double packed_area = disc_area / e.packed_solid_fraction;
  const double sum = e.width + e.height;
  const double disc = std::max(0.0, sum * sum - 4.0 * (e.width * e.height - packed_area));
  e.travel = std::max(0.0, 0.5 * (sum - std::sqrt(disc)));
  e.packed_width = e.width - e.travel;
  e.packed_height = e.height - e.travel;
  e.cycles = e.travel / (2.0 * sc.preparation.max_wall_speed * dt);
  return e;
}

Box add_discs(System& sys, const DiscSet& d, double density) {
  Box b{1e300, 1e300, -1e300, -1e300};
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    b.x0 = std::min(b.x0, d.x[k] - d.r[k]);
    b.x1 = std::max(b.x1, d.x[k] + d.r[k]);
    b.y0 = std::min(b.y0, d.y[k] - d.r[k]);
    b.y1 = std::max(b.y1, d.y[k] + d.r[k]);
  }
  const bool moving = d.vx.size() == d.x.size();
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    const std::uint32_t id = sys.particles.add(d.x[k], d.y[k], d.r[k], density);
    if (!moving) continue;
    sys.particles.vx[id] = d.vx[k];
    sys.particles.vy[id] = d.vy[k];
    sys.particles.omega[id] = d.omega[k];
  }
  return b;
}

}  // namespace mdem
