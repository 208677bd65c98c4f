// Boundaries: rigid walls (the platens, or the four walls of a box) with their disc-wall contacts,
// and flexible membranes (chains of discs linked one to the next, loaded by a follower pressure).
#pragma once

#include <cstdint>
#include <vector>

#include "mdem/contact_law.hpp"
#include "mdem/particles.hpp"

namespace mdem {

/// A wall with the law its contacts obey and the groups of discs it touches.
struct WallSpec {
  Wall wall;
  ContactParams law;         // e.g. mu_w = 0.36, alpha = 0 for the platens
  std::uint8_t groups = 1;   // bit g set: discs of Group g touch this wall
};

/// Disc-wall contacts, with history keyed by (wall, disc id), ordered by wall then id.
struct WallContacts {
  struct Entry {
    std::uint32_t wall;
    std::uint32_t particle;  // array index, valid until a permute
    std::uint32_t id;
    ContactHistory history;
    ContactResult result;
    double nx, ny;           // unit normal from the disc to the wall
    double delta;            // m, overlap at the last force pass
  };
  std::vector<Entry> entries;

  /// Candidates: discs of the wall's groups whose gap to the wall is below skin. Keeps history.
  void rebuild(const Particles& p, const std::vector<WallSpec>& walls, double skin);

  /// Computes every wall contact and adds its force and torque to the discs (serial, in order).
  void apply(Particles& p, const std::vector<WallSpec>& walls, double dt);

  /// Force (N, per m) that the discs exert on wall w along its inward normal (> 0 when pushed).
  [[nodiscard]] double wall_load(std::uint32_t w) const;
  [[nodiscard]] std::size_t touching(std::uint32_t w) const;

 private:
  // apply()'s scratch, one wall's contacts at a time
  std::vector<ContactGeometry> geometry_;
  std::vector<ContactHistory> history_;
  std::vector<ContactResult> result_;
};

/// A membrane: discs linked in a chain. Links are linear springs with a dashpot, resisting only
/// stretching by default; each disc carries the pressure over half of each adjacent segment along the inward
/// chord normal, F_k = p t (1/2) R(x_{k+1} - x_{k-1}), R the rotation towards the inside.
struct MembraneChain {
  std::vector<std::uint32_t> ids;  // chain order
  std::vector<double> rest;        // m, rest length of link k (between ids[k] and ids[k+1])
  // no defaults for the link law and the pressure: membrane.* of the scene (attach_membranes)
  double k_link = 0.0;             // N/m, link stiffness
  double damping_ratio = 0.0;      // -, link dashpot as a fraction of critical
  double pressure = 0.0;           // Pa, follower pressure
  int inside = +1;                 // +1: the inside is to the right of the chain direction (R = -90
                                   // deg; a left membrane running bottom -> top), -1: to the left
                                   // (a right membrane running bottom -> top, a CCW closed ring)
  bool closed = false;             // last disc linked back to the first
  bool tension_only = true;        // links resist stretching only: a shortened link takes its new
                                   // length as its rest length, so the chain shrinks freely and
                                   // never stores compression (a membrane wrinkles rather than
                                   // carrying axial load); false: linear in tension and compression
  int wall_first = -1, wall_last = -1;  // walls whose vertical motion the end discs follow (-1: free)
  double local_damping = 0.0;      // -, Cundall local damping of the chain discs' motion: the chain
                                   // is a boundary device, not material; without it its discs rock
                                   // for a long time in the grooves of the specimen surface
  double surface_offset = 0.0;     // m, inward distance from the chain's centre line to the
                                   // specimen surface it loads (for the specimen area); 0: radius

  /// Adds link and pressure forces to the discs of the chain (and shortens the rest lengths of
  /// shortened links when tension_only).
  void apply(Particles& p);
  /// Cundall local damping of the chain discs: F -= local_damping |F| sign(v), per component, on
  /// the total force. Call once all forces are in.
  void damp(Particles& p) const;
  /// Sets every rest length to the current spacing; with cap_at_touching, at most the sum of the
  /// two radii (then a link is never slack across a gap a disc could pass).
  void reset_rest_lengths(const Particles& p, bool cap_at_touching = false);
  /// Link force (N, tension positive) of link k.
  [[nodiscard]] double link_force(const Particles& p, std::size_t k) const;
  /// Chain length (m): the sum of the distances between consecutive centres.
  [[nodiscard]] double length(const Particles& p) const;
};

/// Area (m^2) of the polygon with these vertices (shoelace; CCW positive).
double polygon_area(const std::vector<double>& xs, const std::vector<double>& ys);

}  // namespace mdem
