#include "output.hpp"

#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "biaxial_run.hpp"
#include "mdem/format.hpp"

#include "mdem/viz/atomic_file.hpp"
#include "mdem/viz/csv.hpp"
#include "mdem/viz/fields.hpp"
#include "mdem/viz/particles_vtu.hpp"
#include "mdem/viz/pvd.hpp"

namespace fs = std::filesystem;

namespace mdem {

OutputFolder::OutputFolder(fs::path dir, bool force) : dir_(std::move(dir)) {
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    if (!fs::is_directory(dir_, ec))
      throw InputError("--out " + dir_.string() + " exists and is not a folder");
    if (!fs::is_empty(dir_, ec)) {
      if (!force)
        throw InputError("output folder " + dir_.string() +
                         " exists and is not empty; choose another --out, add --force to replace it, "
                         "or --resume it if it holds an interrupted run");
      for (const auto& e : fs::directory_iterator(dir_)) fs::remove_all(e.path(), ec);
    }
  }
  ec.clear();
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_))
    throw InputError("cannot create the output folder " + dir_.string() + ": " +
                     (ec ? ec.message() : std::string("a part of the path is not a folder")));
  // a folder that cannot be written (a read-only mount) fails here, before the run starts
  const fs::path probe = dir_ / (".mdem-write-test." + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw InputError("cannot write into the output folder " + dir_.string() + ": " + std::strerror(err));
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

OutputFolder OutputFolder::existing(fs::path dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError("--resume " + dir.string() + ": not a folder");
  OutputFolder f;
  f.dir_ = std::move(dir);
  return f;
}

void OutputFolder::write_text(const std::string& name, const std::string& text) const {
  viz::write_text_atomic(path(name), text);
}

struct History::Impl {
  viz::CsvWriter csv;
};

namespace {

viz::CsvWriter open_history(const fs::path& file, bool resume) {
  return viz::CsvWriter(
      file,
      {{"cycle", "cycles done [-]"},
       {"time", "time [s]"},
       {"kinetic_energy", "kinetic energy of every disc, translational + rotational [J/m]"},
       {"rotational_energy", "its rotational part, sum I omega^2 / 2 [J/m]"},
       {"contacts", "touching disc-disc contacts [-]"},
       {"coordination", "2 contacts / discs [-]"},
       {"sliding_fraction", "touching contacts at the Coulomb limit [-]"},
       {"rolling_slip_fraction", "touching contacts at the rolling limit [-]"},
       {"momentum_x", "linear momentum sum m vx [kg m/s per m]"},
       {"momentum_y", "linear momentum sum m vy [kg m/s per m]"},
       {"angular_momentum", "angular momentum about the origin, sum m (x vy - y vx) + I omega [kg m^2/s per m]"}},
      {" mdem history of a scene without boundaries: one row per recording interval. SI units.",
       " Positions at the row's time, velocities half a time step before (the leapfrog's)."},
      resume ? viz::CsvWriter::Mode::resume : viz::CsvWriter::Mode::create);
}

viz::CsvWriter compression_history(const fs::path& file, bool resume) {
  return viz::CsvWriter(
      file,
      {{"cycle", "compression cycles done [-]"},
       {"time", "time since the start of compression [s]"},
       {"eps11", "axial strain, platen displacement / initial height [-], compression positive"},
       {"epsv", "volumetric strain (A0 - A)/A0 [-], compression positive, dilation negative"},
       {"sigma11", "vertical stress of the inner discs from contacts [Pa] (paper's sigma11; y-y)"},
       {"sigma22", "lateral stress of the inner discs from contacts [Pa] (paper's sigma22; x-x)"},
       {"sigma12", "stress on planes normal to x1, force along x2 [Pa] (y-x; not symmetrised)"},
       {"sigma21", "stress on planes normal to x2, force along x1 [Pa] (x-y)"},
       {"stress_ratio", "sigma11/sigma22 [-]"},
       {"platen_stress", "mean platen load / mean specimen width [Pa]"},
       {"boundary_ratio",
        "boundary stress ratio platen_stress / p0 [-]: the axial stress the platens apply to the "
        "specimen over the lateral pressure the membranes apply"},
       {"couple1", "couple stress m_13 of the inner discs [N/m]"},
       {"couple2", "couple stress m_23 of the inner discs [N/m]"},
       {"coordination", "contacts per inner disc, walls and membranes included [-]"},
       {"sliding_fraction", "touching disc-disc contacts at the Coulomb limit [-]"},
       {"rolling_slip_fraction", "touching disc-disc contacts at the rolling limit [-]"},
       {"kinetic_energy", "kinetic energy of the inner discs [J/m]"},
       {"unbalanced_ratio", "mean |net force| / mean |contact force| of the inner discs [-]"},
       {"membrane_load_share", "axial load through the membrane ends / total axial load [-]"},
       {"area", "specimen area inside platens and membranes [m^2]"},
       {"height", "distance between the platens [m]"}},
      {" mdem history of the compression phase: one row per recording interval. SI units.",
       " Axes: the paper's x1 is vertical (y in the files), x2 lateral (x). Compression positive."},
      resume ? viz::CsvWriter::Mode::resume : viz::CsvWriter::Mode::create);
}

}  // namespace

History::History(const fs::path& file, bool resume, Kind kind)
    : impl_(std::make_unique<Impl>(
          Impl{kind == Kind::open ? open_history(file, resume) : compression_history(file, resume)})) {}

History::~History() = default;

std::int64_t History::bytes() const {
  return static_cast<std::int64_t>(fs::file_size(impl_->csv.path()));
}

void History::row(std::initializer_list<double> values) {
  impl_->csv.write_row(std::span<const double>(values.begin(), values.size()));
}

struct Snapshots::Impl {
  const OutputFolder& out;
  bool contacts;
  viz::PvdCollection particles_pvd, contacts_pvd;
  int count = 0;
  double last_time = -std::numeric_limits<double>::infinity();
  bool docs_written = false;
};

Snapshots::Snapshots(const OutputFolder& out, bool contacts)
    : impl_(std::make_unique<Impl>(Impl{out, contacts, viz::PvdCollection(out.path("particles.pvd")),
                                        viz::PvdCollection(out.path("contacts.pvd"))})) {}
Snapshots::~Snapshots() = default;

void Snapshots::write_snapshot(const System& sys, const viz::FieldSet& fd, double pvd_time,
                               const std::string& intro) {
  Impl& s = *impl_;
  std::string name = format("particles_%04d.vtu", s.count);
  viz::write_particles_vtu(s.out.path(name), sys.particles, fd);
  s.particles_pvd.add(pvd_time, name);
  if (s.contacts) {
    name = format("contacts_%04d.vtu", s.count);
    viz::write_contacts_vtu(s.out.path(name), sys.particles, sys.contacts, fd);
    s.contacts_pvd.add(pvd_time, name);
  }
  if (!s.docs_written) {
    const auto lines = viz::touching_contacts(sys.contacts);
    std::string doc = "# Fields of the mdem run folder\n\n" + intro + "\n\n## particles_NNNN.vtu (point data)\n\n" +
                      viz::fields_doc_markdown(viz::particle_fields(sys.particles)) +
                      "\n## contacts_NNNN.vtu (cell data)\n\n" +
                      viz::fields_doc_markdown(viz::contact_fields(sys.particles, sys.contacts, lines)) +
                      "\n## field data (both)\n\n" + viz::fields_doc_markdown(fd);
    s.out.write_text("FIELDS.md", doc);
    s.docs_written = true;
  }
  s.last_time = pvd_time;
  ++s.count;
}

void Snapshots::write(const System& sys, const BiaxialMeasures& m, double cycle, double time,
                      double eps11, double epsv, double ratio) {
  viz::FieldSet fd;
  fd.add_scalar("cycle", cycle, "compression cycles done [-]");
  fd.add_scalar("time", time, "time since the start of compression [s]");
  fd.add_scalar("eps11", eps11, "axial strain [-], compression positive");
  fd.add_scalar("epsv", epsv, "volumetric strain [-], compression positive");
  fd.add_scalar("stress_ratio", ratio, "sigma11/sigma22 [-]");
  fd.add_scalar("sigma11", m.sigma(1, 1), "vertical stress from contacts [Pa]");
  fd.add_scalar("sigma22", m.sigma(0, 0), "lateral stress from contacts [Pa]");
  // the series is indexed by axial strain (in %), so ParaView's time is eps11
  write_snapshot(sys, fd, 100.0 * eps11,
                 "SI units; x lateral (the paper's x2), y vertical (the paper's x1); counter-clockwise positive;"
                 " compression positive. The .pvd series are indexed by the axial strain eps11 in percent.");
}

void Snapshots::write_open(const System& sys, const OpenRecord& r) {
  viz::FieldSet fd;
  fd.add_scalar("cycle", static_cast<double>(r.cycle), "cycles done [-]");
  fd.add_scalar("time", r.time, "time [s]");
  fd.add_scalar("kinetic_energy", r.m.kinetic_energy, "kinetic energy of every disc [J/m]");
  fd.add_scalar("contacts", static_cast<double>(r.m.contacts), "touching disc-disc contacts [-]");
  fd.add_scalar("momentum_x", r.m.momentum_x, "sum m vx [kg m/s per m]");
  fd.add_scalar("momentum_y", r.m.momentum_y, "sum m vy [kg m/s per m]");
  fd.add_scalar("angular_momentum", r.m.angular_momentum, "about the origin [kg m^2/s per m]");
  // no axial strain: the series is indexed by time (s), every snapshot its own
  write_snapshot(sys, fd, r.time,
                 "SI units; counter-clockwise positive. A scene without boundaries: the .pvd series are indexed"
                 " by the time in s.");
}

void Snapshots::resume(std::int64_t count, double last_time) {
  Impl& s = *impl_;
  for (viz::PvdCollection* c : {&s.particles_pvd, &s.contacts_pvd}) {
    std::error_code ec;
    if (!fs::exists(c->path(), ec)) continue;
    *c = viz::PvdCollection::load(c->path());
    c->erase_after(last_time);
  }
  s.count = static_cast<int>(count);
  s.last_time = last_time;
  s.docs_written = count > 0;
}

std::int64_t Snapshots::count() const { return impl_->count; }
double Snapshots::last_time() const { return impl_->last_time; }

toml::table read_flat_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str(), t;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (s[k] == '\n') continue;
    t += s[k];
  }
  // "key" : value  ->  "key" = value
  std::string out;
  bool in_string = false;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const char ch = t[k];
    if (ch == '"') in_string = !in_string;
    out += (!in_string && ch == ':') ? '=' : ch;
  }
  return *toml::parse("v = " + out)["v"].as_table();
}

}  // namespace mdem
