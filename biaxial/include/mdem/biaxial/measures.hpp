// What the biaxial test measures of its specimen: height and area, the contact-based stresses and
// the boundary loads, coordination, sliding and rolling-slip fractions, kinetic energy and the
// unbalanced-force ratio (BiaxialMeasures), what kind of assembly it is (AssemblyStats), and
// whether a disc escaped. Every sum is taken in id or key order: the same bits whatever the array
// order.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "mdem/system.hpp"

namespace mdem {

/// Bounding box of the inner discs (edges, not centres): x_min, x_max, y_min, y_max (m).
std::array<double, 4> inner_box(const Particles& p);

/// Specimen height (m): distance between the platen surfaces (without walls: the inner discs'
/// bounding box).
double specimen_height(const System& sys);

/// Specimen area (m^2): with membranes, the polygon of the chain centres closed by the platen
/// lines, less the strip between each chain's centre line and the specimen surface it loads
/// (MembraneChain::surface_offset, the chain radius until calibrated); with side walls, the
/// rectangle; without walls, the inner discs' bounding box.
double specimen_area(const System& sys);

struct BiaxialMeasures {
  double height = 0;               // m
  double area = 0;                 // m^2
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();  // Pa, contact-based over the inner discs
  Eigen::Vector2d couple = Eigen::Vector2d::Zero(); // N/m, couple stress over the inner discs
  double platen_stress = 0;        // Pa, mean platen load / mean specimen width
  double platen_load = 0;          // N, mean of the top and bottom platen loads (contacts)
  double membrane_load = 0;        // N, mean load the membrane end discs pass to the platens
  double side_stress = 0;          // Pa, side-wall load / height (rigid sides only)
  double coordination = 0;         // -, contacts per inner disc (walls and membranes included)
  double sliding_fraction = 0;     // -, of touching specimen contacts
  double rolling_slip_fraction = 0;  // -, of touching specimen contacts
  double kinetic_energy = 0;       // J per m, inner discs
  double unbalanced_ratio = 0;     // -, mean |net force| / mean |contact force| (inner discs)
  double mean_contact_force = 0;   // N
  std::size_t touching = 0;        // -, touching specimen contacts
};

/// Measures after compute_forces() (before integrate()).
BiaxialMeasures measure_biaxial(const System& sys);

/// What kind of specimen an assembly is (after compute_forces()), from its touching contacts.
struct AssemblyStats {
  double solid_fraction = 0;      // -, sum of pi r^2 of the inner discs / specimen area
  double coordination = 0;        // -, contacts per inner disc, walls and membranes included
  double coordination_inner = 0;  // -, 2 x touching inner-inner contacts / inner discs
  double rattlers = 0;            // -, share of inner discs with fewer than 2 contacts
  double fabric_anisotropy = 0;   // -, 2 (F1 - F2)/(F1 + F2) of F = <n n> over the touching
                                  //    inner-inner contacts
  double fabric_yy_minus_xx = 0;  // -, F_yy - F_xx (> 0: more vertical contact normals)
  std::size_t contacts = 0;       // -, touching inner-inner contacts
};
AssemblyStats assembly_stats(const System& sys);

/// The id of an inner disc outside the specimen (below/above the platens, outside the membranes
/// or side walls), or -1 if none.
std::int64_t find_escaped(const System& sys);

}  // namespace mdem
