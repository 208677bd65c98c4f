// The preparation of the biaxial test's reference assembly, phase by phase:
//   generate     discs placed at random in the shrunk frame at preparation.initial_scale x their
//                radii (or a particle file's, as they are), then grown to full size in the rigid
//                frame (walls fixed), at the preparation's friction and time step
//   compact      the four rigid walls under servo control to p0 (preparation.compact_tolerance)
//   consolidate  membranes replace the side walls; Table 1 friction, no rolling resistance, local
//                damping; servo to p0 (stress and lateral tolerances)
//   relax        the same without local damping; then the membrane rest lengths are reset and the
//                compression's time step restored: the reference assembly
// Each phase reports to the RunObserver (log, progress, and after every cycle its PreparationState:
// the checkpoints) and throws std::runtime_error (NonFiniteError for a NaN) when the system goes
// bad. A preparation resumed from a checkpoint (the System as it was after a cycle, and that
// cycle's PreparationState) goes on with the same arithmetic: it ends bit for bit where the
// uninterrupted one does.
#pragma once

#include <cstdint>
#include <string>

#include "mdem/biaxial/observer.hpp"
#include "mdem/biaxial/specimen.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// Where a preparation is between two cycles: its phase and that phase's loop variables, all a
/// checkpoint needs beside the System (whose params, laws and time step included, are the phase's).
struct PreparationState {
  enum Phase : int { generate = 0, compact = 1, consolidate = 2, relax = 3 };
  int phase = generate;
  std::int64_t cycle = 0;   // -, cycles done in the phase (generate: growth steps)
  std::int64_t stable = 0;  // -, consecutive equilibrium checks that held (settle)
  double target = 0.0;      // Pa, the servo's target (settle; corrected at each check with membranes)
};
/// "generate", "compact", "consolidate", "relax"; phase_index is its inverse (-1: none of them).
const char* phase_name(int phase);
int phase_index(const std::string& name);

/// Runs until the equilibrium criterion (servo.hpp) holds preparation.stable_checks times in a
/// row, checked every preparation.check_every cycles, or max_cycles. The platens (and, without
/// membranes, the side walls) are under stress control; with membranes the servo's target is
/// corrected at every check and the membranes' rest lengths and surface offsets follow the
/// specimen. The walls stop at the end. Returns whether it converged. `from`: a resumed phase's
/// state (its phase must be `phase`), else it starts at cycle 0 with the target p0.
bool settle(System& sys, const Scene& sc, bool membranes, std::int64_t max_cycles, int phase, RunObserver& obs,
            const PreparationState* from = nullptr);

/// sys from scene_system(sc), without discs: adds the specimen (the discs `given`, e.g. from a
/// particle file, or random_discs(specimen_spec(sc))), the rigid frame and the preparation's laws
/// and time step, and grows the discs to full size. Each phase, given `from` (a checkpoint's state
/// in that phase, with sys restored from the checkpoint), skips its set-up and goes on from there.
void generate(System& sys, const Scene& sc, const DiscSet* given, RunObserver& obs,
              const PreparationState* from = nullptr);
void compact(System& sys, const Scene& sc, RunObserver& obs, const PreparationState* from = nullptr);
void consolidate(System& sys, const Scene& sc, RunObserver& obs, const PreparationState* from = nullptr);
void relax(System& sys, const Scene& sc, RunObserver& obs, const PreparationState* from = nullptr);

/// generate -> compact -> consolidate -> relax: leaves sys at the reference assembly. `from`: go
/// on from a checkpoint's state (sys restored from it), skipping the phases before its phase.
void prepare_reference(System& sys, const Scene& sc, const DiscSet* given, RunObserver& obs,
                       const PreparationState* from = nullptr);

}  // namespace mdem
