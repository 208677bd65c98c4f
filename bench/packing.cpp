#include "packing.hpp"

#include "mdem/biaxial/laws.hpp"
#include "mdem/scene.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <sstream>
#include <unordered_map>

#ifndef MDEM_SOURCE_DIR
#error "MDEM_SOURCE_DIR must be defined (the bench CMakeLists passes the source tree)"
#endif

namespace mdem::bench {

const double packing_density = Scene{}.specimen.density;

ContactParams table1_law(double alpha) { return mdem::table1_law(alpha); }

SystemParams table1_system(double alpha, Kernel kernel) {
  SystemParams s = scene_system(Scene{}).params;  // dt, skin, reordering: the default scene's
  s.specimen = table1_law(alpha);
  s.boundary = table1_law(alpha);  // no membranes here: every pair is a specimen pair
  s.local_damping = 0.0;
  s.kernel = kernel;
  return s;
}

std::string packing_path() {
  if (const char* env = std::getenv("MDEM_PACKING"); env && *env) return env;
  return std::string(MDEM_SOURCE_DIR) + "/bench/data/packing.data";  // bench/data/README.md
}

namespace {

struct Row {
  double diameter, x, y;
  double vx = 0, vy = 0, wz = 0;
};

// Reads the LAMMPS data file (atom_style sphere): header, "Atoms # sphere" with
// `id type diameter density x y z ix iy iz`, optional "Velocities" with `id vx vy vz wx wy wz`.
bool read_lammps(const std::string& path, Packing& out, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open the packing file '" + path +
            "' (bench/data/packing.data in the source tree, or MDEM_PACKING=path)";
    return false;
  }
  std::size_t natoms = 0;
  std::unordered_map<long, Row> rows;
  std::vector<long> ids;
  std::string line;
  enum { header, atoms, velocities, other } section = header;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    std::istringstream ls(line);
    if (section == header) {
      if (line.find("atoms") != std::string::npos && line.find("types") == std::string::npos) {
        ls >> natoms;
        continue;
      }
      if (line.find("xlo xhi") != std::string::npos) { ls >> out.xlo >> out.xhi; continue; }
      if (line.find("ylo yhi") != std::string::npos) { ls >> out.ylo >> out.yhi; continue; }
    }
    if (std::isalpha(static_cast<unsigned char>(line[first]))) {  // a section keyword
      if (line.compare(first, 5, "Atoms") == 0) {
        if (line.find("sphere") == std::string::npos) {
          error = path + ": expected 'Atoms # sphere', found '" + line + "'";
          return false;
        }
        section = atoms;
      } else if (line.compare(first, 10, "Velocities") == 0) {
        section = velocities;
      } else if (section != header) {
        section = other;
      }
      continue;
    }
    if (section == atoms) {
      long id = 0;
      int type = 0;
      double dia = 0, dens = 0, x = 0, y = 0;
      if (!(ls >> id >> type >> dia >> dens >> x >> y)) {
        error = path + ": bad Atoms line '" + line + "'";
        return false;
      }
      rows[id] = Row{dia, x, y};  // the file's density column is LAMMPS's; mdem uses rho = 2600
      ids.push_back(id);
    } else if (section == velocities) {
      long id = 0;
      double vx = 0, vy = 0, vz = 0, wx = 0, wy = 0, wz = 0;
      if (!(ls >> id >> vx >> vy >> vz >> wx >> wy >> wz)) {
        error = path + ": bad Velocities line '" + line + "'";
        return false;
      }
      if (auto it = rows.find(id); it != rows.end()) {
        it->second.vx = vx;
        it->second.vy = vy;
        it->second.wz = wz;
      }
    }
  }
  if (ids.empty() || ids.size() != natoms) {
    error = path + ": read " + std::to_string(ids.size()) + " atoms, header says " +
            std::to_string(natoms);
    return false;
  }
  std::sort(ids.begin(), ids.end());
  Particles& p = out.particles;
  for (const long id : ids) {
    const Row& r = rows[id];
    const std::uint32_t k = p.add(r.x, r.y, 0.5 * r.diameter, packing_density);
    p.vx[k] = r.vx;
    p.vy[k] = r.vy;
    p.omega[k] = r.wz;
  }
  out.path = path;
  return true;
}

}  // namespace

const Packing* packing(std::string& error) {
  static Packing pk;
  static std::string err;
  static const bool ok = read_lammps(packing_path(), pk, err);
  if (!ok) {
    error = err;
    return nullptr;
  }
  return &pk;
}

namespace {

// Appends disc k of `from`, shifted by (dx, dy), at its velocity; the id is the next one.
void copy_disc(const Particles& from, std::uint32_t k, double dx, double dy, Particles& to) {
  const std::uint32_t n = to.add(from.x[k] + dx, from.y[k] + dy, from.radius[k], packing_density);
  to.vx[n] = from.vx[k];
  to.vy[n] = from.vy[k];
  to.omega[n] = from.omega[k];
}

}  // namespace

Packing tiled_packing(const Packing& pk, int k) {
  const double lx = pk.xhi - pk.xlo, ly = pk.yhi - pk.ylo;  // m
  Packing out;
  out.path = pk.path + " (" + std::to_string(k) + "x" + std::to_string(k) + " tiles)";
  out.xlo = pk.xlo;
  out.xhi = pk.xlo + k * lx;
  out.ylo = pk.ylo;
  out.yhi = pk.ylo + k * ly;
  const Particles& p = pk.particles;
  for (int b = 0; b < k; ++b)
    for (int a = 0; a < k; ++a)
      for (std::uint32_t i = 0; i < p.size(); ++i) copy_disc(p, i, a * lx, b * ly, out.particles);
  return out;
}

Packing cropped_packing(const Packing& pk, double area_fraction) {
  const double s = std::sqrt(area_fraction);
  const double cx = 0.5 * (pk.xlo + pk.xhi), cy = 0.5 * (pk.ylo + pk.yhi);         // m
  const double hx = 0.5 * s * (pk.xhi - pk.xlo), hy = 0.5 * s * (pk.yhi - pk.ylo);  // m
  Packing out;
  out.path = pk.path + " (centred crop, " + std::to_string(area_fraction) + " of the area)";
  out.xlo = cx - hx;
  out.xhi = cx + hx;
  out.ylo = cy - hy;
  out.yhi = cy + hy;
  const Particles& p = pk.particles;
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    if (std::abs(p.x[i] - cx) < hx && std::abs(p.y[i] - cy) < hy)
      copy_disc(p, i, 0.0, 0.0, out.particles);
  }
  return out;
}

const Prepared* prepared(std::string& error) {
  static Prepared prep;
  static std::string err;
  static const bool ok = [&] {
    const Packing* pk = packing(err);
    if (!pk) return false;
    const SystemParams sp = table1_system(0.0, Kernel::reference);
    prep.particles = pk->particles;
    Particles& p = prep.particles;
    const double r_max = *std::max_element(p.radius.begin(), p.radius.end());
    prep.cell_size = 2.0 * r_max + sp.skin;
    // as System::rebuild: cells, reorder into cell order, candidate pairs, contact list
    prep.cells.build(p, prep.cell_size);
    p.permute(prep.cells.sorted);
    std::iota(prep.cells.sorted.begin(), prep.cells.sorted.end(), 0u);
    prep.pairs = candidate_pairs(p, prep.cells, sp.skin);
    prep.contacts.rebuild(p, prep.pairs);
    pair_forces(sp.specimen, variant_for(sp.specimen), p, prep.contacts, 0, prep.contacts.size(),
                sp.dt, Kernel::reference);
    prep.touching = prep.contacts.touching_count(0, prep.contacts.size());
    double sum = 0;
    for (std::size_t c = 0; c < prep.contacts.size(); ++c) {
      if (!(prep.contacts.state[c] & ContactState::touching)) continue;
      const std::uint32_t a = prep.contacts.i[c], b = prep.contacts.j[c];
      const double d = p.radius[a] + p.radius[b] - std::hypot(p.x[b] - p.x[a], p.y[b] - p.y[a]);
      sum += d;
      prep.max_overlap = std::max(prep.max_overlap, d);
    }
    prep.mean_overlap = prep.touching ? sum / static_cast<double>(prep.touching) : 0.0;
    return true;
  }();
  if (!ok) {
    error = err;
    return nullptr;
  }
  return &prep;
}

void Frame::put_back(Particles& p, std::size_t f, std::uint32_t k) const {
  p.x[k] = x[f];
  p.y[k] = y[f];
  p.vx[k] = 0.0;
  p.vy[k] = 0.0;
  p.omega[k] = 0.0;
}

void Frame::restore(Particles& p) const {
  for (std::size_t f = 0; f < ids.size(); ++f) put_back(p, f, p.index_of[ids[f]]);
}

void Frame::restore(System& sys) const {
  const int nt = !sys.threaded() ? 1 : sys.params.adapt_threads ? sys.governor().threads() : omp_get_max_threads();
  const System::Layout layout = sys.layout();
  const auto parts = static_cast<int>(System::layout_parts);
  if (nt < 2 || layout.part_begin.empty() || parts % nt != 0) {
    restore(sys.particles);
    return;
  }
  Particles& p = sys.particles;
  const int per = parts / nt;
  // the thread that moves disc k: its part's, and thread 0 for the held discs after the parts
  const auto owner = [&](std::size_t k) {
    if (k >= layout.free_discs) return 0;
    int t = nt - 1;
    while (t > 0 && k < layout.part_begin[static_cast<std::size_t>(t * per)]) --t;
    return t;
  };
#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    for (std::size_t f = 0; f < ids.size(); ++f) {
      const std::uint32_t k = p.index_of[ids[f]];
      if (owner(k) == t) put_back(p, f, k);
    }
  }
}

Frame edge_frame(const Packing& pk, double skin) {
  const Particles& p = pk.particles;
  const double r_max = *std::max_element(p.radius.begin(), p.radius.end());
  const double band = 2.0 * r_max + skin;  // m
  Frame f;
  for (std::uint32_t k = 0; k < p.size(); ++k) {
    const bool edge = p.x[k] - pk.xlo < band || pk.xhi - p.x[k] < band || p.y[k] - pk.ylo < band ||
                      pk.yhi - p.y[k] < band;
    if (!edge) continue;
    f.ids.push_back(p.id[k]);
    f.x.push_back(p.x[k]);
    f.y.push_back(p.y[k]);
  }
  return f;
}

}  // namespace mdem::bench
