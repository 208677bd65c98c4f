// The compression of the biaxial test on the reference assembly: the platens close (loading.hpp)
// while the membranes keep the confining pressure they were prepared with (no servo); every cycle
// is a force pass and an integration; the measures, history rows and stage snapshots go to the
// RunObserver. The loop variables (CompressionState) are all a checkpoint needs beside the System.
#pragma once

#include <cstddef>
#include <cstdint>

#include "mdem/biaxial/loading.hpp"
#include "mdem/biaxial/measures.hpp"
#include "mdem/biaxial/observer.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// Flags as tracers the inner discs whose centres lie within half_width of a grid of vertical
/// and horizontal lines `spacing` apart through the specimen's centre. Returns how many.
std::size_t flag_tracers(System& sys, double spacing, double half_width);

/// What a reference assembly is (AssemblyStats, its stresses and size), measured on a copy after
/// one force pass with the compression's laws: a force pass advances the contact springs, so the
/// run itself must not see it.
struct ReferenceDescription {
  AssemblyStats stats;
  BiaxialMeasures measures;
};
ReferenceDescription describe_reference(const System& sys, const Scene& sc);

struct CompressionStart {
  double h0 = 0.0;            // m, specimen height
  double a0 = 0.0;            // m^2, specimen area
  double platen_speed = 0.0;  // m/s, closing speed of the two platens together (0: no platens)
  std::size_t tracers = 0;    // -, tracer discs flagged
};

/// Sets the paper's compression up on the reference assembly in sys (as loaded or prepared): the
/// platens' law, rotations zeroed, tracers flagged, the platens moving towards each other at
/// constant speed (axial_strain h0 over loading.cycles); the next force pass rebuilds. The
/// membranes keep the pressure they were prepared with; there is no servo. With
/// set_compression_laws (laws.hpp), sys then runs the compression as run_compression does (cycles
/// of System::compute_forces + System::integrate, measures in between).
CompressionStart begin_compression(System& sys, const Scene& sc);

/// The loop variables of the compression.
struct CompressionState {
  std::int64_t cycle = 0;              // -, compression cycles done (the next one to run)
  std::int64_t next_stage = 0;         // -, index of the next output.stages snapshot
  double peak_ratio = 0.0;             // -, peak sigma11/sigma22 so far
  double eps_at_peak = 0.0;            // -, eps11 at that peak
  double peak_boundary_ratio = 0.0;    // -, peak boundary ratio (platen stress / p0) so far
  double eps_at_boundary_peak = 0.0;   // -, eps11 at that peak
  double max_membrane_share = 0.0;     // -, largest membrane share of the axial load so far
  double h0 = 0.0;                     // m, specimen height at the start of compression
  double a0 = 0.0;                     // m^2, specimen area at the start of compression
  double platen_speed = 0.0;           // m/s, closing speed of the two platens together
  std::int64_t preparation_cycles = 0; // -, System::cycle at the start of compression
  std::int64_t tracers = 0;            // -, tracer discs flagged
  // loading.mode = "step_relax" (LoadingState)
  std::int64_t step = 0;               // -, the step being loaded or held (1-based; 0: none yet)
  bool holding = false;                // the platens are held and the step relaxes
  std::int64_t hold_cycles = 0;        // -, cycles held in this step so far
  std::int64_t holds_at_max = 0;       // -, holds that ended at loading.relax_max_cycles
};

/// The state at the start of a compression set up by begin_compression on the reference assembly.
CompressionState compression_state(const System& sys, const CompressionStart& cs);

struct CompressionResult {
  std::int64_t cycles = 0;       // -, compression cycles done
  BiaxialMeasures last;          // the last measures recorded
  std::int64_t steps = 0;        // -, step_relax's steps (0: constant_rate)
  // s, wall time of this call's cycles that measure (compute_forces, then the rows' measures and
  // records, the stages' snapshots, step_relax's holds; not their integrate()), of the snapshots
  // among them, and of the contact-list rebuilds (System::rebuild_seconds, wherever they fell)
  double measured_seconds = 0, snapshot_seconds = 0, rebuild_seconds = 0;
  std::uint64_t rebuilds = 0;  // -, this call's
  std::uint64_t speed_checked = 0;  // -, this call's cycles whose neighbour check the speed bound settled (System::speed_checked)
};

/// Runs the compression of sys (set up by begin_compression, with set_compression_laws) from
/// state s to loading.axial_strain, updating s; a resumed run passes the checkpoint's s. Throws
/// NonFiniteError or std::runtime_error (a disc escaped) when the system goes bad, and whatever
/// the observer throws.
CompressionResult run_compression(System& sys, const Scene& sc, CompressionState& s, RunObserver& obs);

}  // namespace mdem
