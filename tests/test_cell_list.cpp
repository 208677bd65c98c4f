// Tests of the sorted cell list (kernels/include/mdem/cell_list.hpp): the candidate pairs it
// yields against an O(N^2) search, on random polydisperse packings (radius ratios up to 1:10,
// several skins and cell sizes), their invariance under a reordering of the particle arrays, and
// their order under 1 and 2 threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "mdem/cell_list.hpp"
#include "mdem/particles.hpp"

namespace mdem {
namespace {

using IdPair = std::pair<std::uint32_t, std::uint32_t>;

struct Packing {
  double width, height;  // m
  double r_min, r_max;   // m
  int n;
  unsigned seed;
};

// Random centres (overlaps allowed) and radii uniform in [r_min, r_max].
Particles random_packing(const Packing& pk) {
  std::mt19937_64 rng(pk.seed);
  std::uniform_real_distribution<double> ux(0.0, pk.width), uy(0.0, pk.height),
      ur(pk.r_min, pk.r_max);
  Particles p;
  for (int k = 0; k < pk.n; ++k) {
    const double x = ux(rng), y = uy(rng);
    p.add(x, y, ur(rng), 2600.0);
  }
  return p;
}

// Pairs as id pairs (lower id first); checks orientation and uniqueness on the way.
std::set<IdPair> as_id_set(const Particles& p, const std::vector<PairIndex>& pairs) {
  std::set<IdPair> s;
  for (const PairIndex& pr : pairs) {
    EXPECT_LT(p.id[pr.i], p.id[pr.j]) << "pairs are oriented by id";
    const bool fresh = s.insert({p.id[pr.i], p.id[pr.j]}).second;
    EXPECT_TRUE(fresh) << "pair listed twice: " << p.id[pr.i] << " " << p.id[pr.j];
  }
  return s;
}

// An independent O(N^2) search written with hypot and the candidate rule
// |x_j - x_i| < r_i + r_j + skin, by id.
std::set<IdPair> my_brute_force(const Particles& p, double skin) {
  std::set<IdPair> s;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b)
      if (std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]) < p.radius[a] + p.radius[b] + skin)
        s.insert({std::min(p.id[a], p.id[b]), std::max(p.id[a], p.id[b])});
  return s;
}

double max_radius(const Particles& p) { return *std::max_element(p.radius.begin(), p.radius.end()); }

std::vector<std::uint32_t> random_order(std::size_t n, unsigned seed) {
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

const std::vector<Packing> packings = {
    // Table 1 radii 4..6 mm, dense-ish random (about 1 disc per 1.3 cm^2)
    {0.5, 0.5, 4e-3, 6e-3, 2000, 1},
    {0.5, 0.5, 4e-3, 6e-3, 2000, 2},
    // monodisperse
    {0.3, 0.6, 5e-3, 5e-3, 2000, 3},
    // radius ratio 1:10: the few big discs set the cell size, many small ones share a cell
    {0.6, 0.4, 1e-3, 1e-2, 2000, 4},
    {0.6, 0.4, 1e-3, 1e-2, 2500, 5},
    // a thin strip: one row of cells
    {2.0, 0.01, 2e-3, 5e-3, 1500, 6},
    // heavily overlapping: many pairs per disc
    {0.1, 0.1, 4e-3, 6e-3, 800, 7},
};
const std::vector<double> skins = {0.0, 1e-4, 1e-3, 5e-3};

TEST(CellList, BuildSortsEveryDiscIntoItsCell) {
  const Particles p = random_packing(packings[3]);
  CellList cl;
  cl.build(p, 2.0 * max_radius(p) + 1e-3);
  ASSERT_EQ(cl.cell_start.size(), static_cast<std::size_t>(cl.nx * cl.ny) + 1);
  EXPECT_EQ(cl.cell_start.front(), 0u);
  EXPECT_EQ(cl.cell_start.back(), p.size());
  EXPECT_TRUE(std::is_sorted(cl.cell_start.begin(), cl.cell_start.end()));
  std::vector<std::uint32_t> seen(cl.sorted.begin(), cl.sorted.end());
  std::sort(seen.begin(), seen.end());
  for (std::size_t k = 0; k < seen.size(); ++k) ASSERT_EQ(seen[k], k) << "sorted is a permutation";
  for (int c = 0; c < cl.nx * cl.ny; ++c)
    for (std::uint32_t s = cl.cell_start[c]; s < cl.cell_start[c + 1]; ++s) {
      const std::uint32_t k = cl.sorted[s];
      // the cell really contains the centre: x0 + cx cell <= x < x0 + (cx + 1) cell
      const int cx = c % cl.nx, cy = c / cl.nx;
      EXPECT_GE(p.x[k], cl.x0 + cx * cl.cell - 1e-12);
      EXPECT_LE(p.x[k], cl.x0 + (cx + 1) * cl.cell + 1e-12);
      EXPECT_GE(p.y[k], cl.y0 + cy * cl.cell - 1e-12);
      EXPECT_LE(p.y[k], cl.y0 + (cy + 1) * cl.cell + 1e-12);
    }
  EXPECT_GE(cl.cell, 2.0 * max_radius(p) + 1e-3);
}

TEST(CellList, CandidatePairsEqualBruteForce) {
  std::size_t total = 0;
  for (const Packing& pk : packings) {
    const Particles p = random_packing(pk);
    for (const double skin : skins) {
      const auto brute = as_id_set(p, candidate_pairs_brute_force(p, skin));
      if (skin == 0.0 || skin == 1e-3) {
        EXPECT_EQ(brute, my_brute_force(p, skin)) << "seed " << pk.seed << " skin " << skin;
      }
      // the smallest admissible cell and coarser ones
      for (const double factor : {1.0, 1.7, 3.0}) {
        CellList cl;
        cl.build(p, factor * (2.0 * max_radius(p) + skin));
        const auto cells = as_id_set(p, candidate_pairs(p, cl, skin));
        EXPECT_EQ(cells, brute) << "seed " << pk.seed << " skin " << skin << " cell x" << factor;
        total += cells.size();
      }
    }
  }
  EXPECT_GT(total, 100000u);  // the packings are not trivially sparse
}

TEST(CellList, CandidatePairsIndependentOfArrayOrder) {
  for (const Packing& pk : packings) {
    Particles p = random_packing(pk);
    const double skin = 1e-3, cell = 2.0 * max_radius(p) + skin;
    CellList cl;
    cl.build(p, cell);
    const auto before = as_id_set(p, candidate_pairs(p, cl, skin));
    const Particles original = p;
    p.permute(random_order(p.size(), pk.seed + 100));
    // the permutation moved every field of a disc together and index_of follows
    for (std::size_t k = 0; k < p.size(); ++k) {
      const std::uint32_t id = p.id[k];
      ASSERT_EQ(p.index_of[id], k);
      ASSERT_EQ(p.x[k], original.x[id]);
      ASSERT_EQ(p.y[k], original.y[id]);
      ASSERT_EQ(p.radius[k], original.radius[id]);
      ASSERT_EQ(p.inv_mass[k], original.inv_mass[id]);
    }
    cl.build(p, cell);
    EXPECT_EQ(as_id_set(p, candidate_pairs(p, cl, skin)), before) << "seed " << pk.seed;
    // and once more into cell order, as System does
    p.permute(cl.sorted);
    cl.build(p, cell);
    EXPECT_EQ(as_id_set(p, candidate_pairs(p, cl, skin)), before) << "seed " << pk.seed;
  }
}

TEST(CellList, PairOrderIndependentOfThreadCount) {
  const Particles p = random_packing(packings[0]);
  const double skin = 1e-3;
  CellList cl;
  cl.build(p, 2.0 * max_radius(p) + skin);
  const int previous = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = candidate_pairs(p, cl, skin);
  omp_set_num_threads(2);
  const auto two = candidate_pairs(p, cl, skin);
  omp_set_num_threads(3);  // more threads than cores, uneven blocks
  const auto three = candidate_pairs(p, cl, skin);
  omp_set_num_threads(previous);
  EXPECT_EQ(one, two);  // the same sequence, not only the same set
  EXPECT_EQ(one, three);
  EXPECT_FALSE(one.empty());
}

TEST(CellList, CandidatePairsFollowTheScanOrder) {
  // cells visited in a given order (here a seeded shuffle): the same set of pairs, listed cell
  // by cell in that order (each pair under the cell of one of its two discs)
  const Particles p = random_packing(packings[0]);
  const double skin = 1e-3;
  CellList cl;
  cl.build(p, 2.0 * max_radius(p) + skin);
  const auto row_major = as_id_set(p, candidate_pairs(p, cl, skin));
  std::vector<std::uint32_t> scan(static_cast<std::size_t>(cl.nx) * static_cast<std::size_t>(cl.ny));
  std::iota(scan.begin(), scan.end(), 0u);
  std::shuffle(scan.begin(), scan.end(), std::mt19937_64(3));
  std::vector<std::size_t> rank(scan.size());
  for (std::size_t q = 0; q < scan.size(); ++q) rank[scan[q]] = q;
  cl.scan = scan;
  const auto pairs = candidate_pairs(p, cl, skin);
  EXPECT_EQ(as_id_set(p, pairs), row_major);
  std::size_t at = 0;  // the least rank the pairs so far allow
  for (const PairIndex& pr : pairs) {
    std::size_t ri = rank[static_cast<std::size_t>(cl.cell_y(p.y[pr.i]) * cl.nx + cl.cell_x(p.x[pr.i]))];
    std::size_t rj = rank[static_cast<std::size_t>(cl.cell_y(p.y[pr.j]) * cl.nx + cl.cell_x(p.x[pr.j]))];
    if (ri > rj) std::swap(ri, rj);
    ASSERT_TRUE(ri >= at || rj >= at) << "a pair of an earlier cell after a later one";
    at = ri >= at ? ri : rj;
  }
  cl.scan.pop_back();
  EXPECT_THROW(candidate_pairs(p, cl, skin), std::logic_error);
}

TEST(CellList, EdgeCases) {
  // no disc, one disc, and discs on top of each other (distance 0 is a candidate)
  Particles p;
  CellList cl;
  cl.build(p, 1e-2);
  EXPECT_TRUE(candidate_pairs(p, cl, 1e-3).empty());
  p.add(0.1, 0.2, 5e-3, 2600.0);
  cl.build(p, 1e-2 + 1e-3);
  EXPECT_TRUE(candidate_pairs(p, cl, 1e-3).empty());
  p.add(0.1, 0.2, 5e-3, 2600.0);
  p.add(0.1, 0.2 + 0.0105, 5e-3, 2600.0);  // 0.5 mm gap to disc 1: inside a 1 mm skin
  p.add(0.1, 0.2 - 0.0115, 5e-3, 2600.0);  // 1.5 mm gap: outside
  cl.build(p, 1e-2 + 1e-3);
  const auto s = as_id_set(p, candidate_pairs(p, cl, 1e-3));
  const std::set<IdPair> expected{{0, 1}, {0, 2}, {1, 2}};
  EXPECT_EQ(s, expected);
  EXPECT_EQ(s, as_id_set(p, candidate_pairs_brute_force(p, 1e-3)));
  // non-finite positions are refused, not silently binned
  p.x[3] = std::nan("");
  EXPECT_THROW(cl.build(p, 1e-2), std::runtime_error);
  p.x[3] = 0.1;
  p.y[2] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(cl.build(p, 1e-2), std::runtime_error);
}

// The Z curve against its definition: every cell once, ordered by the interleaved bits of its
// (x, y), x in the lowest bit, computed here bit by bit; on square, tall, flat and odd grids.
TEST(CellList, ZOrderCellsFollowTheInterleavedBits) {
  const auto interleaved = [](std::uint32_t x, std::uint32_t y) {
    std::uint64_t code = 0;
    for (int b = 0; b < 16; ++b) code |= (std::uint64_t{(x >> b) & 1u} << (2 * b)) | (std::uint64_t{(y >> b) & 1u} << (2 * b + 1));
    return code;
  };
  for (const auto& grid : std::vector<std::pair<int, int>>{{1, 1}, {1, 7}, {7, 1}, {2, 2}, {5, 9}, {64, 64}, {33, 130}, {200, 3}}) {
    const int nx = grid.first, ny = grid.second;
    const std::vector<std::uint32_t> cells = z_order_cells(nx, ny);
    ASSERT_EQ(cells.size(), static_cast<std::size_t>(nx * ny)) << nx << " x " << ny;
    std::vector<std::uint32_t> expected(cells.size());
    std::iota(expected.begin(), expected.end(), 0u);
    std::sort(expected.begin(), expected.end(), [&](std::uint32_t a, std::uint32_t b) {
      return interleaved(a % nx, a / nx) < interleaved(b % nx, b / nx);
    });
    EXPECT_EQ(cells, expected) << nx << " x " << ny;
  }
  EXPECT_TRUE(z_order_cells(0, 5).empty());
  // beyond 65536 cells a side the curve is row-major
  const std::vector<std::uint32_t> row = z_order_cells(70000, 1);
  ASSERT_EQ(row.size(), 70000u);
  EXPECT_EQ(row[69999], 69999u);
  EXPECT_TRUE(std::is_sorted(row.begin(), row.end()));
}

}  // namespace
}  // namespace mdem
