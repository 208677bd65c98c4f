// A DEM system: discs, their contacts, walls and membranes, and one cycle of the scheme.
//
// One cycle (Cundall & Strack): [rebuild the candidate pairs if a disc moved more than half the
// skin] -> contact-wise force pass -> particle-wise gather -> walls, links and pressure ->
// leapfrog -> boundary kinematics (walls move, membrane end discs follow the platens).
//
// step() runs a cycle in one parallel region: the contact pass, a barrier, then one pass over the
// discs that gathers each disc's forces and moves it, and measures how far it is from where it was
// at the last rebuild (the neighbour check of the next cycle), or, while the discs' speeds bound
// that distance well within the skin, only their largest speed (system.cpp: the same rebuilds).
// The discs that walls and membranes act on (a few hundred: membrane discs, discs near a wall)
// are held back in that pass: one thread
// gathers them, adds the boundary forces and moves them while the others start on the rest
// (BlockQueue: a thread that is late leaves its blocks to the others). With params.reorder each
// rebuild lays the arrays out for the threads (layout()): the held discs last, the others in parts
// that split both passes alike, what the parts share on few cache lines. compute_forces() then
// integrate() do the same arithmetic in two regions (for the measures a run takes between the
// two); both give the same bits on any number of threads.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "mdem/boundaries.hpp"
#include "mdem/cell_list.hpp"
#include "mdem/contacts.hpp"
#include "mdem/particles.hpp"
#include "mdem/threading.hpp"

namespace mdem {

/// No defaults here: the values come from the scene (mdem/biaxial/laws.hpp: scene_system, from the
/// parameter table mdem/scene_table.hpp); value-initialised, nothing moves (dt = 0).
struct SystemParams {
  ContactParams specimen;                   // law of the specimen pairs (e.g. two inner discs)
  ContactParams boundary;                   // law of the boundary pairs (e.g. a membrane disc and any other)
  PairClasses pairs;                        // which law each pair obeys (value-initialised: every pair the specimen's)
  double dt = 0.0;                          // s
  double skin = 0.0;                        // m, candidate-pair skin (0: a rebuild every cycle)
  double local_damping = 0.0;               // -, Cundall local damping (preparation only; 0 = off)
  Kernel kernel = Kernel::reference;        // contact-wise kernel (run.kernel)
  bool reorder = false;                     // sort the particle arrays into cell order at every rebuild
  bool adapt_threads = false;               // step() picks its thread count, up to omp_get_max_threads(), from
                                            // how fast its cycles run (ThreadGovernor); false: all of them
};

class System {
 public:
  Particles particles;
  ContactList contacts;
  std::vector<WallSpec> walls;
  WallContacts wall_contacts;
  std::vector<MembraneChain> membranes;
  SystemParams params;
  std::uint64_t cycle = 0;     // cycles done
  std::uint64_t rebuilds = 0;  // candidate-list rebuilds done
  double rebuild_seconds = 0.0;  // s, their wall time (cell list, candidate pairs, contact list, gather)
  std::uint64_t speed_checked = 0;  // step() cycles whose neighbour check was the speed bound's (system.cpp)

  /// Force the next compute_forces() to rebuild the candidate pairs. Call it after editing the
  /// system by hand: after moving discs (the neighbour check measures the displacements that
  /// integrate() makes, not edits of particles.x/y), adding discs, walls or membranes.
  void invalidate() { stale_ = true; }

  /// What decides when the candidate pairs are next rebuilt: the positions at the last rebuild
  /// and the radius growth since. With the particles, the contact pairs (i, j, key, history) and
  /// the wall contacts as they are, it restores a system exactly (checkpoints): the restored one
  /// rebuilds at the same cycles and keeps its arrays in the same order as the one saved, so even
  /// the order-dependent diagnostic sums come out bit for bit the same.
  struct BuildState {
    std::vector<double> x, y;            // m, disc positions at the last rebuild (array order)
    std::vector<double> wall_x, wall_y;  // m, wall reference points at the last rebuild
    double growth = 0.0;                 // m, radius growth since the last rebuild
    bool stale = true;                   // a rebuild is due at the next force pass
  };
  [[nodiscard]] BuildState build_state() const;
  /// Restores b (from build_state() of the system whose particles, contacts, walls and wall
  /// contacts this one now holds): rebuilds the contact gather and the wall contacts' array
  /// indices. A b that does not fit (other sizes) makes the next force pass rebuild instead.
  void restore_build_state(const BuildState& b);
  /// Tell the system that radii grew by up to dr (m) since the last call (radius-growth
  /// preparation): the growth uses up skin like a displacement does, and the next force pass
  /// computes the contacts' pair constants again.
  void note_radius_growth(double dr) {
    growth_since_build_ += dr;
    radii_changed_ = true;
  }

  /// Rebuild if needed, then all forces and torques of the current state.
  void compute_forces();
  /// Leapfrog step and boundary kinematics.
  void integrate();
  /// compute_forces() + integrate() in one pass over the discs: the same bits. The fast kernel
  /// stores the contacts' forces only: their fn, ft, moment and state stay those of the last
  /// compute_forces() (contacts.measured false until the next). Nor are the discs' sums stored:
  /// particles.fx, fy and torque hold this cycle's forces only for the discs walls and membranes
  /// act on; the others' move each disc straight from the gather to its step, and are those of
  /// the last compute_forces() (or the state read in).
  void step() { step(nullptr); }
  /// The same, with `control` called where a caller of compute_forces() then integrate() acts
  /// between the two: once this cycle's wall loads and membrane end loads are known (wall_load,
  /// membrane_wall_load, the wall contacts' results), before the walls and the discs walls and
  /// membranes act on move. It runs on one thread while the others move the rest of the discs: it
  /// may read the walls, their contacts and those discs, and set the walls' velocities (a servo);
  /// it must not throw.
  void step(const std::function<void()>& control);

  /// Force along the wall's inward normal that the discs exert on wall w (N per m), contacts only.
  [[nodiscard]] double wall_load(std::uint32_t w) const { return wall_contacts.wall_load(w); }
  /// Force that the membrane end discs tied to wall w exert on it along the inward normal (N per m).
  [[nodiscard]] double membrane_wall_load(std::uint32_t w) const;

  /// How the last rebuild laid the arrays out for the threads (params.reorder; system.cpp, "The
  /// thread layout"): the discs not held in [0, free_discs), in `parts` parts of whole disc
  /// blocks (part u: [part_begin[u], part_begin[u + 1]), part_begin[parts] = free_discs), the
  /// discs walls and membranes act on after them; each part's discs with a candidate partner in
  /// another part first. Each class's contacts (0 specimen, 1 boundary; indices relative to the
  /// class) by the part that computes them, the lower of its two discs' parts (a held disc's
  /// contact with a disc not held: that disc's; two held discs: part 0), those across parts first:
  /// part u's in [contact_split[cls][u], contact_split[cls][u + 1]) (empty: the contacts are not
  /// in that order, and the threads share them evenly).
  static constexpr std::uint32_t layout_parts = 4;
  struct Layout {
    std::size_t free_discs = 0;
    std::vector<std::size_t> part_begin;
    std::vector<std::size_t> contact_split[2];
  };
  [[nodiscard]] Layout layout() const { return {free_discs_, part_begin_, {contact_split_[0], contact_split_[1]}}; }

  /// Whether compute_forces/integrate/step thread this system (more discs than parallel_threshold).
  [[nodiscard]] bool threaded() const;

  /// The thread count chooser of params.adapt_threads.
  [[nodiscard]] const ThreadGovernor& governor() const { return governor_; }

  /// Kinetic energy (J per m), translational plus rotational, of the discs in `group` (all if < 0).
  [[nodiscard]] double kinetic_energy(int group = -1) const;

 private:
  void rebuild();
  /// The array order of a rebuild with params.reorder, from `order` (the discs, by their current
  /// index, along the Z curve of the cells), the candidate pairs (current indices) and held_
  /// (mark_held() on the current arrays): the discs walls and membranes act on last, the others
  /// in layout_parts parts of whole disc blocks, each part's discs with a candidate partner in
  /// another part first (see layout_parts).
  [[nodiscard]] std::vector<std::uint32_t> thread_layout(std::vector<std::uint32_t> order,
                                                         const std::vector<PairIndex>& pairs);
  /// The layout's parts for discs [0, free_discs) not held (free_discs_, part_begin_).
  void set_parts(std::size_t free_discs);
  /// Part of disc k (array index) in the layout of the last rebuild: layout_parts for a held disc
  /// (or any disc past free_discs_).
  [[nodiscard]] std::uint32_t part_of(std::uint32_t k) const;
  /// The part that computes a contact between discs a and b (their parts pa, pb): the lower.
  [[nodiscard]] static std::uint32_t owner_part(std::uint32_t pa, std::uint32_t pb);
  /// Contacts [begin, end) of class `cls` (0 specimen, 1 boundary; begin, end relative to the
  /// class) that thread t of nt computes: its parts' contacts if the list is in the layout's
  /// order and nt divides layout_parts, else an even share.
  [[nodiscard]] Block contact_block(int cls, std::size_t n, int t, int nt) const;
  [[nodiscard]] bool needs_rebuild() const;
  /// The largest distance (m) a wall's reference point moved since the last rebuild.
  [[nodiscard]] double wall_moved() const;
  /// Whether discs that each moved at most `bound` (m) since the last rebuild, and walls that
  /// moved d_wall, leave the exact neighbour check no rebuild to call for (with room for its
  /// rounding: true only where it would say no).
  [[nodiscard]] bool bound_clears(double bound, double d_wall) const;
  /// The largest squared displacement (m^2) of a disc from its place at the last rebuild.
  [[nodiscard]] double max_displacement2() const;
  /// held_: the discs in a wall contact or on a membrane.
  void mark_held();
  /// Marks the discs that walls and membranes act on (held back in the disc pass of step()), and
  /// the layout's parts and contact splits that go with the arrays.
  void mark_boundary_discs();
  /// What mark_boundary_discs() depends on, in short (the sizes of the wall contacts and chains):
  /// a change without a rebuild (walls or membranes edited) marks them again.
  [[nodiscard]] std::size_t boundary_signature() const;
  /// The threads of this cycle's parallel regions.
  [[nodiscard]] int team();
  /// The contact pass of thread t of nt (a static block of each pair class).
  void contact_pass(int t, int nt, Store store);
  /// Walls, membrane links and pressure, the end loads and the membranes' damping (serial).
  void boundary_forces();
  /// The held discs' cycle after the contact pass (with `gather`: their forces and the boundary
  /// forces first, then `control` if any, else only the step): their step, the walls', the
  /// membrane ends'. Returns the held discs' largest squared displacement from the last rebuild
  /// (m^2).
  double move_held_discs(bool gather, const std::function<void()>& control = nullptr);
  /// The rest of integrate() after the discs not held moved, d2 their largest squared
  /// displacement: move_held_discs(false), the neighbour check's value, the cycle count.
  void finish_integrate(double d2);
  /// The neighbour check's state once d2 (m^2) is every disc's largest squared distance from the
  /// last rebuild, measured: moved2_, and the speed bound started from it.
  void note_moved(double d2);
  /// The largest |x| + |y| of a disc (m): the scale of the positions' rounding (reach_).
  [[nodiscard]] double largest_reach() const;
  void apply_end_constraints();
  /// f(array index, wall index) for every membrane end disc tied to a wall.
  template <class F>
  void for_each_tied_end(F&& f) const {
    for (const MembraneChain& m : membranes) {
      if (m.ids.empty()) continue;
      if (m.wall_first >= 0) f(particles.index_of[m.ids.front()], static_cast<std::size_t>(m.wall_first));
      if (m.wall_last >= 0) f(particles.index_of[m.ids.back()], static_cast<std::size_t>(m.wall_last));
    }
  }

  bool stale_ = true;
  bool radii_changed_ = false;  // the contacts' pair constants are due again (note_radius_growth)
  double growth_since_build_ = 0.0;  // m
  double moved2_ = 0.0;       // m^2, max_displacement2() after the last integrate()
  bool moved_known_ = false;  // moved2_ is that of the current positions
  // The speed bound (system.cpp, "The neighbour check by speed"): no disc is further than bound_
  // from its place at the last rebuild (if bound_known_); speed_ is the largest speed of a disc
  // not held in the last step that measured it (m/s; -1 none), reach_ the largest |x| + |y| of a
  // disc at the last rebuild (m: the positions' rounding).
  double bound_ = 0.0;
  bool bound_known_ = false;
  double speed_ = -1.0;
  double reach_ = 0.0;
  aligned_vector<std::uint8_t> held_;     // per disc: 1 if walls or membranes act on it
  std::vector<std::uint32_t> held_list_;  // those discs, by array index
  std::size_t held_sig_ = 0;              // boundary_signature() when they were marked
  // The thread layout (params.reorder): discs [0, free_discs_) are not held (those after are),
  // split into layout_parts parts of whole disc blocks (part u: [part_begin_[u], part_begin_[u + 1]));
  // the contacts of each class in the order of the part that computes them, part u's in
  // [contact_split_[cls][u], contact_split_[cls][u + 1]) of the class (empty: not in that order).
  std::size_t free_discs_ = 0;
  std::vector<std::size_t> part_begin_;
  std::vector<std::uint8_t> block_part_;  // the part of each disc block of [0, free_discs_)
  std::vector<std::size_t> contact_split_[2];
  ThreadGovernor governor_;
  int last_team_ = 0;  // team() the cycle before (the governor's idle threads are parked on 1)
  double forces_seconds_ = -1.0;  // s, the last compute_forces() (< 0: it rebuilt, or none since integrate())
  CellList cells_;
  // the rebuild's lists of candidate pairs (the pairs, each thread's, the counting sorts' other
  // buffer, their keys): kept from one rebuild to the next, which writes over their pages (fit())
  std::vector<PairIndex> pairs_, pairs_sorted_;
  std::vector<std::vector<PairIndex>> pairs_of_thread_;
  std::vector<std::uint32_t> pair_key_;
  aligned_vector<double> x_build_, y_build_;
  std::vector<double> wall_x_build_, wall_y_build_;
  std::vector<double> end_load_;  // per wall, from the last force pass
};

}  // namespace mdem
