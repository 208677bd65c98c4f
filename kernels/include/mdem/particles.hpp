// Particle storage: structure of arrays, one entry per disc.
//
// Axes: x lateral (the paper's x2), y vertical (the paper's x1, the loading direction).
// Discs are cylinders of unit out-of-plane thickness t = 1 m: mass m = rho*pi*r^2*t,
// moment of inertia I = m r^2 / 2. Angles and angular velocities are counter-clockwise positive.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "mdem/aligned.hpp"

namespace mdem {

/// What a disc is part of. Inner discs are the specimen; membrane discs form the flexible lateral
/// boundaries of the biaxial test (see boundaries.hpp).
enum class Group : std::uint8_t { inner = 0, membrane_left = 1, membrane_right = 2 };

inline constexpr double thickness = 1.0;  // m, out-of-plane thickness of every disc

struct Particles {
  aligned_vector<double> x, y;          // m, centre
  aligned_vector<double> vx, vy;        // m/s, velocity (at the half step in the leapfrog cycle)
  aligned_vector<double> omega;         // rad/s, angular velocity, CCW positive
  aligned_vector<double> theta;         // rad, cumulative rotation since the last reset, CCW positive
  aligned_vector<double> fx, fy;        // N, total force of the current cycle
  aligned_vector<double> torque;        // N m, total torque of the current cycle
  aligned_vector<double> radius;        // m
  aligned_vector<double> inv_mass;      // 1/kg; 0 for a disc whose motion is prescribed
  aligned_vector<double> inv_inertia;   // 1/(kg m^2); 0 for a disc whose rotation is prescribed
  aligned_vector<std::uint32_t> id;     // global id, stable for the life of the run
  aligned_vector<std::uint8_t> group;   // Group
  aligned_vector<std::int32_t> chain;   // position along its membrane chain; -1 for inner discs
  aligned_vector<std::uint8_t> tracer;  // 1 for the paper's black (tracer) discs

  /// index_of[id] = current array index. Kept valid by add() and permute().
  std::vector<std::uint32_t> index_of;

  [[nodiscard]] std::size_t size() const { return x.size(); }

  /// Appends a disc at rest. density in kg/m^3; the id is the current size().
  std::uint32_t add(double x0, double y0, double r, double density, Group g = Group::inner,
                    std::int32_t chain_pos = -1);

  /// Reorders every array so that new index k holds the disc that was at order[k].
  void permute(std::span<const std::uint32_t> order);

  /// Sets fx, fy, torque to zero.
  void clear_forces();

  /// The bytes the arrays hold: 110 a disc (twelve doubles, id, group, chain, tracer, and index_of's
  /// 4 an id).
  [[nodiscard]] std::size_t bytes() const {
    return bytes_held(x, y, vx, vy, omega, theta, fx, fy, torque, radius, inv_mass, inv_inertia, id, group, chain,
                      tracer, index_of);
  }

  [[nodiscard]] double mass(std::size_t i) const { return inv_mass[i] > 0 ? 1.0 / inv_mass[i] : 0.0; }
  [[nodiscard]] bool is_inner(std::size_t i) const { return group[i] == static_cast<std::uint8_t>(Group::inner); }
};

/// Mass of a disc of radius r (m) and density rho (kg/m^3): rho*pi*r^2*t, in kg.
double disc_mass(double r, double rho);

}  // namespace mdem
