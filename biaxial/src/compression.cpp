#include "mdem/biaxial/compression.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "mdem/biaxial/measures.hpp"
#include "mdem/biaxial/failures.hpp"
#include "mdem/biaxial/laws.hpp"
#include "mdem/biaxial/platens.hpp"
#include "mdem/format.hpp"

namespace mdem {

std::size_t flag_tracers(System& sys, double spacing, double half_width) {
  Particles& p = sys.particles;
  double xmin = 1e300, xmax = -1e300;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.is_inner(k)) {
      xmin = std::min(xmin, p.x[k]);
      xmax = std::max(xmax, p.x[k]);
    }
  const double xc = 0.5 * (xmin + xmax);
  const auto box = inner_box(p);
  const double yc = sys.walls.size() >= 2
                        ? 0.5 * (sys.walls[wall_bottom].wall.py + sys.walls[wall_top].wall.py)
                        : 0.5 * (box[2] + box[3]);
  std::size_t n = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.tracer[k] = 0;
    if (!p.is_inner(k)) continue;
    const double dx = std::remainder(p.x[k] - xc, spacing), dy = std::remainder(p.y[k] - yc, spacing);
    if (std::abs(dx) <= half_width || std::abs(dy) <= half_width) {
      p.tracer[k] = 1;
      ++n;
    }
  }
  return n;
}

ReferenceDescription describe_reference(const System& sys, const Scene& sc) {
  System probe = sys;
  set_compression_laws(probe, sc);
  probe.invalidate();
  probe.compute_forces();
  return {assembly_stats(probe), measure_biaxial(probe)};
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

CompressionState compression_state(const System& sys, const CompressionStart& cs) {
  CompressionState s;
  s.h0 = cs.h0;
  s.a0 = cs.a0;
  s.platen_speed = cs.platen_speed;
  s.preparation_cycles = static_cast<std::int64_t>(sys.cycle);
  s.tracers = static_cast<std::int64_t>(cs.tracers);
  return s;
}

namespace {

using Clock = std::chrono::steady_clock;

LoadingState loading_state(const CompressionState& s) { return {s.step, s.holding, s.hold_cycles, s.holds_at_max}; }

void set_loading_state(CompressionState& s, const LoadingState& l) {
  s.step = l.step;
  s.holding = l.holding;
  s.hold_cycles = l.hold_cycles;
  s.holds_at_max = l.holds_at_max;
}

/// The record of a compression cycle (after its force pass, at eps11): the measures (m), the
/// strains and ratios; fails when a stress is not finite or a disc escaped (after telling obs).
Record measure_cycle(const System& sys, const Scene& sc, const CompressionState& s, bool platens, double eps11,
                     const BiaxialMeasures& m, RunObserver& obs) {
  // the system's cycle counts the preparation's too; the compression's own, history.csv's
  const auto cycle = static_cast<unsigned long long>(sys.cycle);
  const auto compression_cycle =
      static_cast<unsigned long long>(sys.cycle - static_cast<std::uint64_t>(s.preparation_cycles));
  Record r;
  r.m = m;
  r.cycle = static_cast<double>(compression_cycle);
  r.eps11 = eps11;
  r.epsv = (s.a0 - m.area) / s.a0;
  r.ratio = m.sigma(0, 0) != 0.0 ? m.sigma(1, 1) / m.sigma(0, 0) : 0.0;
  if (!std::isfinite(m.sigma.sum()) || !std::isfinite(m.kinetic_energy))
    throw NonFiniteError(format("a stress or the kinetic energy is not finite at cycle %llu (compression cycle %llu, "
                                "eps11 = %.4f)", cycle, compression_cycle, eps11) +
                         obs.failure_note());
  if (const std::int64_t esc = find_escaped(sys); esc >= 0) {
    obs.escaped(sys, r);  // keep the evidence: the state and a snapshot of the moment it was found
    const std::uint32_t k = sys.particles.index_of[static_cast<std::size_t>(esc)];
    throw std::runtime_error(format("disc %lld escaped the specimen at cycle %llu (compression cycle %llu, eps11 = "
                                    "%.4f, at x = %.5f m, y = %.5f m)",
                                    static_cast<long long>(esc), cycle, compression_cycle, eps11, sys.particles.x[k],
                                    sys.particles.y[k]));
  }
  const double total_load = m.platen_load + m.membrane_load;
  r.membrane_share = total_load > 0 ? std::abs(m.membrane_load) / total_load : 0.0;
  // the axial stress the platens apply to the specimen over the pressure the membranes apply
  r.boundary_ratio = platens ? m.platen_stress / sc.loading.confining_pressure : 0.0;
  r.time = static_cast<double>(compression_cycle) * sc.time.dt;
  return r;
}

/// The peaks and the largest membrane share so far, with the record r.
void track_peaks(CompressionState& s, const Record& r) {
  if (r.ratio > s.peak_ratio) {
    s.peak_ratio = r.ratio;
    s.eps_at_peak = r.eps11;
  }
  if (r.boundary_ratio > s.peak_boundary_ratio) {
    s.peak_boundary_ratio = r.boundary_ratio;
    s.eps_at_boundary_peak = r.eps11;
  }
  s.max_membrane_share = std::max(s.max_membrane_share, r.membrane_share);
}

}  // namespace

CompressionResult run_compression(System& sys, const Scene& sc, CompressionState& s, RunObserver& obs) {
  const bool platens = sys.walls.size() >= 2;  // "none": the discs alone, nothing is loaded
  const double h0 = s.h0;
  Loading loading(sc, platens, h0, s.platen_speed, loading_state(s));
  CompressionResult res;
  res.steps = loading.n_steps();
  const std::int64_t c_start = s.cycle;
  const auto t_comp = Clock::now();
  const double rebuild_s0 = sys.rebuild_seconds;
  const std::uint64_t rebuilds0 = sys.rebuilds, speed_checked0 = sys.speed_checked;
  auto next_stage = static_cast<std::size_t>(s.next_stage);
  res.cycles = c_start;
  const auto where = [&](std::int64_t c) {
    return format(" (compression cycle %lld)", static_cast<long long>(c)) + obs.failure_note();
  };
  for (std::int64_t c = c_start;; ++c) {
    const bool extra = sc.output.every > 0 && c > 0 && c % sc.output.every == 0;
    // a cycle that nothing reads the forces of before its integration (constant rate, not a row,
    // a snapshot or the last cycle) runs as one System::step: one pass over the discs, the same bits
    if (!extra && loading.nothing_due(c, platens ? (h0 - specimen_height(sys)) / h0 : 0.0, next_stage)) {
      step_checked(sys, "compress", [&] { return where(c); });
      res.cycles = c;
      s.cycle = c + 1;
      obs.after_cycle(sys, s);
      continue;
    }
    const auto tm = Clock::now();
    compute_forces_checked(sys, "compress", [&] { return where(c); });
    const double eps11 = platens ? (h0 - specimen_height(sys)) / h0 : 0.0;
    CycleEvents e = loading.after_forces(sys, c, eps11, next_stage);
    if (e.record || extra) {
      check_finite(sys, "compress", format(" (compression cycle %lld, eps11 = %.4f)", static_cast<long long>(c), eps11) +
                                        obs.failure_note());
      const Record r = measure_cycle(sys, sc, s, platens, eps11, e.measured ? *e.measured : measure_biaxial(sys), obs);
      res.last = r.m;
      track_peaks(s, r);
      if (e.record) obs.record(sys, r);
      if (e.stage || extra) {
        const auto ts = Clock::now();
        obs.snapshot(sys, r, e.stage ? static_cast<int>(next_stage) : -1);
        res.snapshot_seconds += std::chrono::duration<double>(Clock::now() - ts).count();
        if (e.stage) ++next_stage;
      }
      s.next_stage = static_cast<std::int64_t>(next_stage);
      const double secs = std::chrono::duration<double>(Clock::now() - t_comp).count();
      obs.progress("compress", loading.fraction(c), loading.remaining(c),
                   format("eps11 %.4f  s11/s22 %.3f  epsv %+.4f", eps11, r.ratio, r.epsv),
                   static_cast<double>(c - c_start) / std::max(secs, 1e-9));
    }
    res.cycles = c;
    res.measured_seconds += std::chrono::duration<double>(Clock::now() - tm).count();
    if (e.finished) break;
    loading.before_integrate(sys);
    sys.integrate();
    s.cycle = c + 1;
    set_loading_state(s, loading.state());
    obs.after_cycle(sys, s);
  }
  s.cycle = res.cycles;
  set_loading_state(s, loading.state());
  res.rebuild_seconds = sys.rebuild_seconds - rebuild_s0;
  res.rebuilds = sys.rebuilds - rebuilds0;
  res.speed_checked = sys.speed_checked - speed_checked0;
  obs.phase_done();
  return res;
}

}  // namespace mdem
