// Building blocks of the biaxial test (spec section 4): random specimen generation, the loading
// frame's walls, the flexible membranes, the platen servo and the global measures.
//
// Layout: platens are horizontal walls (bottom: wall 0, top: wall 1). During preparation the
// lateral boundaries are rigid walls (left: wall 2, right: wall 3); attach_membranes() replaces them
// by chains of discs (membrane 0 on the left, 1 on the right) whose centres sit one chain radius
// outside the specimen, end discs on the platen lines.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mdem/system.hpp"

namespace mdem {

/// Deterministic pseudo-random numbers (splitmix64): the same sequence on every platform and
/// standard library, so that a seed gives the same specimen bit for bit.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  std::uint64_t below(std::uint64_t n) { return next() % n; }

 private:
  std::uint64_t s_;
};

struct SpecimenSpec {
  std::size_t count = 15840;                      // -, inner discs
  std::vector<double> radii = {0.004, 0.005, 0.006};  // m
  std::vector<double> fractions = {1, 1, 1};      // -, relative numbers of each radius
  double density = 2600.0;                        // kg/m^3
  std::uint64_t seed = 1;
  double width = 0.85, height = 1.85;             // m, the frame
  double initial_scale = 0.7;                     // -, radii at placement / nominal radii
};

struct DiscSet {
  std::vector<double> x, y, r;  // m: centres and nominal radii, in id order
};

/// Numbers of discs of each radius: the fractions rounded by largest remainder, summing to count.
std::vector<std::size_t> radius_counts(const SpecimenSpec& s);

/// Places the discs at random, without overlap at initial_scale x their radii, inside the frame
/// [0, width] x [0, height] (random sequential addition; sizes in random order). Throws if the
/// frame is too crowded to place them.
DiscSet random_discs(const SpecimenSpec& s);

enum BiaxialWall : std::uint32_t { wall_bottom = 0, wall_top = 1, wall_left = 2, wall_right = 3 };

/// Four walls around [0, width] x [0, height]: platens with law `platen`, sides with law `side`.
/// All touch inner discs only.
std::vector<WallSpec> frame_walls(double width, double height, const ContactParams& platen,
                                  const ContactParams& side);

struct MembraneSpec {
  double radius = 0.008;        // m
  double density = 2600.0;      // kg/m^3
  double k_link = 1.0e7;        // N/m
  double damping_ratio = 0.05;  // -
  double pressure = 1.32e5;     // Pa
  double local_damping = 0.7;   // -, of the chain discs
};

/// Replaces the side walls by two membranes of touching discs along the current side-wall lines,
/// from the bottom platen to the top platen. The link rest lengths are the initial spacing.
void attach_membranes(System& sys, const MembraneSpec& m);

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

/// Servo control: sets the platen velocities (and the side walls' when `sides`) so that their
/// stress approaches `target` (Pa). Opposite walls move symmetrically on their mean stress,
/// v = gain (target - stress) L / (k_n n_c dt) along each inward normal, capped at max_speed (m/s);
/// n_c the mean touching contacts of the two walls, L their loaded length. The platen stress counts
/// the load of the membrane end discs tied to them (they move with the platens).
void servo_walls(System& sys, bool sides, double target, double gain, double max_speed);

/// Sets each membrane's surface_offset to the lateral lever arm of its contacts with the inner
/// discs (weighted by their lateral force): chain discs sit in the grooves between inner discs, so
/// the specimen surface they load lies less than one chain radius inside their centre line.
void calibrate_membrane_offsets(System& sys);

/// The id of an inner disc outside the specimen (below/above the platens, outside the membranes
/// or side walls), or -1 if none.
std::int64_t find_escaped(const System& sys);

/// Flags as tracers the inner discs whose centres lie within half_width of a grid of vertical
/// and horizontal lines `spacing` apart through the specimen's centre. Returns how many.
std::size_t flag_tracers(System& sys, double spacing, double half_width);

}  // namespace mdem
