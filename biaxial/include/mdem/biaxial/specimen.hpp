// The specimen of the biaxial test (spec section 4): discs of the given radii placed at random,
// without overlap, in the loading frame, by a seeded generator that gives the same specimen bit for
// bit on every platform.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "mdem/scene.hpp"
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

/// No defaults here: specimen_spec(scene) fills it from the scene.
struct SpecimenSpec {
  std::size_t count = 0;              // -, inner discs
  std::vector<double> radii;          // m
  std::vector<double> fractions;      // -, relative numbers of each radius
  double density = 0.0;               // kg/m^3
  std::uint64_t seed = 0;
  double width = 0.0, height = 0.0;   // m, the frame
  double initial_scale = 0.0;         // -, radii at placement / nominal radii
};

struct DiscSet {
  std::vector<double> x, y, r;       // m: centres and nominal radii, in id order
  std::vector<double> vx, vy, omega;  // m/s, rad/s: velocities (empty: at rest)
};

/// Numbers of discs of each radius: the fractions rounded by largest remainder, summing to count.
std::vector<std::size_t> radius_counts(const SpecimenSpec& s);

/// Places the discs at random, without overlap at initial_scale x their radii, inside the frame
/// [0, width] x [0, height] (random sequential addition; sizes in random order). Throws if the
/// frame is too crowded to place them.
DiscSet random_discs(const SpecimenSpec& s);

/// The scene's specimen (specimen.*, preparation.initial_scale), generated in the frame shrunk (same
/// aspect ratio) so that at full size its discs fill preparation.frame_solid_fraction of it; a frame
/// already as dense is kept.
SpecimenSpec specimen_spec(const Scene& sc);

/// What the compaction of a generated specimen has to do before it can end. Its rigid walls close
/// the generation frame (specimen_spec), each pair at up to twice preparation.max_wall_speed, and
/// until they touch the discs nothing holds them back: both pairs close by the same distance until
/// the discs fill the frame as densely as a compacted specimen does (the default generation
/// density, Scene{}.preparation.frame_solid_fraction = 0.835, which is where a frictionless
/// compaction to p0 ends: 0.83-0.84). The cycles of that travel are a lower bound of the
/// compaction's: 0 for the paper's frame, 395k for 800 discs in it with frame_solid_fraction = 0
/// (measured: no equilibrium in 400k cycles, the walls stopped at 0.0716 m x 1.122 m, the
/// estimate 0.0725 m x 1.07 m).
struct CompactionEstimate {
  double width = 0.0, height = 0.0;                // m, the generation frame
  double solid_fraction = 0.0;                     // -, of the full-size discs in it
  double packed_solid_fraction = 0.0;              // -, where the walls meet the packed discs
  double packed_width = 0.0, packed_height = 0.0;  // m, the frame there
  double travel = 0.0;                             // m, how far each pair closes (both ends)
  double cycles = 0.0;                             // -, at the servo's top speed
};
/// For the scene's generated specimen at the preparation's time step dt (s).
CompactionEstimate estimate_compaction(const Scene& sc, double dt);

/// A rectangle [x0, x1] x [y0, y1] (m).
struct Box {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;  // m
  [[nodiscard]] double width() const { return x1 - x0; }
  [[nodiscard]] double height() const { return y1 - y0; }
};

/// Adds the discs d (a particle file's) at their coordinates and velocities, as the file gives
/// them; returns their bounding box (m), around which the walls are placed.
Box add_discs(System& sys, const DiscSet& d, double density);

}  // namespace mdem
