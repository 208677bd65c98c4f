#include "particle_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "biaxial_run.hpp"

namespace mdem {

namespace {
bool parse_number(const std::string& s, double& v) {
  std::size_t used = 0;
  try {
    v = std::stod(s, &used);
  } catch (...) {
    return false;
  }
  while (used < s.size() && std::isspace(static_cast<unsigned char>(s[used]))) ++used;
  return used == s.size();
}
}  // namespace

ParticleFile read_particle_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError("specimen.file: cannot read " + file.string());
  ParticleFile pf;
  std::vector<int> rows;
  std::string line;
  int row = 0;
  bool first = true;
  int columns = 0;
  while (std::getline(in, line)) {
    ++row;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line[b] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    std::vector<double> v(cells.size());
    bool numeric = !cells.empty();
    for (std::size_t k = 0; k < cells.size() && numeric; ++k) numeric = parse_number(cells[k], v[k]);
    const std::string where = file.string() + ":" + std::to_string(row) + ": ";
    if (!numeric) {
      if (first) {  // a header
        first = false;
        continue;
      }
      throw InputError(where + "not a row of numbers (expected x, y, r[, vx, vy, omega])");
    }
    first = false;
    if (cells.size() != 3 && cells.size() != 6)
      throw InputError(where + "expected 3 (x, y, r) or 6 (x, y, r, vx, vy, omega) columns, got " +
                       std::to_string(cells.size()));
    if (columns == 0) columns = static_cast<int>(cells.size());
    if (static_cast<int>(cells.size()) != columns)
      throw InputError(where + "this row has " + std::to_string(cells.size()) + " columns, the first had " +
                       std::to_string(columns));
    for (double x : v)
      if (!std::isfinite(x)) throw InputError(where + "a value is not finite");
    if (!(v[2] > 0)) throw InputError(where + "radius must be > 0");
    pf.x.push_back(v[0]);
    pf.y.push_back(v[1]);
    pf.r.push_back(v[2]);
    pf.vx.push_back(columns == 6 ? v[3] : 0.0);
    pf.vy.push_back(columns == 6 ? v[4] : 0.0);
    pf.omega.push_back(columns == 6 ? v[5] : 0.0);
    rows.push_back(row);
  }
  if (pf.x.empty()) throw InputError("specimen.file: " + file.string() + " holds no discs");

  // coincident or deeply overlapping discs, with a grid of cells 2 r_max wide
  const double rmax = *std::max_element(pf.r.begin(), pf.r.end());
  const double cell = 2.0 * rmax;
  std::map<std::pair<long long, long long>, std::vector<std::size_t>> grid;
  for (std::size_t k = 0; k < pf.x.size(); ++k)
    grid[{static_cast<long long>(std::floor(pf.x[k] / cell)), static_cast<long long>(std::floor(pf.y[k] / cell))}]
        .push_back(k);
  for (std::size_t k = 0; k < pf.x.size(); ++k) {
    const auto cx = static_cast<long long>(std::floor(pf.x[k] / cell));
    const auto cy = static_cast<long long>(std::floor(pf.y[k] / cell));
    for (long long gx = cx - 1; gx <= cx + 1; ++gx)
      for (long long gy = cy - 1; gy <= cy + 1; ++gy) {
        const auto it = grid.find({gx, gy});
        if (it == grid.end()) continue;
        for (const std::size_t q : it->second) {
          if (q <= k) continue;
          const double d = std::hypot(pf.x[q] - pf.x[k], pf.y[q] - pf.y[k]);
          const double overlap = pf.r[k] + pf.r[q] - d;
          const std::string pair = file.string() + ": rows " + std::to_string(rows[k]) + " and " +
                                   std::to_string(rows[q]) + ": ";
          if (d == 0.0) throw InputError(pair + "coincident centres");
          if (overlap > 0.5 * std::min(pf.r[k], pf.r[q]))
            throw InputError(pair + "the discs overlap by " + std::to_string(overlap) +
                             " m, more than half the smaller radius");
        }
      }
  }
  return pf;
}

}  // namespace mdem
