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
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <tuple>
#include <toml++/toml.h>

#include "analysis_run.hpp"
#include "checkpoint.hpp"
#include "mdem/analysis.hpp"
#include "mdem/biaxial.hpp"
#include "mdem/integrate.hpp"
#include "output.hpp"
#include "particle_file.hpp"
#include "state_io.hpp"

namespace fs = std::filesystem;

namespace mdem {

namespace {

using Clock = std::chrono::steady_clock;

RollingLever lever_of(const std::string& s) {
  if (s == "min_radius") return RollingLever::min_radius;
  if (s == "contact_width") return RollingLever::contact_width;
  if (s == "effective_radius") return RollingLever::effective_radius;
  if (s == "contact_chord") return RollingLever::contact_chord;
  if (s == "fixed") return RollingLever::fixed;
  return RollingLever::mean_radius;
}

ContactParams specimen_law(const Scene& s) {
  ContactParams c;
  c.kn = s.contact.kn;
  c.ks = s.contact.ks;
  c.kr = s.contact.kr;
  c.damping_ratio = s.contact.damping_ratio;
  c.eta_r = s.contact.eta_r;
  c.mu = s.contact.mu;
  c.cohesion = s.contact.cohesion;
  c.alpha = s.contact.alpha;
  c.moment_cohesion = s.contact.moment_cohesion;
  c.lever = lever_of(s.contact.rolling_lever);
  c.rolling_length = s.contact.rolling_length;
  return c;
}

// frictionless, no rolling resistance: membrane contacts and the rigid side walls
ContactParams smooth_law(const Scene& s) {
  ContactParams c = specimen_law(s);
  c.mu = 0.0;
  c.cohesion = 0.0;
  c.alpha = 0.0;
  c.moment_cohesion = 0.0;
  return c;
}

ContactParams platen_law(const Scene& s) {
  ContactParams c = smooth_law(s);
  c.mu = s.wall.mu;
  c.alpha = s.wall.alpha;
  return c;
}

/// The scene with every value that does not shape the reference assembly set to its default:
/// its TOML is the cache key.
std::string reference_key(const Scene& s) {
  // bump when the preparation changes, so that no stale cached assembly is reused
  // v4: sums in id/key order; v5: the fast preparation (a shrunk generation frame, 2 dt, a short
  // growth, compaction to 1 %)
  constexpr const char* preparation_version = "mdem reference assembly v5\n";
  Scene k = s;
  const Scene d;
  k.contact.alpha = d.contact.alpha;
  k.contact.moment_cohesion = d.contact.moment_cohesion;
  k.contact.rolling_lever = d.contact.rolling_lever;
  k.contact.rolling_length = d.contact.rolling_length;
  k.wall.alpha = d.wall.alpha;
  k.loading = d.loading;  // only p0 shapes the assembly
  k.loading.confining_pressure = s.loading.confining_pressure;
  k.tracers = d.tracers;
  k.output = d.output;  // output.checkpoint_every too: checkpoints do not change a trajectory
  k.run = d.run;
  k.analysis = d.analysis;
  // values only: to_toml's comments (units, docs) must not change the key
  std::ostringstream values;
  values << toml::parse(to_toml(k));
  return preparation_version + values.str();
}

}  // namespace

System scene_system(const Scene& sc) {
  System s;
  s.params.dt = sc.time.dt;
  s.params.skin = sc.neighbour.skin;
  s.params.reorder = sc.neighbour.reorder;
  s.params.kernel = sc.run.kernel == "reference" ? Kernel::reference : Kernel::fast;
  // run.threads = 0: up to all cores, as many as run the cycles fastest (fewer on a busy machine)
  s.params.adapt_threads = sc.run.threads == 0;
  return s;
}

fs::path reference_cache_dir(const Scene& sc, const fs::path& out) {
  return sc.run.cache.empty() ? fs::absolute(out).parent_path() / ".mdem-cache" : fs::path(sc.run.cache);
}

std::string reference_cache_name(const Scene& sc, const std::string& file_hash) {
  return "reference-" + hash_hex(reference_key(sc) + file_hash) + ".state";
}

void set_compression_laws(System& sys, const Scene& sc) {
  sys.params.specimen = specimen_law(sc);
  sys.params.boundary = smooth_law(sc);
  sys.params.local_damping = 0.0;
}

CompressionStart begin_compression(System& sys, const Scene& sc) {
  // the platens' law (the discs' is set by set_compression_laws), constant platen speed
  if (sys.walls.size() >= 2)
    for (auto w : {wall_bottom, wall_top}) sys.walls[w].law = platen_law(sc);
  for (std::size_t k = 0; k < sys.particles.size(); ++k) sys.particles.theta[k] = 0.0;
  CompressionStart cs;
  cs.tracers = flag_tracers(sys, sc.tracers.spacing, sc.tracers.half_width);
  sys.invalidate();

  const bool platens = sys.walls.size() >= 2;  // "none": the discs alone, nothing is loaded
  cs.h0 = specimen_height(sys);
  cs.a0 = specimen_area(sys);
  cs.platen_speed = platens ? sc.loading.axial_strain * cs.h0 / (static_cast<double>(sc.loading.cycles) * sc.time.dt) : 0.0;
  if (platens) {
    sys.walls[wall_bottom].wall.vy = 0.5 * cs.platen_speed;
    sys.walls[wall_top].wall.vy = -0.5 * cs.platen_speed;
  }
  return cs;
}

namespace {

class Progress {
 public:
  explicit Progress(int mode) : on_(mode > 0 || (mode < 0 && ::isatty(2))), tty_(::isatty(2)) {}
  void show(const std::string& phase, double fraction, const std::string& detail, double cps) {
    if (!on_) return;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(tty_ ? 250 : 5000) && fraction < 1.0) return;
    last_ = now;
    char eta[32] = "";
    if (cps > 0 && fraction > 0 && fraction < 1)
      std::snprintf(eta, sizeof eta, " ETA %.0f s", remaining_ / cps);
    std::fprintf(stderr, "%s%-12s %5.1f%%  %s  %.0f cycles/s%s%s", tty_ ? "\r" : "", phase.c_str(),
                 100.0 * fraction, detail.c_str(), cps, eta, tty_ ? "   " : "\n");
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

std::string fmt(const char* f, auto... v) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, v...);
  return buf;
}

/// A signal while preparing: nothing to checkpoint yet (the reference assembly is cached once
/// it is ready), so stop at once.
void stop_if_interrupted(const std::string& phase) {
  if (const int sig = interrupt_signal())
    throw Interrupted(sig, fmt("interrupted by %s while preparing the reference assembly (%s): no "
                               "checkpoint yet; run it again (with --force)",
                               sig == SIGINT ? "SIGINT" : "SIGTERM", phase.c_str()));
}

/// The force pass; a failure there (the cell list refuses non-finite positions) is reported with
/// the disc and the quantity that is not finite.
void compute_forces_checked(System& sys, const std::string& phase, const std::string& where) {
  try {
    sys.compute_forces();
  } catch (const std::runtime_error& e) {
    check_finite(sys, phase, where);
    throw std::runtime_error(phase + ": " + e.what() + " at cycle " + std::to_string(sys.cycle) + where);
  }
}

/// A whole cycle (System::step: compute_forces() then integrate() in one pass, the same bits),
/// with compute_forces_checked's report; `where` makes the text of it only if it is needed.
template <class Where>
void step_checked(System& sys, const std::string& phase, const Where& where) {
  try {
    sys.step();
  } catch (const std::runtime_error& e) {
    check_finite(sys, phase, where());
    throw std::runtime_error(phase + ": " + e.what() + " at cycle " + std::to_string(sys.cycle) + where());
  }
}

/// find_escaped(sys), whose winding test of every inner disc against the membranes' outline (16k
/// discs by 464 vertices) took ~13 ms a row, skipped when it cannot find a disc: both chains finite
/// and running from the bottom platen (first disc at or below it) to the top one (last disc at or
/// above it; the tied end discs sit on the platens), and every inner disc strictly between the
/// platens and strictly between the left chain's innermost centre and the right chain's. A
/// horizontal ray from such a disc then crosses the right chain once upwards and neither the left
/// chain nor the platen edges of the outline: its winding number is 1, find_escaped's answer -1.
std::int64_t escaped_disc(const System& sys) {
  if (sys.walls.size() >= 2 && sys.membranes.size() >= 2) {
    const Particles& p = sys.particles;
    const double y0 = sys.walls[wall_bottom].wall.py, y1 = sys.walls[wall_top].wall.py;
    const auto spans = [&](const MembraneChain& m) {
      return !m.ids.empty() && p.y[p.index_of[m.ids.front()]] <= y0 && p.y[p.index_of[m.ids.back()]] >= y1;
    };
    bool inside = spans(sys.membranes[0]) && spans(sys.membranes[1]);  // NaN compares false: not inside
    double left = -std::numeric_limits<double>::infinity(), right = std::numeric_limits<double>::infinity();
    for (const std::uint32_t id : sys.membranes[0].ids) {
      const std::uint32_t k = p.index_of[id];
      inside = inside && std::isfinite(p.x[k]) && std::isfinite(p.y[k]);
      left = std::max(left, p.x[k]);
    }
    for (const std::uint32_t id : sys.membranes[1].ids) {
      const std::uint32_t k = p.index_of[id];
      inside = inside && std::isfinite(p.x[k]) && std::isfinite(p.y[k]);
      right = std::min(right, p.x[k]);
    }
    for (std::size_t k = 0; k < p.size() && inside; ++k)
      inside = !p.is_inner(k) || (p.x[k] > left && p.x[k] < right && p.y[k] > y0 && p.y[k] < y1);
    if (inside) return -1;
  }
  return find_escaped(sys);
}

/// Runs until the equilibrium criterion holds `stable_checks` times in a row, or max_cycles.
/// The platens (and, without membranes, the side walls) are under stress control. Returns whether
/// it converged.
bool settle(System& sys, const Scene& sc, bool membranes,
            std::int64_t max_cycles, const std::string& phase, Progress& progress, Log& log) {
  const double p0 = sc.loading.confining_pressure;
  // the compaction in the rigid frame only needs to come near p0: the consolidation that follows
  // servos to p0 again, at the Table 1 friction, to stress_tolerance
  const double tol = !membranes && sc.preparation.compact_tolerance > 0.0 ? sc.preparation.compact_tolerance
                                                                          : sc.preparation.stress_tolerance;
  std::int64_t ok = 0;
  const auto t0 = Clock::now();
  // The servo acts on the boundary loads every cycle; at each check its target is corrected so
  // that the contact-based sigma11 of the specimen (which also feels the membranes' tractions)
  // reaches p0.
  double target = p0;
  for (std::int64_t c = 1; c <= max_cycles; ++c) {
    compute_forces_checked(sys, phase, "");
    stop_if_interrupted(phase);
    servo_walls(sys, !membranes, target, sc.preparation.servo_gain, sc.preparation.max_wall_speed);
    if (c % sc.preparation.check_every == 0) {
      check_finite(sys, phase);
      const BiaxialMeasures m = measure_biaxial(sys);
      if (membranes) {
        // the membrane shrinks with the specimen without storing stress
        for (MembraneChain& mc : sys.membranes) mc.reset_rest_lengths(sys.particles, true);
        calibrate_membrane_offsets(sys);
        const double boundary = m.platen_stress + m.membrane_load / (m.area / m.height * thickness);
        if (m.sigma(1, 1) > 0 && boundary > 0)
          target = std::clamp(target * (1.0 + 0.5 * (p0 / m.sigma(1, 1) - 1.0)), 0.8 * p0, 1.2 * p0);
      }
      // sigma11 (contact-based) and the boundary stresses within stress_tolerance; with membranes
      // the platen stress alone is not the specimen's (the membrane ends carry a share) and
      // sigma22 follows from the membrane pressure, within lateral_tolerance
      const double e11 = std::abs(m.sigma(1, 1) / p0 - 1), e22 = std::abs(m.sigma(0, 0) / p0 - 1);
      const double ep = membranes ? 0.0 : std::abs(m.platen_stress / p0 - 1);
      const double es = membranes ? 0.0 : std::abs(m.side_stress / p0 - 1);
      const double tol22 = membranes ? sc.preparation.lateral_tolerance : tol;
      const double unbalanced_tol = !membranes && sc.preparation.compact_tolerance > 0.0
                                        ? std::max(sc.preparation.compact_tolerance, sc.preparation.unbalanced_tolerance)
                                        : sc.preparation.unbalanced_tolerance;
      const bool pass = e11 < tol && e22 < tol22 && ep < tol && es < tol && m.unbalanced_ratio < unbalanced_tol;
      ok = pass ? ok + 1 : 0;
      const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
      progress.remaining(static_cast<double>(max_cycles - c));
      progress.show(phase, static_cast<double>(c) / static_cast<double>(max_cycles),
                    fmt("s11/p0 %.4f s22/p0 %.4f platen/p0 %.4f unbal %.1e", m.sigma(1, 1) / p0,
                        m.sigma(0, 0) / p0, m.platen_stress / p0, m.unbalanced_ratio),
                    static_cast<double>(c) / std::max(secs, 1e-9));
      if (!std::isfinite(m.sigma.sum()))
        throw std::runtime_error(fmt("%s: a stress is not finite at cycle %llu", phase.c_str(),
                                     static_cast<unsigned long long>(sys.cycle)));
      if (const std::int64_t esc = escaped_disc(sys); esc >= 0) {
        const std::uint32_t k = sys.particles.index_of[static_cast<std::size_t>(esc)];
        throw std::runtime_error(fmt("%s: disc %lld escaped the specimen at cycle %llu (at x = %.5f m, y = %.5f m)",
                                     phase.c_str(), static_cast<long long>(esc),
                                     static_cast<unsigned long long>(sys.cycle), sys.particles.x[k], sys.particles.y[k]));
      }
      if (ok >= sc.preparation.stable_checks) {
        progress.done();
        log(fmt("%s: equilibrium after %lld cycles: sigma11/p0 = %.5f, sigma22/p0 = %.5f, "
                "platen/p0 = %.5f, unbalanced = %.2e",
                phase.c_str(), static_cast<long long>(c), m.sigma(1, 1) / p0, m.sigma(0, 0) / p0,
                m.platen_stress / p0, m.unbalanced_ratio));
        for (auto& w : sys.walls) w.wall.vx = w.wall.vy = 0.0;
        return true;
      }
    }
    sys.integrate();
  }
  progress.done();
  const BiaxialMeasures m = measure_biaxial(sys);
  log(fmt("%s: no equilibrium within %lld cycles (sigma11/p0 = %.5f, sigma22/p0 = %.5f, "
          "unbalanced = %.2e); continuing from this state",
          phase.c_str(), static_cast<long long>(max_cycles), m.sigma(1, 1) / p0, m.sigma(0, 0) / p0,
          m.unbalanced_ratio));
  for (auto& w : sys.walls) w.wall.vx = w.wall.vy = 0.0;
  return false;
}

/// The preparation's law between inner discs (at its friction; no rolling resistance: the
/// reference assembly serves every alpha) and its critical time step with the discs of the scene
/// (`probe`: one disc of each radius, and a membrane disc).
double preparation_critical_dt(const Scene& sc, const Particles& probe);

double preparation_critical_dt(const Scene& sc, const Particles& probe) {
  ContactParams prep = specimen_law(sc);
  prep.alpha = prep.moment_cohesion = 0.0;
  prep.mu = std::max(sc.preparation.friction, sc.contact.mu);  // compaction, then consolidation
  return critical_time_step(prep, probe, false, static_cast<int>(sc.time.critical_coordination));
}

/// preparation.dt, or (0) twice time.dt, at most 0.85 of the preparation's critical step.
double preparation_dt(const Scene& sc, const Particles& probe) {
  if (sc.preparation.dt > 0.0) return sc.preparation.dt;
  return std::min(2.0 * sc.time.dt, 0.85 * preparation_critical_dt(sc, probe));
}

SpecimenSpec specimen_spec(const Scene& sc) {
  SpecimenSpec s;
  // preparation.frame_solid_fraction: the discs are generated in the frame shrunk (same aspect
  // ratio) so that at full size they fill that fraction of it; a frame already as dense is kept
  const double phi = solid_fraction(sc), target = sc.preparation.frame_solid_fraction;
  const double shrink = target > phi ? std::sqrt(phi / target) : 1.0;
  s.count = static_cast<std::size_t>(sc.specimen.count);
  s.radii = sc.specimen.radii;
  s.fractions = sc.specimen.fractions;
  s.density = sc.specimen.density;
  s.seed = static_cast<std::uint64_t>(sc.specimen.seed);
  s.width = sc.specimen.width * shrink;
  s.height = sc.specimen.height * shrink;
  s.initial_scale = sc.preparation.initial_scale;
  return s;
}

/// Phases generate -> compact -> consolidate -> relax. Leaves sys at the reference assembly.
/// The discs of a particle file, shifted so that their bounding box starts at (0, 0); returns the
/// box's width and height.
std::pair<double, double> add_file_discs(System& sys, const ParticleFile& pf, double density) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (std::size_t k = 0; k < pf.x.size(); ++k) {
    x0 = std::min(x0, pf.x[k] - pf.r[k]);
    x1 = std::max(x1, pf.x[k] + pf.r[k]);
    y0 = std::min(y0, pf.y[k] - pf.r[k]);
    y1 = std::max(y1, pf.y[k] + pf.r[k]);
  }
  for (std::size_t k = 0; k < pf.x.size(); ++k) {
    const std::uint32_t id = sys.particles.add(pf.x[k] - x0, pf.y[k] - y0, pf.r[k], density);
    sys.particles.vx[id] = pf.vx[k];
    sys.particles.vy[id] = pf.vy[k];
    sys.particles.omega[id] = pf.omega[k];
  }
  return {x1 - x0, y1 - y0};
}

void prepare_reference(System& sys, const Scene& sc, const ParticleFile* file, Progress& progress,
                       Log& log) {
  const auto t0 = Clock::now();
  DiscSet d;
  double frame_w = sc.specimen.width, frame_h = sc.specimen.height;
  if (file) {
    std::tie(frame_w, frame_h) = add_file_discs(sys, *file, sc.specimen.density);
    d.r = file->r;
    log(fmt("specimen: %zu discs from %s, frame %.4f m x %.4f m (their bounding box)", d.r.size(),
            sc.specimen.file.c_str(), frame_w, frame_h));
  } else {
    const SpecimenSpec spec = specimen_spec(sc);
    frame_w = spec.width;
    frame_h = spec.height;
    d = random_discs(spec);
    for (std::size_t k = 0; k < d.r.size(); ++k) sys.particles.add(d.x[k], d.y[k], d.r[k], sc.specimen.density);
  }
  sys.params.dt = preparation_dt(sc, sys.particles);
  ContactParams prep = specimen_law(sc);
  prep.mu = sc.preparation.friction;
  prep.alpha = 0.0;
  prep.moment_cohesion = 0.0;
  ContactParams prep_platen = platen_law(sc);
  prep_platen.mu = sc.preparation.friction;
  sys.params.specimen = prep;
  sys.params.boundary = smooth_law(sc);
  sys.params.local_damping = sc.preparation.local_damping;
  sys.walls = frame_walls(frame_w, frame_h, prep_platen, smooth_law(sc));
  if (!file)
    log(fmt("generate: %zu discs placed at random in %.3f m x %.3f m at %.2f x their radii (seed %lld), "
            "time step %.3g s",
            d.r.size(), frame_w, frame_h, sc.preparation.initial_scale, static_cast<long long>(sc.specimen.seed),
            sys.params.dt));

  // radius growth in the rigid frame (walls fixed); a particle file's discs are taken as they are
  const double s0 = file ? 1.0 : sc.preparation.initial_scale;
  const std::int64_t g = file ? 0 : sc.preparation.growth_cycles;
  double r_max = 0;
  for (double r : d.r) r_max = std::max(r_max, r);
  double scale = s0;
  auto set_scale = [&](double s) {
    for (std::size_t k = 0; k < sys.particles.size(); ++k)
      sys.particles.radius[k] = s * d.r[sys.particles.id[k]];
    sys.note_radius_growth((s - scale) * r_max);
    scale = s;
  };
  set_scale(s0);
  const auto tg = Clock::now();
  for (std::int64_t c = 1; c <= g; ++c) {
    set_scale(s0 + (1.0 - s0) * static_cast<double>(c) / static_cast<double>(g));
    compute_forces_checked(sys, "generate", "");
    sys.integrate();
    stop_if_interrupted("generate");
    if (c % 1000 == 0) {
      check_finite(sys, "generate");
      const double secs = std::chrono::duration<double>(Clock::now() - tg).count();
      progress.remaining(static_cast<double>(g - c));
      progress.show("generate", static_cast<double>(c) / static_cast<double>(g), "radius growth",
                    static_cast<double>(c) / secs);
    }
  }
  set_scale(1.0);
  progress.done();

  // compaction with the four rigid walls under servo control
  settle(sys, sc, false, sc.preparation.max_cycles,
         "compact", progress, log);
  {
    const BiaxialMeasures m = measure_biaxial(sys);
    double solid = 0;
    for (std::size_t k = 0; k < sys.particles.size(); ++k)
      solid += M_PI * sys.particles.radius[k] * sys.particles.radius[k];
    log(fmt("compact: frame %.4f m x %.4f m, solid fraction %.4f, coordination %.2f", m.area / m.height,
            m.height, solid / m.area, m.coordination));
  }

  // membranes replace the side walls; Table 1 friction; no rolling resistance while consolidating
  MembraneSpec ms;
  ms.radius = sc.membrane.radius;
  ms.density = sc.membrane.density;
  ms.k_link = sc.membrane.k_link;
  ms.damping_ratio = sc.membrane.damping_ratio;
  ms.local_damping = sc.membrane.local_damping;
  ms.pressure = sc.loading.confining_pressure;
  attach_membranes(sys, ms);
  ContactParams consolidation = specimen_law(sc);
  consolidation.alpha = 0.0;
  consolidation.moment_cohesion = 0.0;
  sys.params.specimen = consolidation;
  ContactParams pl = platen_law(sc);
  pl.alpha = 0.0;
  for (auto w : {wall_bottom, wall_top}) sys.walls[w].law = pl;
  settle(sys, sc, true, sc.preparation.max_cycles, "consolidate", progress, log);
  sys.params.local_damping = 0.0;
  settle(sys, sc, true, sc.preparation.max_cycles, "relax", progress, log);
  for (MembraneChain& m : sys.membranes) m.reset_rest_lengths(sys.particles, true);
  sys.params.dt = sc.time.dt;  // the compression's, as for an assembly from the cache
  log(fmt("reference assembly ready after %llu cycles, %.1f s",
          static_cast<unsigned long long>(sys.cycle),
          std::chrono::duration<double>(Clock::now() - t0).count()));
}

/// The analysis frame of a snapshot (stages/frame_NNNN.bin), beside its particles_NNNN.vtu.
void save_snapshot_frame(const OutputFolder& out, const System& sys, int snapshot, int stage, double cycle,
                         double time, double eps11, double epsv, double ratio, const BiaxialMeasures& m) {
  analysis::Frame f = analysis::capture_frame(sys);
  f.stage = stage;
  f.cycle = cycle, f.time = time, f.eps11 = eps11, f.epsv = epsv, f.ratio = ratio;
  f.sigma11 = m.sigma(1, 1), f.sigma22 = m.sigma(0, 0);
  const std::filesystem::path file = out.path(frame_file_name(snapshot));
  std::filesystem::create_directories(file.parent_path());
  save_frame(file, f);
}

/// reference.json: what kind of specimen the reference assembly is (AssemblyStats, its stresses and
/// size) and how it was made. Measured on a copy after one force pass with the compression's laws:
/// a force pass advances the contact springs, so the run itself must not see it.
void write_reference_json(const OutputFolder& out, const System& sys, const Scene& sc, bool from_cache,
                          double prep_seconds, const fs::path& cached) {
  System probe = sys;
  set_compression_laws(probe, sc);
  probe.invalidate();
  probe.compute_forces();
  const AssemblyStats st = assembly_stats(probe);
  const BiaxialMeasures m = measure_biaxial(probe);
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

/// A fresh run up to the start of compression: the reference assembly (from the cache, or
/// prepared and cached), reference.state, the compression law and platen speed, the tracers.
LoopState start_compression(System& sys, const Scene& sc, const RunOptions& opt, const ParticleFile* file,
                            const std::string& file_hash, const OutputFolder& out, Progress& progress,
                            Log& log) {
  const std::string& bounds = sc.specimen.boundaries;
  const auto t_start = Clock::now();
  // the reference assembly: from the cache, or prepared and cached (biaxial); a box or free
  // specimen from a file starts as it is
  const fs::path cache_dir = reference_cache_dir(sc, opt.out);
  const fs::path cached = cache_dir / reference_cache_name(sc, file_hash);
  bool from_cache = false;
  if (bounds != "biaxial") {
    const auto [w, h] = add_file_discs(sys, *file, sc.specimen.density);
    if (bounds == "box") {
      ContactParams wl = platen_law(sc);
      sys.walls = frame_walls(w, h, wl, wl);
    }
    log(fmt("specimen: %zu discs from %s, %s", file->x.size(), sc.specimen.file.c_str(),
            bounds == "box" ? fmt("in a rigid box %.4f m x %.4f m", w, h).c_str() : "no boundaries"));
  } else if (fs::exists(cached)) {
    try {
      load_state(cached, sys);
      from_cache = true;
      log("reference assembly from the cache: " + cached.string());
    } catch (const std::exception& e) {
      log(std::string("ignoring the cached reference assembly: ") + e.what());
      sys = scene_system(sc);
    }
  }
  if (!from_cache && bounds == "biaxial") {
    prepare_reference(sys, sc, file, progress, log);
    std::error_code ec;
    fs::create_directories(cache_dir, ec);
    try {
      save_state(cached, sys, {});
      log("reference assembly cached: " + cached.string());
    } catch (const std::exception& e) {
      log(std::string("could not cache the reference assembly: ") + e.what());
    }
  }
  const double prep_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  save_state(out.path("reference.state"), sys, {});
  if (bounds == "biaxial") write_reference_json(out, sys, sc, from_cache, prep_seconds, cached);

  const CompressionStart cs = begin_compression(sys, sc);
  LoopState ls;
  ls.h0 = cs.h0;
  ls.a0 = cs.a0;
  ls.platen_speed = cs.platen_speed;
  ls.preparation_cycles = static_cast<std::int64_t>(sys.cycle);
  ls.tracers = static_cast<std::int64_t>(cs.tracers);
  ls.reference_from_cache = from_cache;
  ls.preparation_seconds = prep_seconds;
  log(fmt("compress: H0 = %.5f m, A0 = %.6f m^2, platen speed %.4g m/s each, %lld cycles to eps11 = %g, %zu tracers",
          ls.h0, ls.a0, 0.5 * ls.platen_speed, static_cast<long long>(sc.loading.cycles), sc.loading.axial_strain,
          cs.tracers));
  return ls;
}

/// A resumed run: its checkpoint into sys and the loop variables, after checking that it belongs
/// to this run folder (its scene, its history.csv). Throws InputError; writes nothing.
LoopState resume_state(System& sys, const RunOptions& opt) {
  const fs::path dir = opt.out;
  const fs::path file = dir / "checkpoint.state";
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    if (fs::exists(dir / "final.state", ec))
      throw InputError("--resume " + dir.string() + ": the run is complete (final.state is there, no checkpoint)");
    throw InputError("--resume " + dir.string() + ": no checkpoint.state (the run stopped before its first "
                     "checkpoint in the compression phase); run it again with --force");
  }
  Checkpoint ck;
  try {
    ck = load_checkpoint(file, sys);
  } catch (const std::exception& e) {
    throw InputError(std::string("cannot resume: ") + e.what());
  }
  const auto scene = ck.labels.find("scene");
  if (scene == ck.labels.end())
    throw InputError("cannot resume: checkpoint " + file.string() + " names no scene (not written by mdem run)");
  const std::string changes = scene_changes(opt.scene_text, scene->second);
  if (!changes.empty())
    throw InputError("cannot resume " + dir.string() + ": its scene.toml differs from the scene of the checkpoint: " +
                     changes + " (a run goes on with the scene it started with)");
  LoopState ls;
  try {
    ls = LoopState::from_meta(ck.meta);
  } catch (const std::exception& e) {
    throw InputError("cannot resume from " + file.string() + ": " + e.what());
  }
  const auto hist = ck.labels.find("history");
  if (hist == ck.labels.end() || history_hash(dir / "history.csv", ls.history_bytes) != hist->second)
    throw InputError("cannot resume " + dir.string() + ": history.csv does not begin with the " +
                     std::to_string(ls.history_bytes) + " bytes the checkpoint was written after (edited, "
                     "cut, or the checkpoint of another run)");
  return ls;
}

}  // namespace

int run_scene(const Scene& sc, const RunOptions& opt) {
  const std::string& bounds = sc.specimen.boundaries;
  if (bounds != "biaxial" && sc.specimen.file.empty())
    throw InputError("specimen.boundaries = \"" + bounds + "\" needs a specimen.file (the generator "
                     "builds the biaxial test only)");
  if (opt.prepare_only && bounds != "biaxial")
    throw InputError("mdem prepare: specimen.boundaries = \"" + bounds + "\" has no reference assembly to prepare "
                     "(only \"biaxial\" has)");
  if (sc.run.threads > 0) omp_set_num_threads(static_cast<int>(sc.run.threads));

  // everything that can be checked before writing anything (a resumed run was checked when it
  // started; its discs are in the checkpoint)
  std::unique_ptr<ParticleFile> file;
  std::string file_hash;
  if (!sc.specimen.file.empty() && !opt.resume) {
    file = std::make_unique<ParticleFile>(read_particle_file(sc.specimen.file));
    std::ifstream in(sc.specimen.file, std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    file_hash = hash_hex(bytes.str());
  }
  if (!opt.resume) {
    System probe;
    const std::vector<double>& radii = file ? file->r : sc.specimen.radii;
    for (double r : radii) probe.particles.add(0, 0, r, sc.specimen.density);
    if (bounds == "biaxial") probe.particles.add(0, 0, sc.membrane.radius, sc.membrane.density);
    const ContactParams law = specimen_law(sc);
    const double dt_crit = critical_time_step(law, probe.particles, has_rolling(law),
                                              static_cast<int>(sc.time.critical_coordination));
    std::cout << fmt("time step %.3g s, critical time step %.3g s (ratio %.2f)", sc.time.dt, dt_crit,
                     sc.time.dt / dt_crit)
              << '\n';
    if (sc.time.dt > dt_crit && !sc.time.allow_unstable)
      throw InputError(fmt("time.dt = %.4g s exceeds the critical time step %.4g s; lower it or set "
                           "time.allow_unstable = true",
                           sc.time.dt, dt_crit));
    if (bounds == "biaxial") {
      const double prep_dt = preparation_dt(sc, probe.particles);
      const double prep_crit = preparation_critical_dt(sc, probe.particles);
      std::cout << fmt("preparation time step %.3g s, critical %.3g s (ratio %.2f)", prep_dt, prep_crit,
                       prep_dt / prep_crit)
                << '\n';
      if (prep_dt > prep_crit && !sc.time.allow_unstable)
        throw InputError(fmt("preparation.dt = %.4g s exceeds the preparation's critical time step %.4g s (no "
                             "rolling resistance); lower it or set time.allow_unstable = true",
                             sc.preparation.dt, prep_crit));
    }
  }
  System sys = scene_system(sc);
  Checkpointer checkpoints(opt.out, sc.output.checkpoint_every, opt.scene_text);
  LoopState ls;
  if (opt.resume) {
    ls = resume_state(sys, opt);  // refuses a bad checkpoint before anything is written
    checkpoints.set_last_cycle(ls.cycle);
  }
  OutputFolder out = opt.resume ? OutputFolder::existing(opt.out) : OutputFolder(opt.out, opt.force);

  Log log;
  log.file.open(out.path("log.txt"), opt.resume ? std::ios::app : std::ios::trunc);
  Progress progress(opt.progress);
  if (!opt.resume) out.write_text("scene.toml", opt.scene_text);
  log(fmt("mdem: %lld discs, alpha = %g, %d threads, kernel %s",
          static_cast<long long>(opt.resume ? sys.particles.size()
                                            : file ? file->x.size() : static_cast<std::size_t>(sc.specimen.count)),
          sc.contact.alpha, omp_get_max_threads(), sc.run.kernel.c_str()));
  const auto t_start = Clock::now();
  if (!opt.resume) ls = start_compression(sys, sc, opt, file.get(), file_hash, out, progress, log);
  if (opt.prepare_only) {  // mdem prepare: the reference assembly is cached and in the folder
    std::ostringstream js;
    js << toml::json_formatter{toml::table{{"reference", read_flat_json(out.path("reference.json"))},
                                           {"scene", toml::parse(opt.scene_text)}}}
       << '\n';
    out.write_text("summary.json", js.str());
    log(fmt("prepare: the reference assembly is in %s (and the cache)", out.path("reference.state").c_str()));
    return 0;
  }

  // compression: the scene's law, platens at constant speed
  set_compression_laws(sys, sc);
  const bool platens = sys.walls.size() >= 2;  // "none": the discs alone, nothing is loaded
  const double h0 = ls.h0;
  const double a0 = ls.a0;
  const double p0 = sc.loading.confining_pressure;
  const std::int64_t cycles = sc.loading.cycles;
  const double v = ls.platen_speed;
  const bool from_cache = ls.reference_from_cache;
  const double prep_seconds = ls.preparation_seconds;
  const auto n_tracers = static_cast<std::size_t>(ls.tracers);
  if (opt.resume) {
    log(fmt("resume: from the checkpoint after compression cycle %lld of %lld (%s)",
            static_cast<long long>(ls.cycle), static_cast<long long>(cycles),
            checkpoints.file().c_str()));
    // history.csv and the .pvd series back to the checkpoint (resume_state checked the rows)
    fs::resize_file(out.path("history.csv"), static_cast<std::uintmax_t>(ls.history_bytes));
  }

  History history(out.path("history.csv"), opt.resume);
  Snapshots snaps(out, sc.output.contacts);
  if (opt.resume) snaps.resume(ls.snapshots, ls.last_snapshot_time);
  auto next_stage = static_cast<std::size_t>(ls.next_stage);
  const auto c0 = static_cast<std::uint64_t>(ls.preparation_cycles);
  int snapshot = static_cast<int>(ls.snapshots);  // number of the next snapshot (particles_NNNN.vtu, stages/frame_NNNN.bin)
  const auto t_comp = Clock::now();
  double peak_ratio = ls.peak_ratio, eps_at_peak = ls.eps_at_peak, max_membrane_share = ls.max_membrane_share;
  double peak_boundary = ls.peak_boundary_ratio, eps_at_boundary_peak = ls.eps_at_boundary_peak;
  BiaxialMeasures last{};
  // the loop variables as they are once `done` compression cycles are done: a checkpoint's
  auto loop_state = [&](std::int64_t done) {
    LoopState s = ls;
    s.cycle = done;
    s.next_stage = static_cast<std::int64_t>(next_stage);
    s.peak_ratio = peak_ratio;
    s.eps_at_peak = eps_at_peak;
    s.peak_boundary_ratio = peak_boundary;
    s.eps_at_boundary_peak = eps_at_boundary_peak;
    s.max_membrane_share = max_membrane_share;
    s.snapshots = snaps.count();
    s.last_snapshot_time = snaps.last_time();
    s.history_bytes = history.bytes();
    return s;
  };
  const std::int64_t c_start = ls.cycle;
  // loading.mode = "step_relax": the platens close by step_strain h0 at the constant-rate speed,
  // then hold until the unbalanced-force ratio is below relax_tolerance (checked every
  // relax_check cycles, at most relax_max_cycles), step after step; a history row, and a stage
  // snapshot where one is due, at the end of every hold (and at the reference assembly)
  const bool steps = platens && sc.loading.mode == "step_relax";
  const std::int64_t n_steps =
      steps ? static_cast<std::int64_t>(std::llround(sc.loading.axial_strain / sc.loading.step_strain)) : 0;
  std::int64_t step = ls.step, hold_cycles = ls.hold_cycles, holds_at_max = ls.holds_at_max;
  bool holding = ls.holding;
  auto closing = [&] { return h0 - specimen_height(sys); };  // m, platen displacement so far
  auto step_target = [&](std::int64_t k) {  // m, the closing at the end of step k
    return k >= n_steps ? sc.loading.axial_strain * h0 : static_cast<double>(k) * sc.loading.step_strain * h0;
  };
  auto set_platen_speed = [&](double v_closing) {  // m/s, the two platens together
    sys.walls[wall_bottom].wall.vy = 0.5 * v_closing;
    sys.walls[wall_top].wall.vy = -0.5 * v_closing;
  };
  std::int64_t cycles_done = c_start;
  // constant rate: a stage snapshot is due at cycle c (eps11 from the walls, which the force pass
  // does not move)
  auto stage_due = [&](std::int64_t c, double eps11) {
    return platens ? next_stage < sc.output.stages.size() &&
                         eps11 >= sc.output.stages[next_stage] - 0.5 * v / h0 * sc.time.dt
                   : (c == 0 || c == cycles);
  };
  auto where = [&](std::int64_t c) { return fmt(" (compression cycle %lld)", static_cast<long long>(c)) + checkpoints.kept(); };
  auto end_of_cycle = [&](std::int64_t c) {
    if (opt.after_cycle) opt.after_cycle(sys, c + 1);
    if (checkpoints.due(c + 1)) {
      LoopState s = loop_state(c + 1);
      s.step = step;
      s.holding = holding;
      s.hold_cycles = hold_cycles;
      s.holds_at_max = holds_at_max;
      checkpoints.save(sys, s);
    }
  };
  for (std::int64_t c = c_start;; ++c) {
    // a constant-rate cycle that records nothing and is not the last: nothing reads its forces
    // before its leapfrog, so it runs as one System::step (one pass over the discs)
    if (!steps && c < cycles && c % sc.output.record_every != 0 &&
        !(sc.output.every > 0 && c > 0 && c % sc.output.every == 0) &&
        !stage_due(c, platens ? (h0 - specimen_height(sys)) / h0 : 0.0)) {
      step_checked(sys, "compress", [&] { return where(c); });
      cycles_done = c;
      end_of_cycle(c);
      continue;
    }
    compute_forces_checked(sys, "compress", where(c));
    const double eps11 = platens ? (h0 - specimen_height(sys)) / h0 : 0.0;
    bool stage = false, record = false, finished = false;
    std::optional<BiaxialMeasures> measured;
    if (!steps) {
      stage = stage_due(c, eps11);
      record = c % sc.output.record_every == 0 || c == cycles || stage;
      finished = c >= cycles;
    } else {
      bool relaxed = c == 0;  // the reference assembly is in equilibrium
      if (!holding && c > 0 && closing() >= step_target(step) * (1.0 - 1e-12)) {
        holding = true;  // the step is loaded: hold the platens
        hold_cycles = 0;
        set_platen_speed(0.0);
      } else if (holding) {
        ++hold_cycles;
        if (hold_cycles % sc.loading.relax_check == 0 || hold_cycles >= sc.loading.relax_max_cycles) {
          measured = measure_biaxial(sys);
          relaxed = measured->unbalanced_ratio < sc.loading.relax_tolerance ||
                    hold_cycles >= sc.loading.relax_max_cycles;
          if (relaxed && !(measured->unbalanced_ratio < sc.loading.relax_tolerance)) ++holds_at_max;
        }
      }
      if (relaxed) {
        record = true;
        stage = next_stage < sc.output.stages.size() && eps11 >= sc.output.stages[next_stage] - 1e-9;
        finished = step >= n_steps;
        if (!finished) {  // the next step
          ++step;
          holding = false;
          set_platen_speed(v);
        }
      }
    }
    const bool extra = sc.output.every > 0 && c > 0 && c % sc.output.every == 0;
    if (record || extra) {
      check_finite(sys, "compress", fmt(" (compression cycle %lld, eps11 = %.4f)", static_cast<long long>(c), eps11) +
                                        checkpoints.kept());
      const BiaxialMeasures m = measured ? *measured : measure_biaxial(sys);
      last = m;
      const double epsv = (a0 - m.area) / a0;
      const double ratio = m.sigma(0, 0) != 0.0 ? m.sigma(1, 1) / m.sigma(0, 0) : 0.0;
      if (!std::isfinite(m.sigma.sum()) || !std::isfinite(m.kinetic_energy))
        throw NonFiniteError(fmt("a stress or the kinetic energy is not finite at cycle %llu (eps11 = %.4f)",
                                 static_cast<unsigned long long>(sys.cycle), eps11) + checkpoints.kept());
      const std::int64_t esc = escaped_disc(sys);
      if (esc >= 0) {
        // keep the evidence: the state and a snapshot of the moment it was found
        save_state(out.path("failed.state"), sys, {});
        snaps.write(sys, m, static_cast<double>(sys.cycle - c0), 0.0, eps11, epsv, ratio);
      }
      if (esc >= 0)
        throw std::runtime_error(fmt("disc %lld escaped the specimen at cycle %llu (eps11 = %.4f, at x = %.5f m, y = %.5f m)",
                                     static_cast<long long>(esc), static_cast<unsigned long long>(sys.cycle), eps11,
                                     sys.particles.x[sys.particles.index_of[static_cast<std::size_t>(esc)]],
                                     sys.particles.y[sys.particles.index_of[static_cast<std::size_t>(esc)]]));
      if (ratio > peak_ratio) {
        peak_ratio = ratio;
        eps_at_peak = eps11;
      }
      const double total_load = m.platen_load + m.membrane_load;
      const double share = total_load > 0 ? std::abs(m.membrane_load) / total_load : 0.0;
      // the axial stress the platens apply to the specimen over the pressure the membranes apply
      const double boundary_ratio = platens ? m.platen_stress / p0 : 0.0;
      if (boundary_ratio > peak_boundary) {
        peak_boundary = boundary_ratio;
        eps_at_boundary_peak = eps11;
      }
      max_membrane_share = std::max(max_membrane_share, share);
      const double t = static_cast<double>(sys.cycle - c0) * sc.time.dt;
      if (record)
        history.row({static_cast<double>(sys.cycle - c0), t, eps11, epsv, m.sigma(1, 1), m.sigma(0, 0),
                     m.sigma(1, 0), m.sigma(0, 1), ratio, m.platen_stress, boundary_ratio, m.couple(0), m.couple(1),
                     m.coordination, m.sliding_fraction, m.rolling_slip_fraction, m.kinetic_energy,
                     m.unbalanced_ratio, share, m.area, m.height});
      if (stage || extra) {
        snaps.write(sys, m, static_cast<double>(sys.cycle - c0), t, eps11, epsv, ratio);
        save_snapshot_frame(out, sys, snapshot++, stage ? static_cast<int>(next_stage) : -1,
                            static_cast<double>(sys.cycle - c0), t, eps11, epsv, ratio, m);
        if (stage) ++next_stage;
      }
      const double secs = std::chrono::duration<double>(Clock::now() - t_comp).count();
      const double fraction = steps ? static_cast<double>(step) / static_cast<double>(n_steps)
                                    : static_cast<double>(c) / static_cast<double>(cycles);
      progress.remaining(steps ? static_cast<double>(n_steps - step) / std::max<double>(step, 1) * static_cast<double>(c)
                               : static_cast<double>(cycles - c));
      progress.show("compress", fraction, fmt("eps11 %.4f  s11/s22 %.3f  epsv %+.4f", eps11, ratio, epsv),
                    static_cast<double>(c - c_start) / std::max(secs, 1e-9));
    }
    cycles_done = c;
    if (finished) break;
    if (steps && !holding) {  // land the step's last cycle exactly on its target
      const double remaining = step_target(step) - closing();
      set_platen_speed(std::min(v, std::max(remaining, 0.0) / sc.time.dt));
    }
    sys.integrate();
    end_of_cycle(c);
  }
  progress.done();
  const double comp_seconds = std::chrono::duration<double>(Clock::now() - t_comp).count();
  const double wall_seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  save_state(out.path("final.state"), sys, {});

  // the paper's section 4 measures from the stage frames
  std::optional<AnalysisResult> an;
  if (sc.analysis.enabled && platens) {
    const auto t_an = Clock::now();
    an = analyse_run(out.dir(), sc.analysis, [&](const std::string& line) { log(line); });
    log(fmt("analysis: %.1f s", std::chrono::duration<double>(Clock::now() - t_an).count()));
  }

  std::size_t n_inner = 0;
  for (std::size_t k = 0; k < sys.particles.size(); ++k) n_inner += sys.particles.is_inner(k) ? 1 : 0;
  toml::table summary{
      {"particles", static_cast<std::int64_t>(n_inner)},
      {"membrane_discs", static_cast<std::int64_t>(sys.particles.size() - n_inner)},
      {"cycles", static_cast<std::int64_t>(cycles_done)},
      {"preparation_cycles", static_cast<std::int64_t>(c0)},
      {"reference_from_cache", from_cache},
      {"peak_stress_ratio", peak_ratio},
      {"eps11_at_peak", eps_at_peak},
      {"peak_boundary_ratio", peak_boundary},
      {"eps11_at_boundary_peak", eps_at_boundary_peak},
      {"final_boundary_ratio", platens ? last.platen_stress / p0 : 0.0},
      {"final_stress_ratio", last.sigma(1, 1) / last.sigma(0, 0)},
      {"final_epsv", (a0 - last.area) / a0},
      {"membrane_load_share_max", max_membrane_share},
      {"wall_seconds", wall_seconds},
      {"preparation_seconds", prep_seconds},
      {"compression_seconds", comp_seconds},
      {"cycles_per_second", static_cast<double>(cycles_done - c_start) / comp_seconds},
      {"resumed_after_cycle", c_start},
      {"threads", omp_get_max_threads()},
      {"initial_height_m", h0},
      {"initial_area_m2", a0},
      {"confining_pressure_pa", p0},
      {"alpha", sc.contact.alpha},
      {"tracers", static_cast<std::int64_t>(n_tracers)},
      {"rebuilds", static_cast<std::int64_t>(sys.rebuilds)},
  };
  if (steps) {
    summary.insert("loading_steps", n_steps);
    summary.insert("holds_at_max_cycles", holds_at_max);
    log(fmt("compress: %lld steps of eps11 = %g in %lld cycles (%lld of platen motion); %lld holds ended at "
            "loading.relax_max_cycles",
            static_cast<long long>(n_steps), sc.loading.step_strain, static_cast<long long>(cycles_done),
            static_cast<long long>(cycles), static_cast<long long>(holds_at_max)));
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
  log(fmt("done: peak stress ratio %.4f at eps11 = %.4f (boundary ratio %.4f at %.4f); membrane load share "
          "<= %.3f %%; %.1f s (%.0f compression cycles/s)",
          peak_ratio, eps_at_peak, peak_boundary, eps_at_boundary_peak, 100 * max_membrane_share, wall_seconds,
          static_cast<double>(cycles_done - c_start) / comp_seconds));
  // the run is complete: its checkpoint is of no more use
  std::error_code ec;
  fs::remove(checkpoints.file(), ec);
  return 0;
}

}  // namespace mdem
