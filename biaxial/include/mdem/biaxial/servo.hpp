// The stress servo of the biaxial test's preparation: the platens (and the rigid side walls) move
// so that the stress they apply approaches a target.
#pragma once

#include "mdem/biaxial/measures.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// Servo control: sets the platen velocities (and the side walls' when `sides`) so that their
/// stress approaches `target` (Pa). Opposite walls move symmetrically on their mean stress,
/// v = gain (target - stress) L / (k_n n_c dt) along each inward normal, capped at max_speed (m/s);
/// n_c the mean touching contacts of the two walls, L their loaded length. The platen stress counts
/// the load of the membrane end discs tied to them (they move with the platens).
void servo_walls(System& sys, bool sides, double target, double gain, double max_speed);

/// With membranes the platen stress is not the specimen's axial stress (the membrane ends carry a
/// share, and the membranes' tractions load the specimen too): at each equilibrium check the
/// servo's target (Pa) moves by half the relative error of the contact-based sigma11 against p0
/// (Pa), within [0.8, 1.2] p0. Unchanged while sigma11 or the boundary stress is not positive.
double corrected_target(double target, double p0, const BiaxialMeasures& m);

/// The equilibrium criterion of a preparation phase, from preparation.*: in the rigid frame
/// (compaction) sigma11, sigma22, the platen and the side-wall stresses within the stress tolerance
/// of p0; confined by membranes sigma11 within it and sigma22 within the lateral tolerance (the
/// platen stress alone is not the specimen's); and the unbalanced-force ratio below its tolerance.
struct Equilibrium {
  bool membranes = false;
  double stress_tolerance = 0.0;      // -, |sigma/p0 - 1|
  double lateral_tolerance = 0.0;     // -, |sigma22/p0 - 1|
  double unbalanced_tolerance = 0.0;  // -, mean |net force| / mean |contact force|

  [[nodiscard]] bool holds(const BiaxialMeasures& m, double p0) const;
};
/// The compaction in the rigid frame only needs to come near p0 (preparation.compact_tolerance,
/// if > 0): the consolidation that follows servos to p0 again, at the Table 1 friction.
Equilibrium equilibrium_criterion(const Scene& sc, bool membranes);

}  // namespace mdem
