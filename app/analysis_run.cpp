#include "analysis_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "mdem/viz/binary_io.hpp"
#include "mdem/format.hpp"
#include "mdem/viz/atomic_file.hpp"
#include "mdem/viz/csv.hpp"
#include "mdem/viz/particles_vtu.hpp"

namespace mdem {

namespace fs = std::filesystem;
using analysis::Frame;

namespace {

constexpr binary::Kind frame_kind{"MDEMFRAM", "frame file"};
constexpr std::uint32_t frame_version = 1;
constexpr double deg = 180.0 / std::numbers::pi;

constexpr const char* fields_marker = "\n## analysis fields";

}  // namespace

std::string frame_file_name(int snapshot) { return format("stages/frame_%04d.bin", snapshot); }

void save_frame(const fs::path& file, const Frame& f) {
  binary::Writer w;
  w.pod(f.stage);
  for (double v : {f.cycle, f.time, f.eps11, f.epsv, f.ratio, f.sigma11, f.sigma22}) w.pod(v);
  for (double v : f.box) w.pod(v);
  for (const auto* v : {&f.x, &f.y, &f.r, &f.vx, &f.vy, &f.omega, &f.theta, &f.sxx, &f.sxy, &f.syx, &f.syy, &f.mx, &f.my})
    w.vec(*v);
  w.vec(f.group);
  w.vec(f.tracer);
  w.vec(f.coordination);
  binary::write_file(file, frame_kind, frame_version, w.data());
}

Frame load_frame(const fs::path& file) {
  const std::string body = binary::read_file(file, frame_kind, frame_version);
  binary::Reader r(body, "frame file " + file.string());
  Frame f;
  f.stage = r.pod<std::int32_t>();
  for (double* v : {&f.cycle, &f.time, &f.eps11, &f.epsv, &f.ratio, &f.sigma11, &f.sigma22}) *v = r.pod<double>();
  for (double& v : f.box) v = r.pod<double>();
  for (auto* v : {&f.x, &f.y, &f.r, &f.vx, &f.vy, &f.omega, &f.theta, &f.sxx, &f.sxy, &f.syx, &f.syy, &f.mx, &f.my})
    r.vec(*v);
  r.vec(f.group);
  r.vec(f.tracer);
  r.vec(f.coordination);
  const std::size_t n = f.x.size();
  for (auto sz : {f.y.size(), f.r.size(), f.vx.size(), f.vy.size(), f.omega.size(), f.theta.size(), f.sxx.size(),
                  f.sxy.size(), f.syx.size(), f.syy.size(), f.mx.size(), f.my.size(), f.group.size(),
                  f.tracer.size(), f.coordination.size()})
    if (sz != n) r.fail("inconsistent arrays");
  r.end();
  return f;
}

namespace {

// bands.csv's columns (FIELDS.md lists them too)
const std::vector<viz::CsvColumn> band_columns = {
    {"snapshot", "snapshot number (particles_NNNN.vtu) [-]"},
    {"stage", "index into output.stages; -1 for an extra snapshot [-]"},
    {"cycle", "compression cycles done [-]"},
    {"eps11", "global axial strain [-], compression positive"},
    {"band", "observation band 1..n across the main shear band (n/2 | n/2+1 on its centre line) [-]"},
    {"discs", "inner discs of the band (membership fixed at the final stage) [-]"},
    {"volume", "sum of their radical cell areas x 1 m [m^3]"},
    {"s11b", "band stress sigma_1'1' (plane normal x1' = band normal, force along x1') [Pa]"},
    {"s12b", "band stress sigma_1'2' (plane normal x1', force along x2' = band direction) [Pa]"},
    {"s21b", "band stress sigma_2'1' [Pa]"},
    {"s22b", "band stress sigma_2'2' [Pa]"},
    {"asym", "s12b - s21b, the non-symmetry of the band stress [Pa]"},
    {"sxx", "band stress in global axes, sigma_xx (the paper's sigma_22) [Pa]"},
    {"sxy", "sigma_xy: plane normal x, force along y [Pa]"},
    {"syx", "sigma_yx: plane normal y, force along x [Pa]"},
    {"syy", "sigma_yy (the paper's sigma_11) [Pa]"},
    {"sigma_1", "major principal stress of the symmetric part [Pa], compression positive"},
    {"sigma_2", "minor principal stress of the symmetric part [Pa]"},
    {"major_from_vertical", "direction of sigma_1 from the vertical, counter-clockwise [deg]"},
    {"m13b", "couple stress m_1'3 (on planes parallel to the band) [N/m]"},
    {"m23b", "couple stress m_2'3 (on planes normal to the band) [N/m]"},
    {"m13_norm", "m_1'3 / (sigma_1'1' + sigma_2'2') d50 [-]"},
    {"mean_rotation", "mean cumulative rotation of the band's discs [deg], counter-clockwise positive"},
    {"mean_rotation_increment", "mean rotation since the previous stage [deg]"},
    {"mean_dev", "mean local volumetric strain increment since the previous stage [-], compression positive"},
};

/// The frames of a run folder, in snapshot order; the indices of the stage frames (at least two).
std::vector<Frame> load_frames(const fs::path& dir, std::vector<std::size_t>& stages) {
  std::vector<Frame> frames;
  for (int k = 0;; ++k) {
    const fs::path file = dir / frame_file_name(k);
    if (!fs::exists(file)) break;
    frames.push_back(load_frame(file));
  }
  for (std::size_t k = 0; k < frames.size(); ++k)
    if (frames[k].stage >= 0) stages.push_back(k);
  if (stages.size() < 2)
    throw std::runtime_error("analysis of " + dir.string() + ": needs the frames of at least two stages in " +
                             (dir / "stages").string() + ", found " + std::to_string(stages.size()));
  for (const Frame& f : frames)
    if (f.size() != frames[0].size())
      throw std::runtime_error("analysis of " + dir.string() + ": frames with different numbers of discs");
  return frames;
}

/// The rows of snapshot k in bands.csv.
void write_band_rows(viz::CsvWriter& csv, std::size_t k, const Frame& f, const analysis::SnapshotFields& sf) {
  for (const analysis::BandStress& s : sf.bands) {
    const auto b = static_cast<std::size_t>(s.band - 1);
    csv.write_row({static_cast<std::int64_t>(k), static_cast<std::int64_t>(f.stage), f.cycle, f.eps11,
                   static_cast<std::int64_t>(s.band), static_cast<std::int64_t>(s.discs), s.volume,
                   s.sigma_band(0, 0), s.sigma_band(0, 1), s.sigma_band(1, 0), s.sigma_band(1, 1),
                   s.sigma_band(0, 1) - s.sigma_band(1, 0), s.sigma(0, 0), s.sigma(0, 1), s.sigma(1, 0),
                   s.sigma(1, 1), s.sigma_1, s.sigma_2, s.major_from_vertical, s.couple_band(0),
                   s.couple_band(1), s.couple_norm, s.mean_rotation * deg, sf.mean_rotation_increment_deg[b],
                   sf.mean_volumetric_increment[b]});
  }
}

/// The analysis fields of snapshot k as VTU point data.
viz::FieldSet analysis_fields(const analysis::SnapshotFields& sf, const analysis::RunBands& rb, const Frame& f,
                              std::size_t k) {
  const analysis::StrainField& inc = sf.increment;
  const analysis::StrainField& cum = sf.cumulative;
  viz::FieldSet extra(f.size());
  extra.add_scalar("rotation_deg", sf.rotation_deg, "cumulative rotation since the reference assembly [deg], CCW positive");
  extra.add_scalar("rotation_increment", sf.rotation_increment, "rotation since the previous stage [rad], CCW positive");
  extra.add_scalar("rotation_increment_deg", sf.rotation_increment_deg,
                   "rotation since the previous stage [deg], CCW positive");
  extra.add_scalar("volumetric_strain_increment", inc.ev,
                   "local volumetric strain since the previous stage, -(E_xx + E_yy) [-], COMPRESSION POSITIVE; "
                   "nan where undefined (membrane discs, < 3 neighbours)");
  extra.add_tensor2("strain_increment", inc.exx, inc.exy, inc.exy, inc.eyy,
                    "Lagrange strain increment E = (F^T F - I)/2 since the previous stage [-], tension positive "
                    "(least squares over the centres within strain_radius)");
  extra.add_scalar("shear_strain_increment", inc.gamma, "2 sqrt(((E_xx - E_yy)/2)^2 + E_xy^2) since the previous stage [-]");
  extra.add_scalar("volumetric_strain", cum.ev, "local volumetric strain since the first stage [-], compression positive");
  extra.add_scalar("shear_strain", cum.gamma, "local max shear strain since the first stage [-] (the band search field)");
  const std::vector<std::int32_t> nbrs(cum.neighbours.begin(), cum.neighbours.end());
  const std::vector<std::int32_t> coord(f.coordination.begin(), f.coordination.end());
  extra.add_int("strain_neighbours", nbrs, "centres in the local-strain circle at the first stage [-]", viz::IntWidth::i32);
  extra.add_scalar("cell_area", rb.areas[k], "radical (Laguerre) cell area [m^2] (voro++)");
  extra.add_tensor2("disc_stress", sf.sxx, sf.sxy, sf.syx, sf.syy,
                    "the disc's stress sum over its cell area, sigma(a, b), a = plane normal [Pa], compression positive");
  extra.add_int("coordination", coord, "touching contacts (discs, walls, membranes) [-]", viz::IntWidth::i32);
  extra.add_int("band", sf.band, "observation band 1..n (0: outside; membership fixed at the final stage) [-]");
  extra.add_scalar("distance_from_band", rb.distance,
                   "signed distance from the band centre line at the final stage, along x1' [d50]");
  extra.add_tensor2("band_stress", sf.band_sxx, sf.band_sxy, sf.band_syx, sf.band_syy,
                    "the disc's band stress, global axes, a = plane normal [Pa]");
  extra.add_vector2("band_couple_stress", sf.band_mx, sf.band_my, "the disc's band couple stress m_a3, global axes [N/m]");
  return extra;
}

/// The field data of snapshot k's VTU.
viz::FieldSet snapshot_data(const Frame& f, const Frame& prev, const analysis::RunBands& rb) {
  viz::FieldSet fd;
  fd.add_scalar("cycle", f.cycle, "compression cycles done [-]");
  fd.add_scalar("time", f.time, "time since the start of compression [s]");
  fd.add_scalar("eps11", f.eps11, "axial strain [-], compression positive");
  fd.add_scalar("epsv", f.epsv, "volumetric strain [-], compression positive");
  fd.add_scalar("stress_ratio", f.ratio, "sigma11/sigma22 [-]");
  fd.add_scalar("sigma11", f.sigma11, "vertical stress from contacts [Pa]");
  fd.add_scalar("sigma22", f.sigma22, "lateral stress from contacts [Pa]");
  fd.add_int("stage", f.stage, "index into output.stages; -1 for an extra snapshot [-]");
  fd.add_scalar("previous_stage_eps11", prev.eps11, "eps11 of the stage the increments start from [-]");
  fd.add_scalar("strain_radius", rb.neighbour_radius, "radius of the local-strain circle [m]");
  fd.add_scalar("d50", rb.d50, "mean diameter of the inner discs [m]");
  return fd;
}

/// FIELDS.md: its analysis section (replacing any earlier one).
void write_fields_doc(const fs::path& dir, const viz::FieldSet& extra, const viz::FieldSet& fd) {
  std::string doc;
  if (std::ifstream in(dir / "FIELDS.md"); in) {
    std::stringstream ss;
    ss << in.rdbuf();
    doc = ss.str();
    if (const auto at = doc.find(fields_marker); at != std::string::npos) doc.resize(at);
  }
  std::string cols_md = "\n## bands.csv\n\n| column | meaning |\n|---|---|\n";
  for (const auto& c : band_columns) cols_md += "| `" + c.name + "` | " + c.doc + " |\n";
  doc += std::string(fields_marker) +
         " (particles_NNNN.vtu, added by the analysis)\n\nIncrements run from the previous stage "
         "(field data `previous_stage_eps11`) to this snapshot; bands and distances are fixed at the "
         "final stage (band.json). Band axes: x1' normal to the band, x2' along it.\n\n" +
         viz::fields_doc_markdown(extra) + "\n### field data\n\n" + viz::fields_doc_markdown(fd) + cols_md;
  viz::write_text_atomic(dir / "FIELDS.md", doc);
}

/// band.json: the main shear band at the final stage.
void write_band_json(const fs::path& dir, const analysis::RunBands& rb, const Frame& last) {
  const analysis::BandLine& L = rb.band;
  std::ostringstream js;
  js.precision(17);
  js << "{\n"
     << "  \"angle_deg\": " << L.angle << ",\n"
     << "  \"inclination_deg\": " << L.inclination << ",\n"
     << "  \"centre_m\": [" << L.cx << ", " << L.cy << "],\n"
     << "  \"x1_normal\": [" << L.nx << ", " << L.ny << "],\n"
     << "  \"x2_along\": [" << L.tx << ", " << L.ty << "],\n"
     << "  \"thickness_m\": " << L.thickness << ",\n"
     << "  \"thickness_d50\": " << L.thickness / rb.d50 << ",\n"
     << "  \"contrast\": " << L.contrast << ",\n"
     << "  \"d50_m\": " << rb.d50 << ",\n"
     << "  \"band_width_m\": " << rb.band_width << ",\n"
     << "  \"band_length_m\": " << rb.band_length << ",\n"
     << "  \"bands\": " << rb.bands << ",\n"
     << "  \"band_discs\": [";
  for (std::size_t b = 0; b < rb.band_discs.size(); ++b) js << (b ? ", " : "") << rb.band_discs[b];
  js << "],\n"
     << "  \"strain_radius_m\": " << rb.neighbour_radius << ",\n"
     << "  \"search_field\": \"local max shear strain from the first to the final stage\",\n"
     << "  \"final_eps11\": " << last.eps11 << "\n}\n";
  viz::write_text_atomic(dir / "band.json", js.str());
}

}  // namespace

AnalysisResult analyse_run(const fs::path& dir, const Scene::Analysis& opt,
                           const std::function<void(const std::string&)>& log) {
  std::vector<std::size_t> stages;
  const std::vector<Frame> frames = load_frames(dir, stages);
  const analysis::RunBands rb = analysis::run_bands(frames, stages, opt);
  const analysis::BandLine& L = rb.band;
  log(format("analysis: d50 = %.5f m", rb.d50) + format(", local-strain circle radius %.5f m", rb.neighbour_radius) +
      " (" + std::to_string(frames.size()) + " snapshots, " + std::to_string(stages.size()) + " stages)");
  log(format("analysis: main shear band at %.1f deg from the horizontal", L.angle) +
      format(" (inclination %.1f deg)", L.inclination) + format(", thickness %.1f d50", L.thickness / rb.d50) +
      format(", contrast %.2f", L.contrast) + format("; observation bands %.1f d50 wide", rb.band_width / rb.d50) +
      (opt.band_length > 0 ? format(", %.1f d50 long", opt.band_length) : std::string(", through the specimen")));

  // per snapshot: bands.csv rows (the file written whole, then renamed) and the VTU with the fields
  const fs::path bands_tmp = viz::temp_path_for(dir / "bands.csv");
  const std::vector<std::string> preamble = {
      " mdem bands.csv: stress and couple stress of the observation bands (Iwashita & Oda eqs. 3, 4), per snapshot.",
      " Band axes: x1' normal to the main shear band, x2' along it (x1' turned by +90 deg), see band.json.",
      " Particle-based sums: every contact split at its contact point between its two discs; SI units."};
  {
    viz::CsvWriter csv(bands_tmp, band_columns, preamble);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const Frame& f = frames[k];
      const analysis::SnapshotFields sf = analysis::snapshot_fields(frames, k, rb);
      write_band_rows(csv, k, f, sf);
      const viz::FieldSet extra = analysis_fields(sf, rb, f, k);
      const viz::FieldSet fd = snapshot_data(f, frames[sf.previous], rb);
      viz::write_particles_vtu(dir / format("particles_%04zu.vtu", k), analysis::frame_particles(f), fd, extra);
      if (k == 0) write_fields_doc(dir, extra, fd);
    }
  }
  fs::rename(bands_tmp, dir / "bands.csv");
  write_band_json(dir, rb, frames[rb.last]);

  AnalysisResult res;
  res.snapshots = frames.size();
  res.stages = stages.size();
  res.d50 = rb.d50;
  res.neighbour_radius = rb.neighbour_radius;
  res.band_width = rb.band_width;
  res.band_length = rb.band_length;
  res.band = rb.band;
  res.band_discs = rb.band_discs;
  return res;
}

}  // namespace mdem
