// Sorted cell list: a counting sort of the discs into square cells, and the candidate pairs it
// yields (centres closer than r_i + r_j + skin).
#pragma once

#include <cstdint>
#include <vector>

#include "mdem/particles.hpp"

namespace mdem {

struct CellList {
  double x0 = 0, y0 = 0;  // m, lower-left corner of cell (0, 0)
  double cell = 0;        // m, cell edge
  int nx = 0, ny = 0;     // cells along x and y
  std::vector<std::uint32_t> cell_start;  // size nx*ny + 1: first entry of each cell in `sorted`
  std::vector<std::uint32_t> sorted;      // particle indices, cell by cell (row-major cells)
  /// The order in which candidate_pairs() visits the cells (row-major cell ids); empty: row-major.
  /// System sets it to the order its disc arrays are sorted in (a Z curve), so that the pairs come
  /// out in the arrays' order: the contacts of a disc lie near its own place in memory.
  std::vector<std::uint32_t> scan;

  /// Sorts the discs into cells of edge >= min_cell over their bounding box.
  void build(const Particles& p, double min_cell);
  [[nodiscard]] int cell_x(double x) const;
  [[nodiscard]] int cell_y(double y) const;
};

/// The cells of an nx by ny grid (row-major ids) along a Z-order (Morton) curve: ordered by the
/// interleaved bits of (x, y), x in the lowest bit; row-major when a side exceeds 65536 cells.
/// Walks the curve's quadtree, skipping the quadrants outside the grid (no sort).
std::vector<std::uint32_t> z_order_cells(int nx, int ny);

/// A candidate pair: array indices i, j with id[i] < id[j].
struct PairIndex {
  std::uint32_t i, j;
  friend bool operator==(const PairIndex&, const PairIndex&) = default;
};

/// All pairs whose centres are closer than r_i + r_j + skin, ordered by the cell of the first disc
/// in the order of cells.scan (deterministic, whatever the number of threads). The cells must be at
/// least 2 r_max + skin.
/// threads: 0 for omp_get_max_threads().
std::vector<PairIndex> candidate_pairs(const Particles& p, const CellList& cells, double skin, int threads = 0);

/// The same into `out`, with each thread's list in `parts`: buffers a caller keeps from one call
/// to the next, so that a rebuild writes over the pages the last one touched (see fit()).
void candidate_pairs(const Particles& p, const CellList& cells, double skin, int threads,
                     std::vector<std::vector<PairIndex>>& parts, std::vector<PairIndex>& out);

/// The same set by an O(N^2) search, for tests.
std::vector<PairIndex> candidate_pairs_brute_force(const Particles& p, double skin);

}  // namespace mdem
