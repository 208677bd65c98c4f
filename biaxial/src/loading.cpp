#include "mdem/biaxial/loading.hpp"

#include <algorithm>
#include <cmath>

#include "mdem/biaxial/platens.hpp"

namespace mdem {

bool stage_reached(double eps11, double stage, double platen_speed, double h0, double dt) {
  return eps11 >= stage - 0.5 * platen_speed / h0 * dt;
}

Loading::Loading(const Scene& sc, bool platens, double h0, double v, const LoadingState& st)
    : sc_(sc),
      platens_(platens),
      steps_(platens && sc.loading.mode == "step_relax"),
      h0_(h0),
      v_(v),
      n_steps_(steps_ ? static_cast<std::int64_t>(std::llround(sc.loading.axial_strain / sc.loading.step_strain)) : 0),
      st_(st) {}

double Loading::closing(const System& sys) const { return h0_ - specimen_height(sys); }

double Loading::step_target(std::int64_t k) const {
  return k >= n_steps_ ? sc_.loading.axial_strain * h0_ : static_cast<double>(k) * sc_.loading.step_strain * h0_;
}

void Loading::set_platen_speed(System& sys, double v_closing) const {
  sys.walls[wall_bottom].wall.vy = 0.5 * v_closing;
  sys.walls[wall_top].wall.vy = -0.5 * v_closing;
}

bool Loading::nothing_due(std::int64_t c, double eps11, std::size_t next_stage) const {
  if (steps_) return false;
  const auto& stages = sc_.output.stages;
  const bool stage = platens_ ? next_stage < stages.size() && stage_reached(eps11, stages[next_stage], v_, h0_, sc_.time.dt)
                              : (c == 0 || c == sc_.loading.cycles);
  return c < sc_.loading.cycles && c % sc_.output.record_every != 0 && !stage;
}

CycleEvents Loading::after_forces(System& sys, std::int64_t c, double eps11, std::size_t next_stage) {
  const auto& stages = sc_.output.stages;
  const std::int64_t cycles = sc_.loading.cycles;
  CycleEvents e;
  if (!steps_) {
    e.stage = platens_ ? next_stage < stages.size() && stage_reached(eps11, stages[next_stage], v_, h0_, sc_.time.dt)
                       : (c == 0 || c == cycles);
    e.record = c % sc_.output.record_every == 0 || c == cycles || e.stage;
    e.finished = c >= cycles;
    return e;
  }
  const auto& l = sc_.loading;
  bool relaxed = c == 0;  // the reference assembly is in equilibrium
  if (!st_.holding && c > 0 && closing(sys) >= step_target(st_.step) * (1.0 - 1e-12)) {
    st_.holding = true;  // the step is loaded: hold the platens
    st_.hold_cycles = 0;
    set_platen_speed(sys, 0.0);
  } else if (st_.holding) {
    ++st_.hold_cycles;
    if (st_.hold_cycles % l.relax_check == 0 || st_.hold_cycles >= l.relax_max_cycles) {
      e.measured = measure_biaxial(sys);
      relaxed = e.measured->unbalanced_ratio < l.relax_tolerance || st_.hold_cycles >= l.relax_max_cycles;
      if (relaxed && !(e.measured->unbalanced_ratio < l.relax_tolerance)) ++st_.holds_at_max;
    }
  }
  if (relaxed) {
    e.record = true;
    e.stage = next_stage < stages.size() && eps11 >= stages[next_stage] - 1e-9;
    e.finished = st_.step >= n_steps_;
    if (!e.finished) {  // the next step
      ++st_.step;
      st_.holding = false;
      set_platen_speed(sys, v_);
    }
  }
  return e;
}

void Loading::before_integrate(System& sys) const {
  if (!steps_ || st_.holding) return;
  const double remaining = step_target(st_.step) - closing(sys);
  set_platen_speed(sys, std::min(v_, std::max(remaining, 0.0) / sc_.time.dt));
}

double Loading::fraction(std::int64_t c) const {
  return steps_ ? static_cast<double>(st_.step) / static_cast<double>(n_steps_)
                : static_cast<double>(c) / static_cast<double>(sc_.loading.cycles);
}

double Loading::remaining(std::int64_t c) const {
  return steps_ ? static_cast<double>(n_steps_ - st_.step) / std::max<double>(static_cast<double>(st_.step), 1) *
                      static_cast<double>(c)
                : static_cast<double>(sc_.loading.cycles - c);
}

}  // namespace mdem
