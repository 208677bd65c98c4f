#include "biaxial_run.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <toml++/toml.h>

#include "analysis_run.hpp"
#include "checkpoint.hpp"
#include "mdem/biaxial/analysis.hpp"
#include "mdem/biaxial/compression.hpp"
#include "mdem/biaxial/laws.hpp"
#include "mdem/biaxial/open_run.hpp"
#include "mdem/biaxial/phases.hpp"
#include "mdem/biaxial/platens.hpp"
#include "mdem/format.hpp"
#include "mdem/viz/state_io.hpp"
#include "output.hpp"
#include "particle_file.hpp"

namespace fs = std::filesystem;

namespace mdem {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

class Progress {
 public:
  explicit Progress(int mode) : on_(mode > 0 || (mode < 0 && ::isatty(2))), tty_(::isatty(2)) {}
  void show(const std::string& phase, double fraction, const std::string& detail, double cps) {
    if (!on_) return;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(tty_ ? 250 : 5000) && fraction < 1.0) return;
    last_ = now;
    const std::string eta = cps > 0 && fraction > 0 && fraction < 1 ? format(" ETA %.0f s", remaining_ / cps) : "";
    std::fprintf(stderr, "%s%-12s %5.1f%%  %s  %.0f cycles/s%s%s", tty_ ? "\r" : "", phase.c_str(),
                 100.0 * fraction, detail.c_str(), cps, eta.c_str(), tty_ ? "   " : "\n");
    std::fflush(stderr);
  }
  void remaining(double cycles) { remaining_ = cycles; }
  void done() {
    if (on_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool on_, tty_;
  Clock::time_point last_{};
  double remaining_ = 0;
};

struct Log {
  std::ofstream file;
  void operator()(const std::string& line) {
    std::cout << line << '\n' << std::flush;
    if (file) file << line << '\n' << std::flush;
  }
};

/// The analysis frame of a snapshot (stages/frame_NNNN.bin), beside its particles_NNNN.vtu.
void save_snapshot_frame(const OutputFolder& out, const System& sys, int snapshot, int stage, const Record& r) {
  analysis::Frame f = analysis::capture_frame(sys);
  f.stage = stage;
  f.cycle = r.cycle, f.time = r.time, f.eps11 = r.eps11, f.epsv = r.epsv, f.ratio = r.ratio;
  f.sigma11 = r.m.sigma(1, 1), f.sigma22 = r.m.sigma(0, 0);
  const fs::path file = out.path(frame_file_name(snapshot));
  fs::create_directories(file.parent_path());
  save_frame(file, f);
}

/// The run folder's side of the biaxial test: the log (stdout and log.txt), the progress line; in
/// the preparation its checkpoints (and the signals); in the compression history.csv, the
/// snapshots with their analysis frames, the evidence of a failure and the checkpoints.
class RunFolder : public RunObserver {
 public:
  RunFolder(Log& log, Progress& progress, Checkpointer& checkpoints, const RunOptions& opt)
      : log_(log), progress_(progress), checkpoints_(&checkpoints), opt_(&opt) {}

  void log(const std::string& line) override { log_(line); }
  void progress(const std::string& phase, double fraction, double remaining, const std::string& detail,
                double cps) override {
    progress_.remaining(remaining);
    progress_.show(phase, fraction, detail, cps);
  }
  void phase_done() override { progress_.done(); }

  /// The preparation begins (or goes on, having run `seconds_before` s before its checkpoint).
  void prepare_from(double seconds_before) {
    prep_start_ = Clock::now();
    prep_before_ = seconds_before;
  }
  /// The seconds the preparation has run, all attempts together.
  [[nodiscard]] double preparation_seconds() const { return prep_before_ + seconds_since(prep_start_); }
  /// A checkpoint every output.checkpoint_every preparation cycles, and on a signal (then stop).
  void after_preparation_cycle(System& sys, const PreparationState& s) override {
    if (opt_->after_preparation_cycle) opt_->after_preparation_cycle(sys, s);
    if (!checkpoints_->due(static_cast<std::int64_t>(sys.cycle))) return;
    checkpoints_->save_preparation(sys, s, preparation_seconds(),
                                   opt_->prepare_only ? "mdem prepare --resume" : "mdem run --resume");
  }

  /// Where the compression goes: from the loop state ls (a fresh run's or the checkpoint's).
  void compress_into(const OutputFolder& out, History& history, Snapshots& snaps, const LoopState& ls) {
    out_ = &out, history_ = &history, snaps_ = &snaps, ls_ = ls;
    snapshot_ = static_cast<int>(ls.snapshots);
  }
  void record(const System&, const Record& r) override {
    const BiaxialMeasures& m = r.m;
    history_->row({r.cycle, r.time, r.eps11, r.epsv, m.sigma(1, 1), m.sigma(0, 0), m.sigma(1, 0), m.sigma(0, 1),
                   r.ratio, m.platen_stress, r.boundary_ratio, m.couple(0), m.couple(1), m.coordination,
                   m.sliding_fraction, m.rolling_slip_fraction, m.kinetic_energy, m.unbalanced_ratio,
                   r.membrane_share, m.area, m.height});
  }
  void record_open(const System&, const OpenRecord& r) override {
    const OpenMeasures& m = r.m;
    history_->row({static_cast<double>(r.cycle), r.time, m.kinetic_energy, m.rotational_energy,
                   static_cast<double>(m.contacts), m.coordination, m.sliding_fraction, m.rolling_slip_fraction,
                   m.momentum_x, m.momentum_y, m.angular_momentum});
    if (r.cycle == 0) ls_.initial = m;
    last_open_ = m;
  }
  void snapshot_open(const System& sys, const OpenRecord& r) override { snaps_->write_open(sys, r); }
  /// An open scene's measures at its first and its last row.
  [[nodiscard]] const OpenMeasures& initial_open() const { return ls_.initial; }
  [[nodiscard]] const OpenMeasures& last_open() const { return last_open_; }
  void snapshot(const System& sys, const Record& r, int stage) override {
    snaps_->write(sys, r.m, r.cycle, r.time, r.eps11, r.epsv, r.ratio);
    save_snapshot_frame(*out_, sys, snapshot_++, stage, r);
  }
  void escaped(const System& sys, const Record& r) override {
    save_state(out_->path("failed.state"), sys, {});
    snaps_->write(sys, r.m, r.cycle, 0.0, r.eps11, r.epsv, r.ratio);
  }
  void after_cycle(System& sys, const CompressionState& s) override {
    if (opt_->after_cycle) opt_->after_cycle(sys, s.cycle);
    if (!checkpoints_->due(s.cycle)) return;
    LoopState l = ls_;
    static_cast<CompressionState&>(l) = s;
    l.snapshots = snaps_->count();
    l.last_snapshot_time = snaps_->last_time();
    l.history_bytes = history_->bytes();
    checkpoints_->save(sys, l);
  }
  [[nodiscard]] std::string failure_note() const override { return checkpoints_ ? checkpoints_->kept() : ""; }

 private:
  Log& log_;
  Progress& progress_;
  Checkpointer* checkpoints_;
  const RunOptions* opt_;
  Clock::time_point prep_start_ = Clock::now();
  double prep_before_ = 0.0;  // s
  const OutputFolder* out_ = nullptr;
  History* history_ = nullptr;
  Snapshots* snaps_ = nullptr;
  LoopState ls_;
  OpenMeasures last_open_;
  int snapshot_ = 0;  // number of the next snapshot (particles_NNNN.vtu, stages/frame_NNNN.bin)
};

/// "KEY = VALUE makes the critical step X s < STEP = Y s (WHAT); ..." for a step above its bound.
std::string step_error(const StepBound& b, const std::string& phase, const std::string& step_key, double step) {
  return format("%s = %s makes the %scritical step %.2g s < %s = %.4g s (%s); lower %s or %s, or set "
                "time.allow_unstable = true",
                b.key.c_str(), b.value.c_str(), phase.c_str(), b.step, step_key.c_str(), step, b.what.c_str(),
                step_key.c_str(), b.key.c_str());
}

/// Refuses a time step above its critical one (InputError), after saying both.
void check_time_steps(const Scene& sc, const ParticleFile* file, std::ostream& info) {
  const TimeSteps t = time_steps(sc, file ? file->r : sc.specimen.radii);
  info << format("time step %.3g s, critical time step %.3g s (ratio %.2f; %s, %s)", sc.time.dt, t.critical,
                 sc.time.dt / t.critical, t.limit.what.c_str(), t.limit.key.c_str())
       << '\n';
  if (sc.time.dt > t.critical && !sc.time.allow_unstable)
    throw InputError(step_error(t.limit, "", "time.dt", sc.time.dt));
  if (sc.specimen.boundaries != "biaxial") return;
  info << format("preparation time step %.3g s, critical %.3g s (ratio %.2f; %s, %s)", t.preparation,
                 t.preparation_critical, t.preparation / t.preparation_critical, t.preparation_limit.what.c_str(),
                 t.preparation_limit.key.c_str())
       << '\n';
  if (t.preparation > t.preparation_critical && !sc.time.allow_unstable)
    throw InputError(step_error(t.preparation_limit, "preparation's ", "preparation.dt", t.preparation));
}

/// A generated specimen whose frame is far looser than the discs can fill: a warning with the cycles
/// its compaction's walls need to reach the discs, or (more than preparation.max_cycles) a refusal.
void check_frame(const Scene& sc, std::ostream& warn) {
  if (!sc.specimen.file.empty() || sc.specimen.boundaries != "biaxial") return;
  Particles probe;
  for (double r : sc.specimen.radii) probe.add(0, 0, r, sc.specimen.density);
  const CompactionEstimate e = estimate_compaction(sc, preparation_dt(sc, probe));
  const std::string what = format(
      "%lld discs fill %.3g of the %.4g m x %.4g m frame they are generated in (specimen.width = %g m, "
      "specimen.height = %g m, preparation.frame_solid_fraction = %g); the compaction's walls, at "
      "preparation.max_wall_speed = %g m/s, need at least %.0f cycles to close them by %.3g m onto a %.3g m x "
      "%.3g m specimen (aspect ratio %.3g, the frame's %.3g)",
      static_cast<long long>(sc.specimen.count), e.solid_fraction, e.width, e.height, sc.specimen.width,
      sc.specimen.height, sc.preparation.frame_solid_fraction, sc.preparation.max_wall_speed, e.cycles, e.travel,
      e.packed_width, e.packed_height, e.packed_height / e.packed_width, e.height / e.width);
  if (e.cycles >= static_cast<double>(sc.preparation.max_cycles))
    throw InputError("specimen.width, specimen.height: the frame is too large for specimen.count: " + what +
                     ", more than preparation.max_cycles = " + std::to_string(sc.preparation.max_cycles) +
                     "; leave the frame out (it then scales with the count), or set "
                     "preparation.frame_solid_fraction (the default 0.835 generates the discs in the frame shrunk "
                     "to that density)");
  if (e.solid_fraction < 0.5 * e.packed_solid_fraction)
    warn << "mdem: warning: a loose cloud: " << what << "; preparation.max_cycles = "
         << sc.preparation.max_cycles << (e.cycles > 0.5 * static_cast<double>(sc.preparation.max_cycles)
                                               ? " may not be enough for the compaction to converge"
                                               : "")
         << '\n';
}

/// Everything that can be checked of a scene and its particle file before a run: the time steps
/// against every critical one (printed on `info`), the frame against the count (a warning on `warn`).
void check_scene_input(const Scene& sc, const ParticleFile* file, std::ostream& info, std::ostream& warn) {
  check_time_steps(sc, file, info);
  check_frame(sc, warn);
}

/// reference.json: what kind of specimen the reference assembly is (describe_reference) and how it
/// was made.
void write_reference_json(const OutputFolder& out, const System& sys, const Scene& sc, bool from_cache,
                          double prep_seconds, const fs::path& cached) {
  const ReferenceDescription ref = describe_reference(sys, sc);
  const AssemblyStats& st = ref.stats;
  const BiaxialMeasures& m = ref.measures;
  const double p0 = sc.loading.confining_pressure;
  toml::table t{
      {"preparation_cycles", static_cast<std::int64_t>(sys.cycle)},
      {"preparation_seconds", from_cache ? 0.0 : prep_seconds},
      {"from_cache", from_cache},
      {"cache_file", cached.filename().string()},
      {"height_m", m.height},
      {"width_m", m.area / m.height},
      {"area_m2", m.area},
      {"solid_fraction", st.solid_fraction},
      {"coordination", st.coordination},
      {"coordination_inner", st.coordination_inner},
      {"rattlers", st.rattlers},
      {"fabric_anisotropy", st.fabric_anisotropy},
      {"fabric_yy_minus_xx", st.fabric_yy_minus_xx},
      {"contacts", static_cast<std::int64_t>(st.contacts)},
      {"sigma11_p0", m.sigma(1, 1) / p0},
      {"sigma22_p0", m.sigma(0, 0) / p0},
      {"platen_p0", m.platen_stress / p0},
      {"unbalanced_ratio", m.unbalanced_ratio},
  };
  std::ostringstream js;
  js << toml::json_formatter{t} << '\n';
  out.write_text("reference.json", js.str());
}

struct ReferenceAssembly {
  bool from_cache = false;
  double seconds = 0.0;  // s, to load or prepare it (all attempts of a resumed preparation)
};

/// A fresh run's (or a resumed preparation's) reference assembly: from the cache, or prepared
/// (from the checkpoint's state `from`, if given) and cached; reference.state and .json; the
/// preparation's checkpoint is then of no more use. A box or free specimen from a file starts as
/// it is.
ReferenceAssembly reference_assembly(System& sys, const Scene& sc, const RunOptions& opt, const ParticleFile* file,
                                     const std::string& file_hash, const OutputFolder& out, RunFolder& folder,
                                     const PreparationState* from, double seconds_before) {
  const std::string& bounds = sc.specimen.boundaries;
  const auto t_start = Clock::now();
  const fs::path cache_dir = reference_cache_dir(sc, opt.out);
  const fs::path cached = cache_dir / reference_cache_name(sc, file_hash);
  ReferenceAssembly ref;
  if (bounds != "biaxial") {
    const Box b = add_discs(sys, *file, sc.specimen.density);  // at the file's coordinates
    if (bounds == "box") {
      ContactParams wl = platen_law(sc);
      sys.walls = frame_walls(b.x0, b.y0, b.x1, b.y1, wl, wl);
    }
    folder.log(format("specimen: %zu discs from %s at their coordinates, %s", file->x.size(), sc.specimen.file.c_str(),
                      bounds == "box" ? format("in a rigid box [%.6g, %.6g] m x [%.6g, %.6g] m (their bounding box)",
                                               b.x0, b.x1, b.y0, b.y1).c_str()
                                      : "no boundaries"));
  } else if (!from && fs::exists(cached)) {
    try {
      load_state(cached, sys);
      ref.from_cache = true;
      folder.log("reference assembly from the cache: " + cached.string());
    } catch (const std::exception& e) {
      folder.log(std::string("ignoring the cached reference assembly: ") + e.what());
      sys = scene_system(sc);
    }
  }
  if (!ref.from_cache && bounds == "biaxial") {
    folder.prepare_from(seconds_before);
    prepare_reference(sys, sc, file, folder, from);
    std::error_code ec;
    fs::create_directories(cache_dir, ec);
    try {
      save_state(cached, sys, {});
      folder.log("reference assembly cached: " + cached.string());
    } catch (const std::exception& e) {
      folder.log(std::string("could not cache the reference assembly: ") + e.what());
    }
    ref.seconds = folder.preparation_seconds();
  } else {
    ref.seconds = seconds_since(t_start);
  }
  save_state(out.path("reference.state"), sys, {});
  if (bounds == "biaxial") {
    write_reference_json(out, sys, sc, ref.from_cache, ref.seconds, cached);
    std::error_code ec;
    if (!ref.from_cache) fs::remove(out.path("checkpoint.state"), ec);  // the preparation's
  }
  return ref;
}

/// The compression set up on the reference assembly (begin_compression): its loop variables.
LoopState start_compression(System& sys, const Scene& sc, const ReferenceAssembly& ref, RunFolder& folder) {
  const CompressionStart cs = begin_compression(sys, sc);
  LoopState ls;
  static_cast<CompressionState&>(ls) = compression_state(sys, cs);
  ls.reference_from_cache = ref.from_cache;
  ls.preparation_seconds = ref.seconds;
  folder.log(format("compress: H0 = %.5f m, A0 = %.6f m^2, platen speed %.4g m/s each, %lld cycles to eps11 = %g, "
                    "%zu tracers",
                    ls.h0, ls.a0, 0.5 * ls.platen_speed, static_cast<long long>(sc.loading.cycles),
                    sc.loading.axial_strain, cs.tracers));
  return ls;
}

/// What a checkpoint goes on with: the compression's loop variables, or a preparation's state.
struct Resumed {
  std::string phase;                       // the label "phase": a preparation phase or "compress"
  LoopState loop;                          // compress
  std::optional<PreparationState> prep;    // a preparation phase
  double preparation_seconds = 0.0;        // s, the preparation's time before the checkpoint
  bool prepare_only = false;               // written by mdem prepare
  std::string particle_file;               // hash_hex of the particle file's bytes ("" for none)
};

/// A resumed run: its checkpoint into sys and the loop variables, after checking that it belongs
/// to this run folder (its scene, its particle file, its history.csv). Throws InputError; writes
/// nothing.
Resumed resume_state(System& sys, const Scene& sc, const RunOptions& opt) {
  const fs::path dir = opt.out;
  const fs::path file = dir / "checkpoint.state";
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    if (fs::exists(dir / "final.state", ec))
      throw InputError("--resume " + dir.string() + ": the run is complete (final.state is there, no checkpoint)");
    if (fs::exists(dir / "summary.json", ec))
      throw InputError("--resume " + dir.string() + ": the preparation is complete (summary.json is there, no "
                       "checkpoint)");
    throw InputError("--resume " + dir.string() + ": no checkpoint.state (the run stopped before its first "
                     "checkpoint); run it again with --force");
  }
  Checkpoint ck;
  try {
    ck = load_checkpoint(file, sys);
  } catch (const std::exception& e) {
    throw InputError(std::string("cannot resume: ") + e.what());
  }
  auto label = [&](const char* key) -> std::string {
    const auto it = ck.labels.find(key);
    if (it == ck.labels.end())
      throw InputError("cannot resume: checkpoint " + file.string() + " names no " + key + " (not written by mdem run)");
    return it->second;
  };
  const std::string changes = scene_changes(opt.scene_text, label("scene"));
  if (!changes.empty())
    throw InputError("cannot resume " + dir.string() + ": its scene.toml differs from the scene of the checkpoint: " +
                     changes + " (a run goes on with the scene it started with)");
  Resumed r;
  r.phase = label("phase");
  r.particle_file = label("particle_file");
  // a preparation goes on from the particle file's discs (and names its assembly after its bytes)
  if (r.phase != "compress" && !sc.specimen.file.empty() && particle_file_hash(sc) != r.particle_file)
    throw InputError("cannot resume " + dir.string() + ": specimen.file " + sc.specimen.file +
                     " has changed since the checkpoint (the hash of its bytes is " + particle_file_hash(sc) +
                     ", the checkpoint's " + r.particle_file + ")");
  r.prepare_only = label("command") == "prepare";
  if (opt.prepare_only && !r.prepare_only)
    throw InputError("cannot resume " + dir.string() + " with mdem prepare: its checkpoint is of mdem run (resume it "
                     "with mdem run --resume)");
  if (r.phase != "compress") {
    const int phase = phase_index(r.phase);
    if (phase < 0) throw InputError("cannot resume from " + file.string() + ": unknown phase \"" + r.phase + "\"");
    try {
      r.prep = preparation_from_meta(ck.meta, phase);
    } catch (const std::exception& e) {
      throw InputError("cannot resume from " + file.string() + ": " + e.what());
    }
    r.preparation_seconds = ck.meta.contains("preparation_seconds") ? ck.meta.at("preparation_seconds") : 0.0;
    return r;
  }
  try {
    r.loop = LoopState::from_meta(ck.meta);
  } catch (const std::exception& e) {
    throw InputError("cannot resume from " + file.string() + ": " + e.what());
  }
  const auto hist = ck.labels.find("history");
  if (hist == ck.labels.end() || history_hash(dir / "history.csv", r.loop.history_bytes) != hist->second)
    throw InputError("cannot resume " + dir.string() + ": history.csv does not begin with the " +
                     std::to_string(r.loop.history_bytes) + " bytes the checkpoint was written after (edited, "
                     "cut, or the checkpoint of another run)");
  return r;
}

struct RunTimes {
  double wall = 0, preparation = 0, compression = 0, analysis = 0, checkpoints = 0;  // s
};

/// summary.json's "thread_use": how many of this run's timed cycles (the preparation's too, when it
/// prepared; not those that rebuilt the contact list) ran on one thread and on all (`all`), and
/// what a cycle took on each when last measured, as run.threads = 0's governor chose them; a fixed
/// count says only that.
toml::table thread_use(const System& sys) {
  const ThreadGovernor& g = sys.governor();
  const int all = omp_get_max_threads();
  if (!sys.params.adapt_threads) return toml::table{{"adaptive", false}, {"all", all}};
  return toml::table{{"adaptive", true},
                     {"all", all},
                     {"cycles_on_1", g.cycles_on(1)},
                     {"cycles_on_all", g.max_threads() > 1 ? g.cycles_on(g.max_threads()) : 0},
                     {"seconds_per_cycle_1", g.seconds_per_cycle(1)},
                     {"seconds_per_cycle_all", g.max_threads() > 1 ? g.seconds_per_cycle(g.max_threads()) : 0.0}};
}

/// summary.json: the run's numbers (peaks, final ratios, times, the band of the analysis, the
/// reference assembly, the effective scene), and the last line of the log.
void write_summary(const OutputFolder& out, const System& sys, const Scene& sc, const RunOptions& opt,
                   const LoopState& start, const CompressionState& s, const CompressionResult& res,
                   const std::optional<AnalysisResult>& an, const RunTimes& times, Log& log) {
  const bool platens = sys.walls.size() >= 2;
  const double p0 = sc.loading.confining_pressure;
  const BiaxialMeasures& last = res.last;
  const std::int64_t c_start = start.cycle;
  std::size_t n_inner = 0;
  for (std::size_t k = 0; k < sys.particles.size(); ++k) n_inner += sys.particles.is_inner(k) ? 1 : 0;
  const double cps = static_cast<double>(res.cycles - c_start) / times.compression;
  toml::table summary{
      {"particles", static_cast<std::int64_t>(n_inner)},
      {"membrane_discs", static_cast<std::int64_t>(sys.particles.size() - n_inner)},
      {"cycles", static_cast<std::int64_t>(res.cycles)},
      {"preparation_cycles", static_cast<std::int64_t>(start.preparation_cycles)},
      {"reference_from_cache", start.reference_from_cache},
      {"peak_stress_ratio", s.peak_ratio},
      {"eps11_at_peak", s.eps_at_peak},
      {"peak_boundary_ratio", s.peak_boundary_ratio},
      {"eps11_at_boundary_peak", s.eps_at_boundary_peak},
      {"final_boundary_ratio", platens ? last.platen_stress / p0 : 0.0},
      {"final_stress_ratio", last.sigma(1, 1) / last.sigma(0, 0)},
      {"final_epsv", (start.a0 - last.area) / start.a0},
      {"membrane_load_share_max", s.max_membrane_share},
      {"wall_seconds", times.wall},
      {"preparation_seconds", times.preparation},
      {"compression_seconds", times.compression},
      {"cycles_per_second", cps},
      {"compression_time_in", toml::table{{"measured_cycles_s", res.measured_seconds},
                                          {"snapshots_s", res.snapshot_seconds},
                                          {"checkpoints_s", times.checkpoints},
                                          {"rebuilds_s", res.rebuild_seconds},
                                          {"rebuilds", static_cast<std::int64_t>(res.rebuilds)},
                                          {"checked_by_speed", static_cast<std::int64_t>(res.speed_checked)}}},
      {"analysis_seconds", times.analysis},
      {"resumed_after_cycle", c_start},
      {"threads", omp_get_max_threads()},
      {"thread_use", thread_use(sys)},
      {"initial_height_m", start.h0},
      {"initial_area_m2", start.a0},
      {"confining_pressure_pa", p0},
      {"alpha", sc.contact.alpha},
      {"tracers", start.tracers},
      {"rebuilds", static_cast<std::int64_t>(sys.rebuilds)},
  };
  if (res.steps > 0) {
    summary.insert("loading_steps", res.steps);
    summary.insert("holds_at_max_cycles", s.holds_at_max);
    log(format("compress: %lld steps of eps11 = %g in %lld cycles (%lld of platen motion); %lld holds ended at "
               "loading.relax_max_cycles",
               static_cast<long long>(res.steps), sc.loading.step_strain, static_cast<long long>(res.cycles),
               static_cast<long long>(sc.loading.cycles), static_cast<long long>(s.holds_at_max)));
  }
  if (an) {
    toml::array discs;
    for (auto c : an->band_discs) discs.push_back(static_cast<std::int64_t>(c));
    summary.insert("band", toml::table{{"angle_deg", an->band.angle},
                                       {"inclination_deg", an->band.inclination},
                                       {"thickness_d50", an->band.thickness / an->d50},
                                       {"contrast", an->band.contrast},
                                       {"d50_m", an->d50},
                                       {"band_width_d50", an->band_width / an->d50},
                                       {"band_length_d50", an->band_length / an->d50},
                                       {"band_discs", discs}});
  }
  if (fs::exists(out.path("reference.json"))) summary.insert("reference", read_flat_json(out.path("reference.json")));
  // the effective parameters, as in scene.toml
  if (!opt.scene_text.empty()) summary.insert("scene", toml::parse(opt.scene_text));
  std::ostringstream js;
  js << toml::json_formatter{summary} << '\n';
  out.write_text("summary.json", js.str());
  log(format("done: peak stress ratio %.4f at eps11 = %.4f (boundary ratio %.4f at %.4f); membrane load share "
             "<= %.3f %%; %.1f s (%.0f compression cycles/s)",
             s.peak_ratio, s.eps_at_peak, s.peak_boundary_ratio, s.eps_at_boundary_peak, 100 * s.max_membrane_share,
             times.wall, cps));
}

/// What can be checked of a scene before anything is read or written.
void check_boundaries(const Scene& sc, const RunOptions& opt) {
  const std::string& bounds = sc.specimen.boundaries;
  if (bounds != "biaxial" && sc.specimen.file.empty())
    throw InputError("specimen.boundaries = \"" + bounds + "\" needs a specimen.file (the generator "
                     "builds the biaxial test only)");
  if (opt.prepare_only && bounds != "biaxial")
    throw InputError("mdem prepare: specimen.boundaries = \"" + bounds + "\" has no reference assembly to prepare "
                     "(only \"biaxial\" has)");
}

/// An open scene (specimen.boundaries = "none") from its start or its checkpoint: the discs
/// alone for loading.cycles cycles (open_run.hpp); history.csv of its measures, snapshots indexed by
/// time, final.state, summary.json with its first and last measures.
int run_open_scene(System& sys, const Scene& sc, const RunOptions& opt, bool resume, const LoopState& ls,
                   Checkpointer& checkpoints, const OutputFolder& out, RunFolder& folder, Log& log) {
  set_compression_laws(sys, sc);
  checkpoints.set_cycle_name("cycle");
  if (resume) {
    log(format("resume: from the checkpoint after cycle %lld of %lld (%s)", static_cast<long long>(ls.cycle),
               static_cast<long long>(sc.loading.cycles), checkpoints.file().c_str()));
    fs::resize_file(out.path("history.csv"), static_cast<std::uintmax_t>(ls.history_bytes));
  } else {
    sys.invalidate();
    log(format("run: %zu discs without boundaries, %lld cycles of %.4g s (%.6g s), a row every %lld cycles, "
               "snapshots at the first and the last cycle%s",
               sys.particles.size(), static_cast<long long>(sc.loading.cycles), sc.time.dt,
               static_cast<double>(sc.loading.cycles) * sc.time.dt, static_cast<long long>(sc.output.record_every),
               sc.output.every > 0 ? format(" and every %lld", static_cast<long long>(sc.output.every)).c_str() : ""));
  }
  History history(out.path("history.csv"), resume, History::Kind::open);
  Snapshots snaps(out, sc.output.contacts);
  if (resume) snaps.resume(ls.snapshots, ls.last_snapshot_time);
  folder.compress_into(out, history, snaps, ls);
  const auto t0 = Clock::now();
  CompressionState s = ls;
  run_open(sys, sc, s, folder);
  const double secs = seconds_since(t0);
  save_state(out.path("final.state"), sys, {});

  auto table = [](const OpenMeasures& m) {
    return toml::table{{"kinetic_energy", m.kinetic_energy},
                       {"rotational_energy", m.rotational_energy},
                       {"contacts", static_cast<std::int64_t>(m.contacts)},
                       {"coordination", m.coordination},
                       {"sliding_fraction", m.sliding_fraction},
                       {"rolling_slip_fraction", m.rolling_slip_fraction},
                       {"momentum_x", m.momentum_x},
                       {"momentum_y", m.momentum_y},
                       {"angular_momentum", m.angular_momentum}};
  };
  const OpenMeasures& a = folder.initial_open();
  const OpenMeasures& b = folder.last_open();
  const double cps = static_cast<double>(s.cycle - ls.cycle) / secs;
  toml::table summary{
      {"particles", static_cast<std::int64_t>(sys.particles.size())},
      {"boundaries", sc.specimen.boundaries},
      {"cycles", static_cast<std::int64_t>(s.cycle)},
      {"time_s", static_cast<double>(s.cycle) * sc.time.dt},
      {"initial", table(a)},
      {"final", table(b)},
      {"wall_seconds", secs},
      {"cycles_per_second", cps},
      {"resumed_after_cycle", static_cast<std::int64_t>(ls.cycle)},
      {"threads", omp_get_max_threads()},
      {"thread_use", thread_use(sys)},
      {"rebuilds", static_cast<std::int64_t>(sys.rebuilds)},
  };
  if (!opt.scene_text.empty()) summary.insert("scene", toml::parse(opt.scene_text));
  std::ostringstream js;
  js << toml::json_formatter{summary} << '\n';
  out.write_text("summary.json", js.str());
  log(format("done: %lld cycles (%.6g s); kinetic energy %.6g -> %.6g J/m, momentum (%.6g, %.6g) -> (%.6g, %.6g) "
             "kg m/s per m, angular momentum %.6g -> %.6g kg m^2/s per m, %zu -> %zu contacts; %.1f s (%.0f cycles/s)",
             static_cast<long long>(s.cycle), static_cast<double>(s.cycle) * sc.time.dt, a.kinetic_energy,
             b.kinetic_energy, a.momentum_x, a.momentum_y, b.momentum_x, b.momentum_y, a.angular_momentum,
             b.angular_momentum, a.contacts, b.contacts, secs, cps));
  std::error_code ec;
  fs::remove(checkpoints.file(), ec);
  return 0;
}


/// The run in its folder (opened, log.txt open): the reference assembly (or a resumed
/// preparation), then (not for mdem prepare) the compression from its start or its checkpoint.
int run_in_folder(System& sys, const Scene& sc, const RunOptions& opt, const ParticleFile* file,
                  const std::string& file_hash, const Resumed& resumed, LoopState ls, Checkpointer& checkpoints,
                  const OutputFolder& out, Log& log) {
  Progress progress(opt.progress);
  RunFolder folder(log, progress, checkpoints, opt);
  if (!opt.resume) out.write_text("scene.toml", opt.scene_text);
  log(format("mdem: %lld discs, alpha = %g, %d threads, kernel %s",
             static_cast<long long>(opt.resume ? sys.particles.size()
                                               : file ? file->x.size() : static_cast<std::size_t>(sc.specimen.count)),
             sc.contact.alpha, omp_get_max_threads(), sc.run.kernel.c_str()));
  const auto t_start = Clock::now();
  const bool resume_compression = opt.resume && !resumed.prep;
  if (!resume_compression) {
    if (resumed.prep)
      log(format("resume: the preparation from the checkpoint after preparation cycle %llu (%s, cycle %lld of the "
                 "phase; %s)",
                 static_cast<unsigned long long>(sys.cycle), phase_name(resumed.prep->phase),
                 static_cast<long long>(resumed.prep->cycle), checkpoints.file().c_str()));
    const ReferenceAssembly ref = reference_assembly(sys, sc, opt, file, file_hash, out, folder,
                                                     resumed.prep ? &*resumed.prep : nullptr,
                                                     resumed.preparation_seconds);
    if (opt.prepare_only) {  // mdem prepare: the reference assembly is cached and in the folder
      std::ostringstream js;
      js << toml::json_formatter{toml::table{{"reference", read_flat_json(out.path("reference.json"))},
                                             {"scene", toml::parse(opt.scene_text)}}}
         << '\n';
      out.write_text("summary.json", js.str());
      log(format("prepare: the reference assembly is in %s (and the cache)", out.path("reference.state").c_str()));
      return 0;
    }
    if (sc.specimen.boundaries == "none") {
      ls.reference_from_cache = false;
      ls.preparation_seconds = ref.seconds;
    } else {
      ls = start_compression(sys, sc, ref, folder);
    }
  }
  if (sc.specimen.boundaries == "none")
    return run_open_scene(sys, sc, opt, resume_compression, ls, checkpoints, out, folder, log);

  // compression: the scene's law, platens at constant speed (or in steps)
  set_compression_laws(sys, sc);
  if (resume_compression) {
    if (sc.loading.mode == "step_relax")  // its cycles are the steps' motion and their holds
      log(format("resume: from the checkpoint after compression cycle %lld, in step %lld of %lld (%s)",
                 static_cast<long long>(ls.cycle), static_cast<long long>(ls.step),
                 static_cast<long long>(std::llround(sc.loading.axial_strain / sc.loading.step_strain)),
                 checkpoints.file().c_str()));
    else
      log(format("resume: from the checkpoint after compression cycle %lld of %lld (%s)", static_cast<long long>(ls.cycle),
                 static_cast<long long>(sc.loading.cycles), checkpoints.file().c_str()));
    // history.csv and the .pvd series back to the checkpoint (resume_state checked the rows)
    fs::resize_file(out.path("history.csv"), static_cast<std::uintmax_t>(ls.history_bytes));
  }
  History history(out.path("history.csv"), resume_compression);
  Snapshots snaps(out, sc.output.contacts);
  if (resume_compression) snaps.resume(ls.snapshots, ls.last_snapshot_time);
  folder.compress_into(out, history, snaps, ls);
  const auto t_comp = Clock::now();
  CompressionState s = ls;
  const CompressionResult res = run_compression(sys, sc, s, folder);
  RunTimes times;
  times.compression = seconds_since(t_comp);
  times.wall = seconds_since(t_start);
  times.preparation = ls.preparation_seconds;
  times.checkpoints = checkpoints.save_seconds();
  save_state(out.path("final.state"), sys, {});

  // the paper's section 4 measures from the stage frames
  std::optional<AnalysisResult> an;
  if (sc.analysis.enabled && sys.walls.size() >= 2) {
    const auto t_an = Clock::now();
    an = analyse_run(out.dir(), sc.analysis, [&](const std::string& line) { log(line); });
    times.analysis = seconds_since(t_an);
    log(format("analysis: %.1f s", times.analysis));
  }
  write_summary(out, sys, sc, opt, ls, s, res, an, times, log);
  // the run is complete: its checkpoint is of no more use
  std::error_code ec;
  fs::remove(checkpoints.file(), ec);
  return 0;
}

}  // namespace

std::string particle_file_hash(const Scene& sc) {
  if (sc.specimen.file.empty()) return "";
  std::ifstream in(sc.specimen.file, std::ios::binary);
  if (!in) throw InputError("specimen.file: cannot read " + sc.specimen.file);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return hash_hex(bytes.str());
}

void check_scene(const Scene& sc, std::ostream& info, std::ostream& warn) {
  check_boundaries(sc, RunOptions{});
  std::unique_ptr<ParticleFile> file;
  if (!sc.specimen.file.empty()) file = std::make_unique<ParticleFile>(read_particle_file(sc.specimen.file));
  check_scene_input(sc, file.get(), info, warn);
}

int run_scene(const Scene& sc, const RunOptions& options) {
  check_boundaries(sc, options);
  if (sc.run.threads > 0) omp_set_num_threads(static_cast<int>(sc.run.threads));

  // everything that can be checked before writing anything (a resumed run was checked when it
  // started; its discs are in the checkpoint, a particle file must be the one it started with)
  std::unique_ptr<ParticleFile> file;
  std::string file_hash;
  System sys = scene_system(sc);
  Resumed resumed;
  if (options.resume) {
    resumed = resume_state(sys, sc, options);  // refuses a bad checkpoint first
    file_hash = resumed.particle_file;
  }
  if (!sc.specimen.file.empty() && (!options.resume || resumed.prep)) {
    file = std::make_unique<ParticleFile>(read_particle_file(sc.specimen.file));
    file_hash = particle_file_hash(sc);
  }
  if (!options.resume) check_scene_input(sc, file.get(), std::cout, std::cerr);
  RunOptions opt = options;
  if (options.resume) opt.prepare_only = resumed.prepare_only;  // the folder says what it was made by
  Checkpointer checkpoints(opt.out, sc.output.checkpoint_every, opt.scene_text,
                           {{"command", opt.prepare_only ? "prepare" : "run"}, {"particle_file", file_hash}});
  const bool resume_compression = opt.resume && !resumed.prep;
  LoopState ls;
  if (resume_compression) {
    ls = resumed.loop;
    checkpoints.set_last_cycle(ls.cycle);
  }
  OutputFolder out = opt.resume ? OutputFolder::existing(opt.out) : OutputFolder(opt.out, opt.force);

  Log log;
  log.file.open(out.path("log.txt"), opt.resume ? std::ios::app : std::ios::trunc);
  try {
    return run_in_folder(sys, sc, opt, file.get(), file_hash, resumed, ls, checkpoints, out, log);
  } catch (const Interrupted& e) {
    log(std::string("stopped: ") + e.what());
    throw;
  }
}

}  // namespace mdem
