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
  bool has_id = false;                   // a header whose first column is "id"
  std::map<double, int> id_row;          // id -> its row
  std::vector<double> ids;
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
    const std::string layout = has_id ? "id, x, y, r[, vx, vy, omega]" : "x, y, r[, vx, vy, omega]";
    if (!numeric) {
      if (first) {  // a header
        first = false;
        std::string c0 = cells.empty() ? "" : cells[0];
        c0.erase(0, c0.find_first_not_of(" \t"));
        c0.erase(c0.find_last_not_of(" \t") + 1);
        has_id = c0 == "id";
        continue;
      }
      throw InputError(where + "not a row of numbers (expected " + layout + ")");
    }
    first = false;
    if (has_id) {
      if (!(v[0] >= 0 && v[0] < 4294967296.0 && v[0] == std::floor(v[0])))
        throw InputError(where + "the id must be an integer in [0, 2^32), got " + cells[0]);
      const auto [it, fresh] = id_row.emplace(v[0], row);
      if (!fresh)
        throw InputError(file.string() + ": rows " + std::to_string(it->second) + " and " +
                         std::to_string(row) + ": duplicate id " + std::to_string(static_cast<long long>(v[0])));
      ids.push_back(v[0]);
      cells.erase(cells.begin());
      v.erase(v.begin());
    }
    if (cells.size() != 3 && cells.size() != 6)
      throw InputError(where + "expected " + std::string(has_id ? "4" : "3") + " (" +
                       (has_id ? "id, x, y, r" : "x, y, r") + ") or " + (has_id ? "7" : "6") + " (" + layout +
                       ") columns, got " + std::to_string(cells.size() + (has_id ? 1 : 0)));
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
  if (has_id) {  // mdem numbers the discs in the order of their ids
    std::vector<std::size_t> order(ids.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
    ParticleFile sorted;
    for (const std::size_t k : order) {
      sorted.x.push_back(pf.x[k]);
      sorted.y.push_back(pf.y[k]);
      sorted.r.push_back(pf.r[k]);
      sorted.vx.push_back(pf.vx[k]);
      sorted.vy.push_back(pf.vy[k]);
      sorted.omega.push_back(pf.omega[k]);
    }
    pf = std::move(sorted);
  }
  return pf;
}

}  // namespace mdem
