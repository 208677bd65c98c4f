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
/// reference assembly serves every alpha).
ContactParams preparation_law(const Scene& sc);

/// One bound of a critical time step: one kind of disc with its neighbours (time.critical_coordination
/// contacts, some of them walls or membrane links), and the scene key that sets it.
struct StepBound {
  double step = 0.0;  // s, the critical step of this bound (infinite: none)
  std::string key;    // the scene key whose stiffness (or mass) sets it, "contact.kr"
  std::string value;  // its value with its unit, "700 N m/rad"
  std::string what;   // which disc and which block, "the rotation of a 0.004 m disc"
};

/// The time steps a scene runs at and their critical steps (s): the smallest bound of every
/// stiffness each phase has. The compression: the discs' contacts (contact.kn, ks, kr and eta_r
/// when they roll, with the discs' mass and rolling inertia), the platen (or box) contacts with
/// wall.alpha's rolling spring, the membrane discs (membrane.radius, membrane.density) between
/// their two links (membrane.k_link, membrane.damping_ratio) and their contacts with the
/// specimen. The preparation: the same at its own law (no rolling resistance, its friction), its
/// frictionless rigid walls, the membranes of the consolidation.
struct TimeSteps {
  double dt = 0.0, critical = 0.0;                          // the compression's
  StepBound limit;                                          // the bound that sets `critical`
  double preparation = 0.0, preparation_critical = 0.0;     // the preparation's (0: none)
  StepBound preparation_limit;                              // the bound that sets `preparation_critical`
};
/// The preparation's smallest bound (see TimeSteps) for the discs of `probe` (one of each radius, or
/// the specimen's discs) and the scene's membranes.
StepBound preparation_bound(const Scene& sc, const Particles& probe);

/// preparation.dt, or (0) twice time.dt, at most 0.85 of the preparation's critical step (s,
/// preparation_bound).
double preparation_dt(const Scene& sc, const Particles& probe);

/// For discs of these radii (m). With specimen.boundaries = "biaxial" the membranes count and the
/// preparation's steps are given; "box": four walls of the platen law.
TimeSteps time_steps(const Scene& sc, const std::vector<double>& radii);

}  // namespace mdem
