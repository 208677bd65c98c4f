// How the platens load the specimen in the compression (loading.mode), and when a stage snapshot
// and a history row are due:
//   constant_rate  the platens close at a constant speed to loading.axial_strain in loading.cycles;
//                  a stage is due at the first cycle within half a cycle's strain of it, a row
//                  every output.record_every cycles, at the end and at every stage
//   step_relax     the platens close by loading.step_strain at that speed, then hold until the
//                  unbalanced-force ratio is below loading.relax_tolerance (checked every
//                  loading.relax_check cycles, at most loading.relax_max_cycles), step after step;
//                  a row at the end of every hold (and at the reference assembly), a stage where
//                  one ends at its strain
// Without platens nothing is loaded: rows every record_every cycles, a stage at the first and the
// last cycle (a scene with specimen.boundaries = "none" runs open_run.hpp's loop instead).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "mdem/biaxial/measures.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// step_relax's loop variables (all a checkpoint needs of the loading).
struct LoadingState {
  std::int64_t step = 0;          // -, the step being loaded or held (1-based; 0: none yet)
  bool holding = false;           // the platens are held and the step relaxes
  std::int64_t hold_cycles = 0;   // -, cycles held in this step so far
  std::int64_t holds_at_max = 0;  // -, holds that ended at loading.relax_max_cycles
};

/// What is due after the force pass of a compression cycle.
struct CycleEvents {
  bool stage = false;     // the snapshot of output.stages[next stage]
  bool record = false;    // a history row
  bool finished = false;  // the last cycle of the compression
  std::optional<BiaxialMeasures> measured;  // measured to decide (step_relax's relaxation checks)
};

/// Whether a constant-rate compression at eps11 (-) has reached the stage at strain `stage` (-): it
/// is within half a cycle's strain (half of v dt / h0) of it, so that the snapshot is taken at the
/// cycle nearest to the stage.
bool stage_reached(double eps11, double stage, double platen_speed, double h0, double dt);

class Loading {
 public:
  /// The loading of sc on platens (false: none) starting at height h0 (m), closing at speed v (m/s,
  /// the two platens together), in state st (a resumed run's, or {}).
  Loading(const Scene& sc, bool platens, double h0, double v, const LoadingState& st);

  /// After the force pass of compression cycle c (at eps11, -), with next_stage the index of the
  /// next output.stages snapshot: what is due. step_relax starts and ends the holds here (the
  /// platens stop or move on).
  CycleEvents after_forces(System& sys, std::int64_t c, double eps11, std::size_t next_stage);
  /// Before the integration: step_relax lands the last cycle of a step exactly on its target.
  void before_integrate(System& sys) const;

  [[nodiscard]] bool steps() const { return steps_; }
  [[nodiscard]] std::int64_t n_steps() const { return n_steps_; }
  [[nodiscard]] const LoadingState& state() const { return st_; }
  /// The fraction of the compression done after cycle c, and the cycles still to run (an estimate
  /// with step_relax).
  [[nodiscard]] double fraction(std::int64_t c) const;
  [[nodiscard]] double remaining(std::int64_t c) const;

 private:
  [[nodiscard]] double closing(const System& sys) const;      // m, platen displacement so far
  [[nodiscard]] double step_target(std::int64_t k) const;     // m, the closing at the end of step k
  void set_platen_speed(System& sys, double v_closing) const;  // m/s, the two platens together

  const Scene& sc_;
  bool platens_, steps_;
  double h0_, v_;
  std::int64_t n_steps_;
  LoadingState st_;
};

}  // namespace mdem
