// The persistent contact list: candidate pairs with their history (shear and rolling springs)
// keyed by the two global ids, the contact-wise force kernels and the particle-wise gather.
//
// Results do not depend on the number of threads, the skin or when the list is rebuilt: every pair
// is oriented by id (i has the lower id), each contact is computed on its own, and each disc sums
// its contacts in the order of its partners' ids (an open candidate adds an exact zero).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mdem/aligned.hpp"
#include "mdem/cell_list.hpp"
#include "mdem/contact_law.hpp"
#include "mdem/integrate.hpp"
#include "mdem/particles.hpp"

namespace mdem {

/// Which law a pair obeys: the specimen law (SystemParams::specimen), the boundary law
/// (SystemParams::boundary), or none (the pair is dropped from the list).
enum class PairClass : std::uint8_t { specimen, boundary, excluded };

/// The class of every pair, chosen by the caller (the biaxial test's: mdem/biaxial/pair_classes.hpp):
/// by the groups of its two discs, except that with links_excluded two discs of one chain that are
/// next to each other in it (chain positions differing by one: a link joins them) are excluded.
/// The default: every pair a specimen pair.
struct PairClasses {
  static constexpr std::size_t groups = 3;                  // the values of Group
  std::array<PairClass, groups * groups> by_groups{};       // [g_i * groups + g_j], symmetric
  bool links_excluded = false;

  [[nodiscard]] PairClass of(const Particles& p, std::uint32_t i, std::uint32_t j) const {
    if (links_excluded && p.group[i] == p.group[j] && p.chain[i] >= 0 && p.chain[j] >= 0) {
      const int d = p.chain[i] - p.chain[j];
      if (d == 1 || d == -1) return PairClass::excluded;
    }
    return by_groups[std::size_t{p.group[i]} * groups + p.group[j]];
  }
};

/// The contact key: (min_id << 32) | max_id.
constexpr std::uint64_t contact_key(std::uint32_t id_a, std::uint32_t id_b) {
  const std::uint64_t lo = id_a < id_b ? id_a : id_b, hi = id_a < id_b ? id_b : id_a;
  return (lo << 32) | hi;
}

enum class Kernel : std::uint8_t { reference, fast };

/// What a force pass stores: everything (`all`), or only what the cycle itself needs
/// (`forces`: the forces and torques for the gather, result4, and the springs u_s, theta_r; not
/// fx, fy, torque, fn, ft, moment, state, which only the measures read). System::step(), whose
/// cycles nothing measures, stores `forces`.
enum class Store : std::uint8_t { all, forces };

/// Contact state bits.
enum ContactState : std::uint8_t { touching = 1, sliding = 2, rolling_slip = 4 };

struct ContactList {
  // pairs: specimen class in [0, n_specimen), boundary class in [n_specimen, size())
  aligned_vector<std::uint32_t> i, j;  // array indices (id[i] < id[j]), valid until a permute
  aligned_vector<std::uint64_t> key;   // contact_key(id[i], id[j])
  std::size_t n_specimen = 0;
  // history
  aligned_vector<double> u_s;      // m, shear spring
  aligned_vector<double> theta_r;  // rad, rolling spring
  // results of the last force pass
  aligned_vector<double> fx, fy;   // N, force on j (the force on i is its negative)
  aligned_vector<double> fn, ft;   // N, normal and shear force on j in the contact frame
  aligned_vector<double> moment;   // N m, rolling moment on i (-moment on j)
  aligned_vector<double> torque;   // N m, two per contact: torque[2c] on i, torque[2c + 1] on j
                                   // (a gather entry indexes it)
  aligned_vector<std::uint8_t> state;  // ContactState bits
  // the same forces and torques once more, four doubles a contact (fx, fy, torque_i, torque_j at
  // 4c ..) and four zeros after the last, what the sliced gather reads: one line for a contact's
  // four values where the arrays above need three, loaded eight contacts at a time and transposed
  // in place of three SIMD gathers (slow on AMD Zen). Every force pass writes it; compute_forces() (Store::all) also
  // the arrays above, System::step() it alone. After setting the arrays above by hand, call
  // copy_results_for_gather().
  aligned_vector<double> result4;
  // whether fx, fy, torque, fn, ft, moment and state are those of the last force pass (not after
  // System::step, which stores result4 only); the measures refuse them otherwise (require_measured)
  bool measured = true;
  // pair constants: what the law needs of the two discs besides their motion (the radii
  // r_i, r_j, r_i r_j / (r_i + r_j), sqrt(m_eff) in sqrt(kg)), read by the fast pass in place of
  // four gathers, two divisions and a square root a contact. Set by rebuild() and
  // rebuild_gather(); after changing radii call update_pair_constants() (System does, on
  // note_radius_growth()). The reference pass computes them from the discs every time.
  aligned_vector<double> pair_r_i, pair_r_j, pair_r_eff, pair_root_m;
  // gather (CSR): entries of disc k are gather_entry[gather_start[k] .. gather_start[k+1]),
  // each (contact << 1) | (1 if the disc is j), ordered by partner id
  std::vector<std::uint32_t> gather_start, gather_entry;
  // the same entries in slices of gather_lanes discs (sliced ELLPACK), the layout the gather runs
  // on: slice s (discs [gather_lanes s, gather_lanes (s + 1))) holds slice_width(s) slots, slot
  // by slot, gather_lanes entries each, a disc's entries in its CSR order. Entry u of disc
  // gather_lanes s + l is the place of its contact's record in result4 (4 c) at
  // slice_entry[slice_start[s] + gather_lanes u + l], and its side (1 if the disc is j) bit l of
  // slice_side[slice_start[s] / gather_lanes + u]; a padded slot has the zero record after the
  // last contact's (4 size()) and side 1. One branch per slice instead of one per disc, and no
  // arithmetic on the entries.
  static constexpr std::uint32_t gather_lanes = 8;
  static_assert(gather_lanes <= 8, "a slot's side bits are one byte");
  aligned_vector<std::uint32_t> slice_start;  // size slices + 1
  aligned_vector<std::uint32_t> slice_entry;
  aligned_vector<std::uint8_t> slice_side;
  // the contacts in increasing key order (kept from one rebuild to the next: the history merge
  // walks it)
  std::vector<std::uint32_t> key_order;
  // the pairs' keys, history and key order before the last rebuild, which merged them: kept, so
  // that the next rebuild swaps them in and writes over their pages (see fit())
  aligned_vector<std::uint64_t> old_key;
  aligned_vector<double> old_u_s, old_theta_r;
  std::vector<std::uint32_t> old_key_order;

  [[nodiscard]] std::size_t size() const { return i.size(); }
  /// The torques of contact c on its two discs (N m).
  [[nodiscard]] double& torque_i(std::size_t c) { return torque[2 * c]; }
  [[nodiscard]] double& torque_j(std::size_t c) { return torque[2 * c + 1]; }
  [[nodiscard]] double torque_i(std::size_t c) const { return torque[2 * c]; }
  [[nodiscard]] double torque_j(std::size_t c) const { return torque[2 * c + 1]; }
  [[nodiscard]] std::size_t slices() const { return slice_start.empty() ? 0 : slice_start.size() - 1; }
  [[nodiscard]] std::uint32_t slice_width(std::size_t s) const {
    return (slice_start[s + 1] - slice_start[s]) / gather_lanes;
  }

  /// Replaces the pairs with `pairs` (from candidate_pairs), carrying over the history of every
  /// pair already present, and rebuilds the gather. Each pair takes its class from `classes`;
  /// pairs of class `excluded` are dropped.
  void rebuild(const Particles& p, const std::vector<PairIndex>& pairs, const PairClasses& classes = {});
  /// Resets the results of the last force pass and rebuilds the gather from the pairs as they
  /// are (i, j, key, n_specimen and the history set directly, e.g. restored from a checkpoint).
  void rebuild_gather(const Particles& p);

  /// Contacts [begin, end): their pair constants again from the discs' radii and masses (the
  /// same bits as the reference pass computes).
  void update_pair_constants(const Particles& p, std::size_t begin, std::size_t end);

  /// The contacts in increasing key order: for sums that must not depend on the array order
  /// (key_order, or a fresh sort if the pairs were set without rebuild_gather(); the arrays'
  /// order if they were set without keys).
  [[nodiscard]] std::vector<std::uint32_t> contacts_in_key_order() const;

  /// result4 from fx, fy and torque (for callers that set those by hand).
  void copy_results_for_gather();

  /// The bytes the arrays hold (the pairs, the history, the results, the pair constants and both
  /// gathers' layouts).
  [[nodiscard]] std::size_t bytes() const {
    return bytes_held(i, j, key, u_s, theta_r, fx, fy, fn, ft, moment, torque, state, result4, pair_r_i, pair_r_j,
                      pair_r_eff, pair_root_m, gather_start, gather_entry, slice_start, slice_entry, slice_side,
                      key_order, old_key, old_u_s, old_theta_r, old_key_order);
  }

  /// Number of touching contacts (specimen and boundary) after the last force pass.
  [[nodiscard]] std::size_t touching_count(std::size_t begin, std::size_t end) const;

 private:
  /// rebuild_gather() with key_order already the contacts' key order.
  void gather_in_key_order(const Particles& p);
};

/// The SIMD target the contact passes (and the gather, the leapfrog) run on, as Highway names it
/// ("AVX3_DL", "AVX3", "AVX2", ...): the best one this CPU supports among those compiled.
const char* simd_target();

/// Runs every dispatched kernel on the SIMD target named `name` (Highway's name: "AVX3_DL",
/// "AVX2", "SSE4", ...) instead of the best this CPU supports, e.g. to time the AVX2 path on an
/// AVX-512 host; an empty name restores the best. False, and `choices` the targets there are, if
/// this build and CPU have no such target.
bool use_simd_target(const std::string& name, std::string& choices);

/// Software prefetching in the fast pass and the gather, for specimens whose arrays leave the
/// caches: what the hardware's stream prefetchers cannot foresee, the lines of the discs j the
/// pass gathers and of the records the gather reads. Hints only: every choice gives the same bits.
enum class Prefetch : std::uint8_t {
  automatic,  // by size: prefetch_discs_from, prefetch_records_from
  never,
  always,
};
/// From this many discs the pass prefetches its discs j: their motion (40 bytes a disc) no longer
/// fits a core's L2. BM_system_step_scaled on Zen 5 (1 MB of L2), 1 thread, the pass's prefetch
/// alone: about 1 % slower at 15840 discs (634 kB), 0.95x at 63360, 0.75x at 1M.
inline constexpr std::size_t prefetch_discs_from = 32768;
/// From this many contacts the gather prefetches its records (32 bytes a contact), on top of the
/// pass's: 4-9 % slower at 148k contacts (63360 discs), 0.95x at 594k (253440 discs), 0.89x at
/// 2.4M (1M discs). Both together, bench/ab.py 3 x 3: 0.77x / 0.90x at 253k discs (1 / 2 threads),
/// 0.67x / 0.67x at 1M.
inline constexpr std::size_t prefetch_records_from = 262144;
/// What the fast pass and the gather prefetch for a system of this size.
struct PrefetchPlan {
  bool discs_j = false;  // the pass: the motion of the discs j a few blocks ahead
  bool records = false;  // the gather: the records of the slots a few slots ahead
};
PrefetchPlan prefetch_plan(std::size_t discs, std::size_t contacts);
/// Sets the choice for every pass and gather of this process (benchmarks and tests; automatic by
/// default). Not thread-safe: call it outside the passes.
void use_prefetch(Prefetch choice);

/// Contact-wise pass over contacts [begin, end): computes every contact with the law of `p`
/// (variant v), updates its history and stores its results. Both kernels run the one law of
/// contact_law.hpp: the reference kernel one contact at a time on one thread, the fast kernel a
/// SIMD vector of contacts at a time (Highway, the widest target the CPU supports) on the OpenMP
/// threads. They give the same bits.
void pair_forces(const ContactParams& p, LawVariant v, const Particles& parts, ContactList& cl,
                 std::size_t begin, std::size_t end, double dt, Kernel kernel);
/// The same on the calling thread only (inside a parallel region: each thread its own block);
/// Store::forces leaves fn, ft, moment and state as they were (the fast kernel only; the caller
/// keeps cl.measured).
void pair_forces_block(const ContactParams& p, LawVariant v, const Particles& parts, ContactList& cl,
                       std::size_t begin, std::size_t end, double dt, Kernel kernel, Store store = Store::all);

/// Throws std::logic_error naming `who` unless cl's fn, ft, moment and state are those of its last
/// force pass (measure after System::compute_forces(), not after System::step()).
void require_measured(const ContactList& cl, const char* who);

/// Particle-wise gather: fx, fy, torque of every disc set to the sum over its contacts.
void gather_forces(Particles& parts, const ContactList& cl);
/// The same for the discs of slices [slice_begin, slice_end) (gather_lanes discs each, the last
/// one possibly short), on the calling thread only; not those with hold[k] != 0 (hold: nullptr
/// for none).
void gather_forces_block(Particles& parts, const ContactList& cl, std::size_t slice_begin,
                         std::size_t slice_end, const std::uint8_t* hold = nullptr);
/// The disc pass of a cycle: gather_forces_block() of slices [slice_begin, slice_end), each
/// vector of discs then moved by leapfrog_block() under the forces just summed, in registers:
/// the discs' arrays fx, fy, torque are neither written nor read (System::step(), whose cycles
/// nothing measures; the held discs, hold[k] != 0, are neither gathered nor moved). The same bits
/// as the two calls; returns leapfrog_block()'s largest squared distance (m^2), or squared speed.
double gather_and_step_block(Particles& parts, const ContactList& cl, std::size_t slice_begin, std::size_t slice_end,
                             double dt, double local_damping, const LeapfrogScope& scope);
/// The same for the discs listed (array indices), one at a time on the calling thread: the bits of
/// the sliced gather.
void gather_forces_discs(Particles& parts, const ContactList& cl, std::span<const std::uint32_t> discs);

}  // namespace mdem
