// The preparation of the biaxial test's reference assembly, phase by phase:
//   generate     discs placed at random in the shrunk frame at preparation.initial_scale x their
//                radii (or a particle file's, as they are), then grown to full size in the rigid
//                frame (walls fixed), at the preparation's friction and time step
//   compact      the four rigid walls under servo control to p0 (preparation.compact_tolerance)
//   consolidate  membranes replace the side walls; Table 1 friction, no rolling resistance, local
//                damping; servo to p0 (stress and lateral tolerances)
//   relax        the same without local damping; then the membrane rest lengths are reset and the
//                compression's time step restored: the reference assembly
// Each phase reports to the RunObserver (log, progress, poll) and throws std::runtime_error
// (NonFiniteError for a NaN) when the system goes bad.
#pragma once

#include <cstdint>
#include <string>

#include "mdem/biaxial/observer.hpp"
#include "mdem/biaxial/specimen.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// Runs until the equilibrium criterion (servo.hpp) holds preparation.stable_checks times in a
/// row, checked every preparation.check_every cycles, or max_cycles. The platens (and, without
/// membranes, the side walls) are under stress control; with membranes the servo's target is
/// corrected at every check and the membranes' rest lengths and surface offsets follow the
/// specimen. The walls stop at the end. Returns whether it converged.
bool settle(System& sys, const Scene& sc, bool membranes, std::int64_t max_cycles, const std::string& phase,
            RunObserver& obs);

/// sys from scene_system(sc), without discs: adds the specimen (the discs `given`, e.g. from a
/// particle file, or random_discs(specimen_spec(sc))), the rigid frame and the preparation's laws
/// and time step, and grows the discs to full size.
void generate(System& sys, const Scene& sc, const DiscSet* given, RunObserver& obs);
void compact(System& sys, const Scene& sc, RunObserver& obs);
void consolidate(System& sys, const Scene& sc, RunObserver& obs);
void relax(System& sys, const Scene& sc, RunObserver& obs);

/// generate -> compact -> consolidate -> relax: leaves sys at the reference assembly.
void prepare_reference(System& sys, const Scene& sc, const DiscSet* given, RunObserver& obs);

}  // namespace mdem
