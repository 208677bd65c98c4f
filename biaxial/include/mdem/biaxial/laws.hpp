// The biaxial test's contact laws and the System a scene runs on, from the scene's parameters: the
// one place where scene values (mdem/scene.hpp) become the kernels' parameter structs.
#pragma once

#include <string>
#include <vector>

#include "mdem/contact_law.hpp"
#include "mdem/particles.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// contact.rolling_lever's name as the kernels' RollingLever ("mean_radius" for a name it does
/// not know: validate() refuses those).
RollingLever rolling_lever(const std::string& name);

/// The scene's law between inner discs (contact.*).
ContactParams specimen_law(const Scene& s);
/// Frictionless, no rolling resistance: membrane contacts and the rigid side walls.
ContactParams smooth_law(const Scene& s);
/// The platens' law: the smooth law with the platen friction and rolling resistance (wall.*).
ContactParams platen_law(const Scene& s);
/// The Table 1 law (the default scene's contact.*) with rolling resistance alpha (-): what tests and
/// benchmarks run, from the scene's one table of defaults.
ContactParams table1_law(double alpha);

/// The System a scene's run starts from, before any disc is added: time step, skin, reordering and
/// kernel from the scene, the biaxial pair classes (pair_classes.hpp).
System scene_system(const Scene& sc);

/// The compression's contact laws: the scene's law between inner discs, the smooth law for membrane
/// contacts, no local damping.
void set_compression_laws(System& sys, const Scene& sc);

/// The preparation's law between inner discs (at its friction; no rolling resistance: the
/// reference assembly serves every alpha) and its critical time step (s) with the discs of the
/// scene (`probe`: one disc of each radius, and a membrane disc).
double preparation_critical_dt(const Scene& sc, const Particles& probe);

/// preparation.dt, or (0) twice time.dt, at most 0.85 of the preparation's critical step (s).
double preparation_dt(const Scene& sc, const Particles& probe);

/// The time steps a scene runs at and their critical steps (s), for discs of these radii (m).
struct TimeSteps {
  double dt = 0.0, critical = 0.0;                          // the compression's
  double preparation = 0.0, preparation_critical = 0.0;     // the preparation's (0: none)
};
/// With specimen.boundaries = "biaxial" the probe includes a membrane disc and the preparation's
/// steps are given.
TimeSteps time_steps(const Scene& sc, const std::vector<double>& radii);

}  // namespace mdem
