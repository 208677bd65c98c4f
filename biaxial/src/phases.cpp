#include "mdem/biaxial/phases.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mdem/biaxial/failures.hpp"
#include "mdem/biaxial/laws.hpp"
#include "mdem/biaxial/measures.hpp"
#include "mdem/biaxial/membranes.hpp"
#include "mdem/biaxial/platens.hpp"
#include "mdem/biaxial/servo.hpp"
#include "mdem/format.hpp"

namespace mdem {

namespace {
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void stop_walls(System& sys) {
  for (auto& w : sys.walls) w.wall.vx = w.wall.vy = 0.0;
}
}  // namespace

const char* phase_name(int phase) {
  static const char* const names[] = {"generate", "compact", "consolidate", "relax"};
  return phase >= 0 && phase < 4 ? names[phase] : "?";
}

int phase_index(const std::string& name) {
  for (int k = 0; k < 4; ++k)
    if (name == phase_name(k)) return k;
  return -1;
}

bool settle(System& sys, const Scene& sc, bool membranes, std::int64_t max_cycles, int phase_id, RunObserver& obs,
            const PreparationState* from) {
  const std::string phase = phase_name(phase_id);
  const double p0 = sc.loading.confining_pressure;
  const Equilibrium criterion = equilibrium_criterion(sc, membranes);
  // the servo acts on the boundary loads every cycle; with membranes its target is corrected at
  // each check (corrected_target)
  PreparationState st;
  st.phase = phase_id;
  st.target = p0;
  if (from) st = *from;
  std::int64_t& ok = st.stable;
  double& target = st.target;
  const std::int64_t c0 = st.cycle;
  const auto t0 = Clock::now();
  const auto servo = [&] {
    servo_walls(sys, !membranes, target, sc.preparation.servo_gain, sc.preparation.max_wall_speed);
  };
  for (std::int64_t c = c0 + 1; c <= max_cycles; ++c) {
    if (c % sc.preparation.check_every != 0) {
      // a cycle that measures nothing: one pass (System::step), the servo between its force pass
      // and its moves, as below
      step_checked(sys, phase, [] { return std::string(); }, servo);
      st.cycle = c;
      obs.after_preparation_cycle(sys, st);
      continue;
    }
    compute_forces_checked(sys, phase, [] { return std::string(); });
    servo();
    check_finite(sys, phase);
    const BiaxialMeasures m = measure_biaxial(sys);
    if (membranes) {
      reset_membrane_rest_lengths(sys);  // the membrane shrinks with the specimen without storing stress
      calibrate_membrane_offsets(sys);
      target = corrected_target(target, p0, m);
    }
    ok = criterion.holds(m, p0) ? ok + 1 : 0;
    obs.progress(phase, static_cast<double>(c) / static_cast<double>(max_cycles), static_cast<double>(max_cycles - c),
                 format("s11/p0 %.4f s22/p0 %.4f platen/p0 %.4f unbal %.1e", m.sigma(1, 1) / p0,
                        m.sigma(0, 0) / p0, m.platen_stress / p0, m.unbalanced_ratio),
                 static_cast<double>(c - c0) / std::max(seconds_since(t0), 1e-9));
    if (!std::isfinite(m.sigma.sum()))
      throw std::runtime_error(format("%s: a stress is not finite at cycle %llu", phase.c_str(),
                                      static_cast<unsigned long long>(sys.cycle)));
    if (const std::int64_t esc = find_escaped(sys); esc >= 0) {
      const std::uint32_t k = sys.particles.index_of[static_cast<std::size_t>(esc)];
      throw std::runtime_error(format("%s: disc %lld escaped the specimen at cycle %llu (at x = %.5f m, y = %.5f m)",
                                      phase.c_str(), static_cast<long long>(esc),
                                      static_cast<unsigned long long>(sys.cycle), sys.particles.x[k],
                                      sys.particles.y[k]));
    }
    if (ok >= sc.preparation.stable_checks) {
      obs.phase_done();
      obs.log(format("%s: equilibrium after %lld cycles: sigma11/p0 = %.5f, sigma22/p0 = %.5f, "
                     "platen/p0 = %.5f, unbalanced = %.2e",
                     phase.c_str(), static_cast<long long>(c), m.sigma(1, 1) / p0, m.sigma(0, 0) / p0,
                     m.platen_stress / p0, m.unbalanced_ratio));
      stop_walls(sys);
      return true;
    }
    sys.integrate();
    st.cycle = c;
    obs.after_preparation_cycle(sys, st);
  }
  obs.phase_done();
  const BiaxialMeasures m = measure_biaxial(sys);
  obs.log(format("%s: no equilibrium within %lld cycles (sigma11/p0 = %.5f, sigma22/p0 = %.5f, "
                 "unbalanced = %.2e); continuing from this state",
                 phase.c_str(), static_cast<long long>(max_cycles), m.sigma(1, 1) / p0, m.sigma(0, 0) / p0,
                 m.unbalanced_ratio));
  stop_walls(sys);
  return false;
}

void generate(System& sys, const Scene& sc, const DiscSet* given, RunObserver& obs, const PreparationState* from) {
  DiscSet d;
  if (from) {
    // resumed in the growth: sys is the checkpoint's (discs, walls, laws, time step); the full
    // radii are the generator's, drawn again from the seed (a particle file's discs do not grow)
    d.r = given ? given->r : random_discs(specimen_spec(sc)).r;
  } else {
    Box frame;  // the generation frame [0, w] x [0, h], or a file's discs' bounding box
    if (given) {
      frame = add_discs(sys, *given, sc.specimen.density);
      d.r = given->r;
      obs.log(format("specimen: %zu discs from %s at their coordinates, frame [%.6g, %.6g] m x [%.6g, %.6g] m "
                     "(their bounding box)",
                     d.r.size(), sc.specimen.file.c_str(), frame.x0, frame.x1, frame.y0, frame.y1));
    } else {
      const SpecimenSpec spec = specimen_spec(sc);
      frame = Box{0.0, 0.0, spec.width, spec.height};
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
    prep_platen.alpha = 0.0;  // the reference assembly serves every alpha, the platens' too
    sys.params.specimen = prep;
    sys.params.boundary = smooth_law(sc);
    sys.params.local_damping = sc.preparation.local_damping;
    sys.walls = frame_walls(frame.x0, frame.y0, frame.x1, frame.y1, prep_platen, smooth_law(sc));
    if (!given)
      obs.log(format("generate: %zu discs placed at random in %.3f m x %.3f m at %.2f x their radii (seed %lld), "
                     "time step %.3g s",
                     d.r.size(), frame.width(), frame.height(), sc.preparation.initial_scale,
                     static_cast<long long>(sc.specimen.seed), sys.params.dt));
  }

  // radius growth in the rigid frame (walls fixed); a particle file's discs are taken as they are
  const double s0 = given ? 1.0 : sc.preparation.initial_scale;
  const std::int64_t g = given ? 0 : sc.preparation.growth_cycles;
  double r_max = 0;
  for (double r : d.r) r_max = std::max(r_max, r);
  auto scale_at = [&](std::int64_t c) { return s0 + (1.0 - s0) * static_cast<double>(c) / static_cast<double>(g); };
  double scale = s0;
  auto set_scale = [&](double s) {
    for (std::size_t k = 0; k < sys.particles.size(); ++k) sys.particles.radius[k] = s * d.r[sys.particles.id[k]];
    sys.note_radius_growth((s - scale) * r_max);
    scale = s;
  };
  PreparationState st;
  st.phase = PreparationState::generate;
  if (from) {
    st = *from;
    scale = scale_at(st.cycle);  // the radii are the checkpoint's, and so is the growth noted since the rebuild
  } else {
    set_scale(s0);
  }
  const std::int64_t c0 = st.cycle;
  const auto tg = Clock::now();
  for (std::int64_t c = c0 + 1; c <= g; ++c) {
    set_scale(scale_at(c));
    step_checked(sys, "generate", [] { return std::string(); });
    st.cycle = c;
    obs.after_preparation_cycle(sys, st);
    if (c % 1000 == 0) {
      check_finite(sys, "generate");
      obs.progress("generate", static_cast<double>(c) / static_cast<double>(g), static_cast<double>(g - c),
                   "radius growth", static_cast<double>(c - c0) / seconds_since(tg));
    }
  }
  set_scale(1.0);
  obs.phase_done();
}

void compact(System& sys, const Scene& sc, RunObserver& obs, const PreparationState* from) {
  // the four rigid walls under servo control
  settle(sys, sc, false, sc.preparation.max_cycles, PreparationState::compact, obs, from);
  const BiaxialMeasures m = measure_biaxial(sys);
  double solid = 0;
  for (std::size_t k = 0; k < sys.particles.size(); ++k)
    solid += M_PI * sys.particles.radius[k] * sys.particles.radius[k];
  obs.log(format("compact: frame %.4f m x %.4f m, solid fraction %.4f, coordination %.2f", m.area / m.height,
                 m.height, solid / m.area, m.coordination));
}

void consolidate(System& sys, const Scene& sc, RunObserver& obs, const PreparationState* from) {
  if (!from) {
    // membranes replace the side walls; Table 1 friction; no rolling resistance while consolidating
    attach_membranes(sys, membrane_spec(sc));
    ContactParams consolidation = specimen_law(sc);
    consolidation.alpha = 0.0;
    consolidation.moment_cohesion = 0.0;
    sys.params.specimen = consolidation;
    ContactParams pl = platen_law(sc);
    pl.alpha = 0.0;
    for (auto w : {wall_bottom, wall_top}) sys.walls[w].law = pl;
  }
  settle(sys, sc, true, sc.preparation.max_cycles, PreparationState::consolidate, obs, from);
}

void relax(System& sys, const Scene& sc, RunObserver& obs, const PreparationState* from) {
  sys.params.local_damping = 0.0;
  settle(sys, sc, true, sc.preparation.max_cycles, PreparationState::relax, obs, from);
  reset_membrane_rest_lengths(sys);
  sys.params.dt = sc.time.dt;  // the compression's, as for an assembly from the cache
}

void prepare_reference(System& sys, const Scene& sc, const DiscSet* given, RunObserver& obs,
                       const PreparationState* from) {
  const auto t0 = Clock::now();
  const int first = from ? from->phase : PreparationState::generate;
  auto at = [&](int phase) { return from && phase == first ? from : nullptr; };
  if (first <= PreparationState::generate) generate(sys, sc, given, obs, at(PreparationState::generate));
  if (first <= PreparationState::compact) compact(sys, sc, obs, at(PreparationState::compact));
  if (first <= PreparationState::consolidate) consolidate(sys, sc, obs, at(PreparationState::consolidate));
  relax(sys, sc, obs, at(PreparationState::relax));
  obs.log(format("reference assembly ready after %llu cycles, %.1f s%s", static_cast<unsigned long long>(sys.cycle),
                 seconds_since(t0), from ? " (since the resume)" : ""));
}

}  // namespace mdem
