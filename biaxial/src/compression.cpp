#include "mdem/biaxial/compression.hpp"

#include <cmath>

#include "mdem/biaxial/measures.hpp"
#include "mdem/biaxial/platens.hpp"

namespace mdem {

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
