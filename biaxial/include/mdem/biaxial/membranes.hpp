// The flexible lateral membranes of the biaxial test: two chains of discs (membrane 0 on the left,
// 1 on the right) whose centres sit one chain radius outside the specimen, end discs on the platen
// lines, loaded by the confining pressure (MembraneChain, mdem/boundaries.hpp).
#pragma once

#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// No defaults here: membrane_spec(scene) fills it from the scene.
struct MembraneSpec {
  double radius = 0.0;         // m
  double density = 0.0;        // kg/m^3
  double k_link = 0.0;         // N/m
  double damping_ratio = 0.0;  // -
  double pressure = 0.0;       // Pa
  double local_damping = 0.0;  // -, of the chain discs
};

/// The scene's membranes (membrane.*) at the confining pressure loading.confining_pressure.
MembraneSpec membrane_spec(const Scene& sc);

/// Replaces the side walls by two membranes of touching discs along the current side-wall lines,
/// from the bottom platen to the top platen. The link rest lengths are the initial spacing. The
/// system's pairs take the biaxial classes (pair_classes.hpp).
void attach_membranes(System& sys, const MembraneSpec& m);

/// Sets each membrane's surface_offset to the lateral lever arm of its contacts with the inner
/// discs (weighted by their lateral force): chain discs sit in the grooves between inner discs, so
/// the specimen surface they load lies less than one chain radius inside their centre line.
void calibrate_membrane_offsets(System& sys);

/// Sets every membrane link's rest length to its current spacing, at most the two discs' radii: the
/// membranes shrink with the specimen without storing stress.
void reset_membrane_rest_lengths(System& sys);

}  // namespace mdem
