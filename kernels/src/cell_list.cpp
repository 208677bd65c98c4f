#include "mdem/cell_list.hpp"

#include "mdem/aligned.hpp"
#include "mdem/threading.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>

namespace mdem {

void CellList::build(const Particles& p, double min_cell) {
  const std::size_t n = p.size();
  double xmin = std::numeric_limits<double>::max(), ymin = xmin;
  double xmax = std::numeric_limits<double>::lowest(), ymax = xmax;
  bool finite = true;  // std::min/max skip a NaN, so the bounding box alone would not show one
  for (std::size_t k = 0; k < n; ++k) {
    xmin = std::min(xmin, p.x[k]);
    xmax = std::max(xmax, p.x[k]);
    ymin = std::min(ymin, p.y[k]);
    ymax = std::max(ymax, p.y[k]);
    finite = finite && std::isfinite(p.x[k]) && std::isfinite(p.y[k]);
  }
  if (n == 0) xmin = xmax = ymin = ymax = 0.0;
  if (!finite || !(min_cell > 0.0) || !std::isfinite(xmax - xmin) || !std::isfinite(ymax - ymin))
    throw std::runtime_error("cell list: non-finite particle positions or cell size");
  cell = min_cell;
  x0 = xmin;
  y0 = ymin;
  const double span_limit = 1.0e7;  // cells per axis: a guard against runaway discs
  const double cx = std::floor((xmax - xmin) / cell) + 1, cy = std::floor((ymax - ymin) / cell) + 1;
  if (cx * cy > span_limit)
    throw std::runtime_error("cell list: the discs spread over too many cells (a disc escaped?)");
  nx = static_cast<int>(cx);
  ny = static_cast<int>(cy);
  const std::size_t ncell = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  scan.clear();
  cell_start.assign(ncell + 1, 0);
  std::vector<std::uint32_t> cell_of(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto c = static_cast<std::uint32_t>(cell_y(p.y[k]) * nx + cell_x(p.x[k]));
    cell_of[k] = c;
    ++cell_start[c + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
  sorted.resize(n);
  std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t k = 0; k < n; ++k) sorted[fill[cell_of[k]]++] = static_cast<std::uint32_t>(k);
}

int CellList::cell_x(double x) const {
  return std::clamp(static_cast<int>((x - x0) / cell), 0, nx - 1);
}
int CellList::cell_y(double y) const {
  return std::clamp(static_cast<int>((y - y0) / cell), 0, ny - 1);
}

namespace {
// Appends the cells of the square [x0, x0 + size) x [y0, y0 + size) that lie in the grid, in Z
// order: its quadrants (x0, y0), (x0 + h, y0), (x0, y0 + h), (x0 + h, y0 + h).
void z_order_quadrant(std::uint32_t nx, std::uint32_t ny, std::uint32_t x0, std::uint32_t y0, std::uint32_t size,
                      std::vector<std::uint32_t>& out) {
  if (x0 >= nx || y0 >= ny) return;
  if (size == 1) {
    out.push_back(y0 * nx + x0);
    return;
  }
  const std::uint32_t h = size / 2;
  z_order_quadrant(nx, ny, x0, y0, h, out);
  z_order_quadrant(nx, ny, x0 + h, y0, h, out);
  z_order_quadrant(nx, ny, x0, y0 + h, h, out);
  z_order_quadrant(nx, ny, x0 + h, y0 + h, h, out);
}
}  // namespace

std::vector<std::uint32_t> z_order_cells(int nx, int ny) {
  const auto ux = static_cast<std::uint32_t>(std::max(nx, 0)), uy = static_cast<std::uint32_t>(std::max(ny, 0));
  std::vector<std::uint32_t> cells;
  cells.reserve(static_cast<std::size_t>(ux) * uy);
  if (ux > 65536 || uy > 65536) {
    for (std::uint32_t c = 0; c < ux * uy; ++c) cells.push_back(c);
    return cells;
  }
  z_order_quadrant(ux, uy, 0, 0, std::bit_ceil(std::max({ux, uy, 1u})), cells);
  return cells;
}

namespace {
inline void test_pair(const Particles& p, std::uint32_t a, std::uint32_t b, double skin,
                      std::vector<PairIndex>& out) {
  const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
  const double reach = p.radius[a] + p.radius[b] + skin;
  if (dx * dx + dy * dy < reach * reach) {
    if (p.id[a] < p.id[b]) out.push_back({a, b});
    else out.push_back({b, a});
  }
}
}  // namespace

namespace {
// The candidates of disc a among the discs sorted[u0, u1) of the cell list, stored from out[n] on
// (room for u1 - u0 of them); returns the new count. The same tests as test_pair, in the same
// order, but every test stores its pair and only a hit advances the count: no branch per test
// (a hit is unpredictable, and so is which disc has the lower id).
inline std::size_t test_range(const Particles& p, const std::uint32_t* sorted, std::uint32_t a,
                              std::uint32_t u0, std::uint32_t u1, double skin, PairIndex* out,
                              std::size_t n) {
  const double xa = p.x[a], ya = p.y[a], ra = p.radius[a];
  const std::uint32_t ida = p.id[a];
  for (std::uint32_t u = u0; u < u1; ++u) {
    const std::uint32_t b = sorted[u];
    const double dx = p.x[b] - xa, dy = p.y[b] - ya;
    const double reach = ra + p.radius[b] + skin;
    const bool hit = dx * dx + dy * dy < reach * reach;
    // lower id first, by a mask (g++ makes a jump of the ?: here)
    const std::uint32_t swap = (a ^ b) & (0u - static_cast<std::uint32_t>(p.id[b] < ida));
    out[n] = PairIndex{a ^ swap, b ^ swap};
    n += hit ? 1 : 0;
  }
  return n;
}
}  // namespace

std::vector<PairIndex> candidate_pairs(const Particles& p, const CellList& cl, double skin, int threads) {
  std::vector<std::vector<PairIndex>> parts;
  std::vector<PairIndex> all;
  candidate_pairs(p, cl, skin, threads, parts, all);
  return all;
}

void candidate_pairs(const Particles& p, const CellList& cl, double skin, int threads,
                     std::vector<std::vector<PairIndex>>& parts, std::vector<PairIndex>& all) {
  const int ncell = cl.nx * cl.ny;
  if (!cl.scan.empty() && cl.scan.size() != static_cast<std::size_t>(ncell))
    throw std::logic_error("cell list: the scan order does not list every cell");
  const int nthreads = static_cast<std::ptrdiff_t>(p.size()) > parallel_threshold
                           ? (threads > 0 ? threads : omp_get_max_threads())
                           : 1;
  parts.resize(static_cast<std::size_t>(nthreads));
#pragma omp parallel num_threads(nthreads)
  {
    auto& out = parts[static_cast<std::size_t>(omp_get_thread_num())];
    fit(out, static_cast<std::size_t>(3 * p.size() / static_cast<std::size_t>(nthreads) + 16));
    std::size_t n = 0;
    const std::uint32_t* sorted = cl.sorted.data();
    // static schedule: thread t gets a contiguous block of cells, so the concatenation below is
    // the serial order for any thread count.
#pragma omp for schedule(static)
    for (int q = 0; q < ncell; ++q) {
      const int c = cl.scan.empty() ? q : static_cast<int>(cl.scan[static_cast<std::size_t>(q)]);
      const int cx = c % cl.nx, cy = c / cl.nx;
      const std::uint32_t b0 = cl.cell_start[static_cast<std::size_t>(c)];
      const std::uint32_t b1 = cl.cell_start[static_cast<std::size_t>(c) + 1];
      if (b0 == b1) continue;
      // half stencil: the cell itself (the discs after each), east, and the three cells of the
      // row above
      std::uint32_t from[4], to[4];
      std::uint32_t reach = 0;  // discs in the four neighbour cells
      static constexpr int off[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
      for (int o = 0; o < 4; ++o) {
        const int ex = cx + off[o][0], ey = cy + off[o][1];
        from[o] = to[o] = 0;
        if (ex < 0 || ex >= cl.nx || ey >= cl.ny) continue;
        const auto e = static_cast<std::size_t>(ey * cl.nx + ex);
        from[o] = cl.cell_start[e];
        to[o] = cl.cell_start[e + 1];
        reach += to[o] - from[o];
      }
      for (std::uint32_t s = b0; s < b1; ++s) {
        const std::size_t room = n + (b1 - s - 1) + reach;
        if (room > out.size()) out.resize(std::max(room, 2 * out.size()));
        const std::uint32_t a = sorted[s];
        n = test_range(p, sorted, a, s + 1, b1, skin, out.data(), n);
        for (int o = 0; o < 4; ++o) n = test_range(p, sorted, a, from[o], to[o], skin, out.data(), n);
      }
    }
    out.resize(n);
  }
  // this call's lists only: parts keeps the lists of more threads than it used, for a later call
  const std::span<const std::vector<PairIndex>> used(parts.data(), static_cast<std::size_t>(nthreads));
  std::size_t total = 0;
  for (const auto& v : used) total += v.size();
  fit(all, total);
  auto to = all.begin();
  for (const auto& v : used) to = std::copy(v.begin(), v.end(), to);
}

std::vector<PairIndex> candidate_pairs_brute_force(const Particles& p, double skin) {
  std::vector<PairIndex> out;
  for (std::uint32_t a = 0; a < p.size(); ++a)
    for (std::uint32_t b = a + 1; b < p.size(); ++b) test_pair(p, a, b, skin, out);
  return out;
}

}  // namespace mdem
