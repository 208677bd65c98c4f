// Health checks of a running system: the first non-finite quantity (with the disc that holds it),
// the mechanical energy, and a watch for its runaway growth, the signature of an unstable time
// step. They read the system only; the caller decides what to do (the app stops the run).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "mdem/particles.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// A non-finite value found in the system. `id` is the global id of the disc that holds it (for a
/// contact, the lower id of its two discs, `other` the other one or the wall index); -1: none.
struct NonFinite {
  std::int64_t id = -1;
  std::int64_t other = -1;
  std::string quantity;  // "x", "vx", "fx", ..., "contact u_s", "wall contact theta_r", "wall px"
  double value = 0.0;
  [[nodiscard]] explicit operator bool() const { return id >= 0 || !quantity.empty(); }
  /// e.g. "disc 17: vx = nan" or "contact of discs 3 and 9: u_s = inf".
  [[nodiscard]] std::string message() const;
};

/// The disc with the lowest id that holds a non-finite x, y, vx, vy, omega, theta, fx, fy or
/// torque (the first of those, in that order), whatever the array order.
NonFinite first_non_finite(const Particles& p);

/// The same over the discs, then the contact histories and forces (disc-disc and disc-wall), then
/// the walls and the membrane rest lengths.
NonFinite first_non_finite(const System& s);

/// Elastic energy (J per m) stored in the touching contacts (disc-disc and disc-wall, with the
/// overlaps and spring histories of the last force pass: call after compute_forces()) and in the
/// stretched membrane links.
double elastic_energy(const System& s);

/// Kinetic (translational and rotational, free discs only) plus elastic energy, J per m.
double mechanical_energy(const System& s);

/// Watches the mechanical energy for the runaway growth of an unstable time step. An unstable
/// explicit step multiplies the energy of its fastest mode by a fixed factor every cycle (about
/// 1.8 just above the limit, 50 at 1.5 times it), so within a few tens of cycles the total grows
/// far beyond anything the loading can put in (it grows only by the work of the walls and
/// membranes, which takes thousands of cycles to double what a packing stores). An instability
/// that the sliders or opening contacts cap at a few times the stored energy is not caught: the
/// critical-step check is the guard against that.
///
/// sample() flags a blow-up when the energy exceeds `factor` times the larger of `floor` and the
/// smallest energy sampled within the last `window` cycles (a non-finite energy is flagged too).
/// Set `floor` to an energy scale of the scene (e.g. a thousandth of the elastic energy the
/// loading stores) so that a system starting from rest is not flagged for starting to move.
class EnergyWatch {
 public:
  struct Settings {
    double factor = 100.0;        // -, growth that counts as a blow-up
    std::uint64_t window = 1000;  // cycles over which the reference minimum is taken
    double floor = 0.0;           // J per m, the reference is never below this
  };
  EnergyWatch() = default;
  explicit EnergyWatch(Settings s) : s_(s) {}

  /// Records the energy (J per m) at `cycle` (non-decreasing). Returns a message naming the cycle,
  /// the energy and its reference when it has blown up; nothing otherwise.
  std::optional<std::string> sample(std::uint64_t cycle, double energy);

  [[nodiscard]] const Settings& settings() const { return s_; }

 private:
  Settings s_;
  std::deque<std::pair<std::uint64_t, double>> recent_;  // (cycle, energy), increasing energy
};

}  // namespace mdem
