// A scene without boundaries (specimen.boundaries = "none"): the discs of a particle file alone,
// nothing loaded. There is no axial strain, no specimen area and no stress ratio to speak of, so
// none is computed: each recorded cycle measures what such a scene needs (OpenMeasures: kinetic
// energy, contacts, sliding and rolling-slip fractions, linear and angular momentum), and the
// snapshots are indexed by time.
#pragma once

#include <cstddef>
#include <cstdint>

#include "mdem/biaxial/compression.hpp"
#include "mdem/biaxial/observer.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// What an open scene measures of its discs after a force pass (before the integration: the
/// positions at cycle c, the velocities half a step before). Discs of infinite mass (or inertia)
/// add nothing to the energies and momenta. Summed in id order (discs) and key order (contacts):
/// the same bits whatever the array order and the thread count.
struct OpenMeasures {
  double kinetic_energy = 0.0;         // J/m, translational + rotational, every disc
  double rotational_energy = 0.0;      // J/m, its rotational part, sum I omega^2 / 2
  std::size_t contacts = 0;            // -, touching disc-disc contacts
  double coordination = 0.0;           // -, 2 contacts / discs
  double sliding_fraction = 0.0;       // -, of the touching contacts, at the Coulomb limit
  double rolling_slip_fraction = 0.0;  // -, of the touching contacts, at the rolling limit
  double momentum_x = 0.0;             // kg m/s per m, sum m vx
  double momentum_y = 0.0;             // kg m/s per m, sum m vy
  double angular_momentum = 0.0;       // kg m^2/s per m, about the origin: sum m (x vy - y vx) + I omega
};
OpenMeasures measure_open(const System& sys);

/// One recorded cycle of an open scene.
struct OpenRecord {
  std::int64_t cycle = 0;  // -, cycles done
  double time = 0.0;       // s, cycle dt
  OpenMeasures m;
};

/// Runs loading.cycles cycles of the discs in sys (with set_compression_laws, laws.hpp) from state
/// s (s.cycle cycles done: 0, or a checkpoint's), updating s.cycle: a row (RunObserver::record_open)
/// every output.record_every cycles and at the last, a snapshot (snapshot_open) at the first and
/// the last cycle and every output.every cycles, RunObserver::after_cycle after every cycle.
/// Throws NonFiniteError when the system goes bad, and whatever the observer throws.
void run_open(System& sys, const Scene& sc, CompressionState& s, RunObserver& obs);

}  // namespace mdem
