// The stress servo of the biaxial test's preparation: the platens (and the rigid side walls) move
// so that the stress they apply approaches a target.
#pragma once

#include "mdem/system.hpp"

namespace mdem {

/// Servo control: sets the platen velocities (and the side walls' when `sides`) so that their
/// stress approaches `target` (Pa). Opposite walls move symmetrically on their mean stress,
/// v = gain (target - stress) L / (k_n n_c dt) along each inward normal, capped at max_speed (m/s);
/// n_c the mean touching contacts of the two walls, L their loaded length. The platen stress counts
/// the load of the membrane end discs tied to them (they move with the platens).
void servo_walls(System& sys, bool sides, double target, double gain, double max_speed);

}  // namespace mdem
