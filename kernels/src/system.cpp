#include "mdem/system.hpp"

#include "mdem/threading.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mdem/integrate.hpp"

namespace mdem {

namespace {
// The rebuild rule of system.hpp: a pair closes its gap by at most 2 d_disc, a disc and a wall by
// d_disc + d_wall (m; d_disc includes any radius growth). True while both stay within limit.
bool gaps_hold(double d_disc, double d_wall, double limit) { return 2.0 * d_disc <= limit && d_disc + d_wall <= limit; }

// The discs cell by cell in the order `cells`, keeping the counting-sort order inside each cell.
std::vector<std::uint32_t> discs_in_cell_order(const CellList& cl, const std::vector<std::uint32_t>& cells) {
  std::vector<std::uint32_t> order;
  order.reserve(cl.sorted.size());
  for (const std::uint32_t c : cells)
    order.insert(order.end(), cl.sorted.begin() + cl.cell_start[c], cl.sorted.begin() + cl.cell_start[c + 1]);
  return order;
}

// Discs a block of the disc pass gathers and moves: the unit the threads share the disc pass
// out in (BlockQueue) and the layout's parts are made of.
constexpr std::size_t slices_per_block = 32;
constexpr std::size_t disc_block = slices_per_block * ContactList::gather_lanes;

// The thread layout (System::layout()). The two phases of a cycle split the work alike (the
// contact pass by the part that computes each contact, the disc pass by the parts' disc blocks),
// so that a thread reads in one phase mostly what it wrote in the last. What it shares with the
// others is kept on few cache lines: on a host whose cores are far apart (a line passed between
// the two vCPUs of the Zen 5 host took 290-640 ns when they were), each line another core wrote
// costs a round trip. So the discs walls and membranes act on (thread 0 moves them) lie together
// at the end of the arrays, and in each part the discs with a partner in another part lie
// together at its start, as do the contacts that the part computes for such pairs. The layout
// has a fixed number of parts, whatever the thread count, so that the arrays' order (and so every
// file) is the same on any count (System::layout_parts parts); nt threads take layout_parts / nt
// parts each when nt divides it (else an even share of the contacts: the same bits, only more
// shared lines).

// Sorts `pairs` by key[q] (each < buckets), keeping the order of pairs of equal keys (a counting
// sort: the rebuild's two orders of the pairs, by disc i and by layout group).
void stable_counting_sort(std::vector<PairIndex>& pairs, const std::vector<std::uint32_t>& key, std::size_t buckets,
                          std::vector<PairIndex>& sorted) {
  std::vector<std::size_t> at(buckets + 1, 0);
  for (const std::uint32_t k : key) ++at[k + 1];
  for (std::size_t b = 1; b < at.size(); ++b) at[b] += at[b - 1];
  fit(sorted, pairs.size());
  for (std::size_t q = 0; q < pairs.size(); ++q) sorted[at[key[q]]++] = pairs[q];
  pairs.swap(sorted);  // sorted keeps the other buffer for the next sort
}
}  // namespace

void System::rebuild() {
  const auto t0 = std::chrono::steady_clock::now();
  Particles& p = particles;
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  const double cell = 2.0 * r_max + params.skin;
  cells_.build(p, cell);
  wall_contacts.rebuild(p, walls, params.skin);
  std::vector<PairIndex>& pairs = pairs_;
  if (params.reorder) {
    // discs sorted along a Z-order (Morton) curve of their cells: neighbours in space are close in
    // memory in both directions; then laid out in parts, one or more a thread (thread_layout).
    // The candidate pairs are listed cell by cell along the same curve (before the permutation,
    // then renumbered), and then by the part that computes them, so that a disc's contacts lie
    // near its own place and each thread's contacts belong to its own discs. Results do not
    // depend on the order.
    const std::vector<std::uint32_t> curve = z_order_cells(cells_.nx, cells_.ny);
    cells_.scan = curve;
    candidate_pairs(p, cells_, params.skin, team(), pairs_of_thread_, pairs);
    mark_held();  // the discs the wall contacts just found, and the membranes'
    const std::vector<std::uint32_t> order = thread_layout(discs_in_cell_order(cells_, curve), pairs);
    p.permute(order);  // cells_ now lists the old indices: it is built afresh at every rebuild
    for (WallContacts::Entry& e : wall_contacts.entries) e.particle = p.index_of[e.id];
    std::vector<std::uint32_t> where(order.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) where[order[k]] = k;
    for (PairIndex& q : pairs) q = {where[q.i], where[q.j]};
    // by the part that computes them, those across parts first in each, and in each of those
    // the pairs that touch now before those that do not: the open ones stay open for most of
    // the cycles to the next rebuild, and the fast pass skips the blocks of eight (four on
    // AVX2) it finds all open. In each group by disc i (two counting sorts, by i, then stably
    // by group), so that a block's discs i lie within a vector's width of each other: the fast
    // pass then loads them as one vector and permutes it, in place of a gather.
    std::vector<std::uint32_t>& key = pair_key_;
    fit(key, pairs.size());
    for (std::size_t q = 0; q < pairs.size(); ++q) key[q] = pairs[q].i;
    stable_counting_sort(pairs, key, p.size(), pairs_sorted_);
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const std::uint32_t a = pairs[q].i, b = pairs[q].j, pa = part_of(a), pb = part_of(b);
      const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a], reach = p.radius[a] + p.radius[b];
      const bool open = dx * dx + dy * dy >= reach * reach;
      key[q] = 4 * owner_part(pa, pb) + (pa == pb ? 2 : 0) + (open ? 1 : 0);
    }
    stable_counting_sort(pairs, key, 4 * layout_parts, pairs_sorted_);
  } else {
    candidate_pairs(p, cells_, params.skin, team(), pairs_of_thread_, pairs);
  }
  contacts.rebuild(p, pairs, params.pairs);
  x_build_.assign(p.x.begin(), p.x.end());
  y_build_.assign(p.y.begin(), p.y.end());
  wall_x_build_.resize(walls.size());
  wall_y_build_.resize(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    wall_x_build_[w] = walls[w].wall.px;
    wall_y_build_[w] = walls[w].wall.py;
  }
  stale_ = false;
  radii_changed_ = false;  // the rebuild computed the pair constants
  growth_since_build_ = 0.0;
  note_moved(0.0);
  reach_ = largest_reach();
  mark_boundary_discs();
  ++rebuilds;
  rebuild_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<std::uint32_t> System::thread_layout(std::vector<std::uint32_t> order,
                                                 const std::vector<PairIndex>& pairs) {
  const std::size_t n = particles.size();
  const auto held_from =
      std::stable_partition(order.begin(), order.end(), [&](std::uint32_t k) { return held_[k] == 0; });
  set_parts(static_cast<std::size_t>(held_from - order.begin()));
  // the parts, by the discs' places along the curve
  std::vector<std::uint32_t> part(n, layout_parts);
  for (std::uint32_t u = 0; u < layout_parts; ++u)
    for (std::size_t q = part_begin_[u]; q < part_begin_[u + 1]; ++q) part[order[q]] = u;
  std::vector<std::uint8_t> border(n, 0);
  for (const PairIndex& q : pairs)
    if (part[q.i] != part[q.j] && part[q.i] < layout_parts && part[q.j] < layout_parts)
      border[q.i] = border[q.j] = 1;
  for (std::uint32_t u = 0; u < layout_parts; ++u)
    std::stable_partition(order.begin() + static_cast<std::ptrdiff_t>(part_begin_[u]),
                          order.begin() + static_cast<std::ptrdiff_t>(part_begin_[u + 1]),
                          [&](std::uint32_t k) { return border[k] != 0; });
  return order;
}

void System::set_parts(std::size_t free_discs) {
  free_discs_ = free_discs;
  part_begin_.assign(layout_parts + 1, free_discs_);
  const std::size_t blocks = (free_discs_ + disc_block - 1) / disc_block;
  block_part_.assign(blocks, 0);
  for (std::uint32_t u = 0; u < layout_parts; ++u) {
    const Block b = thread_block(blocks, static_cast<int>(u), static_cast<int>(layout_parts));
    part_begin_[u] = std::min(free_discs_, disc_block * b.begin);
    for (std::size_t q = b.begin; q < b.end; ++q) block_part_[q] = static_cast<std::uint8_t>(u);
  }
}

std::uint32_t System::part_of(std::uint32_t k) const {
  return k < free_discs_ ? block_part_[k / disc_block] : layout_parts;
}

std::uint32_t System::owner_part(std::uint32_t pa, std::uint32_t pb) {
  const std::uint32_t lo = std::min(pa, pb), hi = std::max(pa, pb);
  return lo < layout_parts ? lo : (hi < layout_parts ? hi : 0);  // two held discs: part 0 (thread 0 moves them)
}

Block System::contact_block(int cls, std::size_t n, int t, int nt) const {
  const std::vector<std::size_t>& split = contact_split_[cls];
  if (split.empty() || nt < 1 || layout_parts % static_cast<std::uint32_t>(nt) != 0)
    return thread_block(n, t, nt, 8);
  const std::size_t per = layout_parts / static_cast<std::size_t>(nt), tt = static_cast<std::size_t>(t);
  return {split[tt * per], split[(tt + 1) * per]};
}

void System::mark_held() {
  const std::size_t n = particles.size();
  held_.assign(n, 0);
  for (const WallContacts::Entry& e : wall_contacts.entries)
    if (e.particle < n) held_[e.particle] = 1;
  for (const MembraneChain& m : membranes)
    for (const std::uint32_t id : m.ids)
      if (id < particles.index_of.size()) held_[particles.index_of[id]] = 1;
}

void System::mark_boundary_discs() {
  const std::size_t n = particles.size();
  mark_held();
  held_list_.clear();
  std::size_t free_discs = 0;  // past the last disc not held
  for (std::uint32_t k = 0; k < n; ++k) {
    if (held_[k]) held_list_.push_back(k);
    else free_discs = k + 1;
  }
  held_sig_ = boundary_signature();
  set_parts(free_discs);  // those thread_layout() made, if the arrays are in its order
  // each class's contacts by the part that computes them, if they are in that order
  const std::size_t classes[3] = {0, contacts.n_specimen, contacts.size()};
  for (int cls = 0; cls < 2; ++cls) {
    std::vector<std::size_t>& split = contact_split_[cls];
    split.assign(layout_parts + 1, classes[cls + 1] - classes[cls]);
    std::uint32_t at = 0;  // parts whose first contact is found
    bool ordered = params.reorder && contacts.j.size() == contacts.size();
    for (std::size_t c = classes[cls]; ordered && c < classes[cls + 1]; ++c) {
      const std::uint32_t o = owner_part(part_of(contacts.i[c]), part_of(contacts.j[c]));
      if (o + 1 < at) ordered = false;
      while (at <= o) split[at++] = c - classes[cls];
    }
    if (!ordered) split.clear();
  }
}

std::size_t System::boundary_signature() const {
  std::size_t s = wall_contacts.entries.size() * 1000003u + membranes.size();
  for (const MembraneChain& m : membranes) s = s * 31u + m.ids.size();
  return s;
}

System::BuildState System::build_state() const {
  BuildState b;
  b.x.assign(x_build_.begin(), x_build_.end());
  b.y.assign(y_build_.begin(), y_build_.end());
  b.wall_x = wall_x_build_;
  b.wall_y = wall_y_build_;
  b.growth = growth_since_build_;
  b.stale = stale_;
  return b;
}

void System::restore_build_state(const BuildState& b) {
  const std::size_t n = particles.size();
  bool fits = b.x.size() == n && b.y.size() == n && b.wall_x.size() == walls.size() &&
              b.wall_y.size() == walls.size() && contacts.i.size() == contacts.key.size() &&
              contacts.j.size() == contacts.key.size() && contacts.n_specimen <= contacts.size();
  for (std::size_t c = 0; fits && c < contacts.size(); ++c)
    fits = contacts.i[c] < n && contacts.j[c] < n &&
           contacts.key[c] == contact_key(particles.id[contacts.i[c]], particles.id[contacts.j[c]]);
  if (!fits) {
    stale_ = true;
    return;
  }
  x_build_.assign(b.x.begin(), b.x.end());
  y_build_.assign(b.y.begin(), b.y.end());
  wall_x_build_ = b.wall_x;
  wall_y_build_ = b.wall_y;
  growth_since_build_ = b.growth;
  contacts.rebuild_gather(particles);
  for (WallContacts::Entry& e : wall_contacts.entries) {
    e.particle = particles.index_of[e.id];
    e.nx = -walls[e.wall].wall.nx;
    e.ny = -walls[e.wall].wall.ny;
  }
  mark_boundary_discs();
  moved_known_ = false;  // measured afresh at the next force pass
  bound_known_ = false;  // and the speed bound starts from that measure
  reach_ = largest_reach();
  stale_ = b.stale;
}

double System::max_displacement2() const {
  const auto n = static_cast<std::ptrdiff_t>(particles.size());
  const double* x = particles.x.data();
  const double* y = particles.y.data();
  const double* xb = x_build_.data();
  const double* yb = y_build_.data();
  double d2 = 0.0;
#pragma omp parallel for reduction(max : d2) schedule(static) if (n > parallel_threshold)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const double dx = x[k] - xb[k], dy = y[k] - yb[k];
    d2 = std::max(d2, dx * dx + dy * dy);
  }
  return d2;
}

double System::wall_moved() const {
  double d_wall = 0.0;
  for (std::size_t w = 0; w < walls.size(); ++w)
    d_wall = std::max(d_wall, std::hypot(walls[w].wall.px - wall_x_build_[w],
                                         walls[w].wall.py - wall_y_build_[w]));
  return d_wall;
}

// The neighbour check by speed. The exact check reads every disc's place at the last rebuild
// (x_build_, y_build_: 16 bytes a disc a cycle). But a disc moves dt |v| a step, so the sum of
// dt max|v| over the steps since the rebuild bounds how far any disc went; while that bound
// leaves the exact check nothing to find, step() measures the discs' largest speed instead of
// their distances (in registers, from the velocities it has just computed), and the exact check
// runs only once the bound comes near the skin. The rebuilds come at the very cycles the exact
// check alone would call them: the bound only answers "no rebuild" where the exact check would
// (bound_clears() keeps a relative margin of 1e-6 for their roundings), and where it cannot
// answer, the distances are measured (once, max_displacement2(); then step() measures them
// itself until the rebuild). The bound grows by dt max|v| (1 + 1e-9), plus the positions' own
// rounding (an addition to a coordinate of magnitude up to reach_ + bound_, half an ulp each);
// the discs held are measured exactly every cycle. On the biaxial test's compression the bound
// settles 97.5 % of the cycles (the platens' travel calls most rebuilds, not the discs').
bool System::bound_clears(double bound, double d_wall) const {
  constexpr double margin = 1e-6;
  const double d_disc = bound * (1.0 + margin) + growth_since_build_, limit = params.skin * (1.0 - margin);
  return gaps_hold(d_disc, d_wall, limit);
}

bool System::needs_rebuild() const {
  if (stale_ || x_build_.size() != particles.size()) return true;
  const double d_wall = wall_moved();
  if (!moved_known_ && bound_known_ && bound_clears(bound_, d_wall)) return false;
  // the displacements the last integrate() measured on its way, or measured now
  const double d_disc = std::sqrt(moved_known_ ? moved2_ : max_displacement2()) + growth_since_build_;
  return !gaps_hold(d_disc, d_wall, params.skin);
}

bool System::threaded() const { return static_cast<std::ptrdiff_t>(particles.size()) > parallel_threshold; }

namespace {
// libomp's idle threads spin for KMP_BLOCKTIME (200 ms by default) after each parallel region
// before they sleep: once the governor has gone to one thread because the machine is busy, they
// would spin on the cores it needs (measured on a Zen 5 host with one spinning process beside:
// the adapted count 1.13-1.16x one thread, 1.00x with KMP_BLOCKTIME=0). So while the governor
// keeps one thread the blocktime is zero, and one region puts the idle threads to sleep at once;
// going back to more threads restores it (the next region wakes them). A waiting worker keeps the
// blocktime of its own last region: the master's kmp_set_blocktime() reaches the workers only in
// the regions it opens after, so each worker sets its own in that region. (With the master's
// alone, measured here in a standalone test and in the governor's windows, the workers spun on
// for the whole 200 ms after every switch to one thread: the governor's one-thread probe, 64
// cycles, then ran beside a spinning worker, found one thread 2x slower than it is and kept two
// threads on a busy machine.) With the master's blocktime zero, the regions opened while parked
// (the measures' loops, on the default team) also put their workers to sleep at once. libgomp's
// threads spin briefly (GOMP_SPINCOUNT) and need nothing.
#if defined(KMP_VERSION_MAJOR)
int saved_blocktime = -1;  // the blocktime before the first park (-1: never parked)
#endif
void park_idle_threads([[maybe_unused]] int n) {
#if defined(KMP_VERSION_MAJOR)
  if (saved_blocktime < 0) saved_blocktime = kmp_get_blocktime();
  kmp_set_blocktime(0);
#pragma omp parallel num_threads(n)
  {
    kmp_set_blocktime(0);
  }
#endif
}
void unpark_idle_threads() {
#if defined(KMP_VERSION_MAJOR)
  if (saved_blocktime >= 0) kmp_set_blocktime(saved_blocktime);
#endif
}
}  // namespace

int System::team() {
  const int all = omp_get_max_threads();
  if (!params.adapt_threads) return all;
  if (governor_.max_threads() != all) governor_ = ThreadGovernor(all);
  const int threads = governor_.threads();
  if (threads == 1 && last_team_ > 1) park_idle_threads(last_team_);
  if (threads > 1 && last_team_ == 1) unpark_idle_threads();
  last_team_ = threads;
  return threads;
}

void System::contact_pass(int t, int nt, Store store) {
  const double dt = params.dt;
  const std::size_t n_spec = contacts.n_specimen, n_bound = contacts.size() - n_spec;
  if (params.kernel == Kernel::reference && t != 0) return;  // one contact at a time, one thread
  const int share = params.kernel == Kernel::reference ? 1 : nt;
  const Block a = contact_block(0, n_spec, t, share), b = contact_block(1, n_bound, t, share);
  if (radii_changed_) {  // each thread its own contacts' constants, before it uses them
    contacts.update_pair_constants(particles, a.begin, a.end);
    contacts.update_pair_constants(particles, n_spec + b.begin, n_spec + b.end);
  }
  pair_forces_block(params.specimen, variant_for(params.specimen), particles, contacts, a.begin, a.end,
                    dt, params.kernel, store);
  pair_forces_block(params.boundary, variant_for(params.boundary), particles, contacts, n_spec + b.begin,
                    n_spec + b.end, dt, params.kernel, store);
}

void System::boundary_forces() {
  wall_contacts.apply(particles, walls, params.dt);
  for (MembraneChain& m : membranes) m.apply(particles);

  // the load the membrane end discs pass to the walls they are tied to
  end_load_.assign(walls.size(), 0.0);
  for_each_tied_end([&](std::uint32_t k, std::size_t w) {
    const Wall& wall = walls[w].wall;
    end_load_[w] -= particles.fx[k] * wall.nx + particles.fy[k] * wall.ny;
  });
  for (const MembraneChain& m : membranes) m.damp(particles);
}

void System::compute_forces() {
  const bool rebuilt = needs_rebuild();
  if (rebuilt) rebuild();
  if (held_sig_ != boundary_signature()) mark_boundary_discs();
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t ns = contacts.slices();
#pragma omp parallel if (threaded()) num_threads(team())
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    contact_pass(t, nt, Store::all);
#pragma omp barrier
    const Block b = thread_block(ns, t, nt);
    gather_forces_block(particles, contacts, b.begin, b.end);
  }
  radii_changed_ = false;
  contacts.measured = true;
  boundary_forces();
  // the governor times this cycle once integrate() ends it (unless it rebuilt)
  forces_seconds_ = rebuilt ? -1.0 : std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void System::step(const std::function<void()>& control) {
  const bool rebuilt = needs_rebuild();
  if (rebuilt) rebuild();
  if (held_sig_ != boundary_signature()) mark_boundary_discs();
  const auto t0 = std::chrono::steady_clock::now();
  // the disc pass: the slices of the discs not held (move_held_discs moves the others)
  const std::size_t lanes = ContactList::gather_lanes;
  const std::size_t ns = std::min(contacts.slices(), (free_discs_ + lanes - 1) / lanes);
  const double dt = params.dt, damping = params.local_damping;
  // the next cycle's neighbour check: by the discs' speeds while the bound, two steps at the last
  // speed further on, stays clear of the skin (a guess: where it fails, the check measures)
  const bool by_speed = bound_known_ && bound_clears(bound_ + 2.0 * dt * std::max(speed_, 0.0), wall_moved());
  const LeapfrogScope scope = by_speed ? LeapfrogScope{held_.data(), nullptr, nullptr, true}
                                       : LeapfrogScope{held_.data(), x_build_.data(), y_build_.data()};
  const int threads = threaded() ? team() : 1;
  BlockQueue blocks((ns + slices_per_block - 1) / slices_per_block, threads);
  // nothing measures a step's contacts: the fast pass stores their forces only (the reference all)
  const Store store = params.kernel == Kernel::fast ? Store::forces : Store::all;
  double d2 = 0.0, d2_held = 0.0;
#pragma omp parallel if (threads > 1) num_threads(threads) reduction(max : d2)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    contact_pass(t, nt, store);
#pragma omp barrier
    // thread 0 first: the discs walls and membranes act on (their forces, the boundary forces,
    // their step, the walls' step), while the others start on the rest
    if (t == 0) d2_held = move_held_discs(true, control);
    // each other disc: its forces, then its step, block by block (a thread's own blocks first),
    // its forces kept in registers from the one to the other
    std::size_t block = 0;
    while (blocks.next(t, block)) {
      const std::size_t s0 = block * slices_per_block, s1 = std::min(ns, s0 + slices_per_block);
      d2 = std::max(d2, gather_and_step_block(particles, contacts, s0, s1, dt, damping, scope));
    }
  }
  radii_changed_ = false;
  contacts.measured = store == Store::all;
  if (by_speed) {
    speed_ = std::sqrt(d2);
    // 2^-52 (2.22e-16) rounded up: an addition's rounding is at most half that of its result
    constexpr double ulp = 2.3e-16;
    const double rounding = ulp * (reach_ + 2.0 * bound_ + 2.0 * dt * speed_);
    bound_ = std::max(bound_ + dt * speed_ * (1.0 + 1e-9) + rounding, std::sqrt(d2_held));
    moved_known_ = false;
    ++speed_checked;
  } else {
    note_moved(std::max(d2, d2_held));
  }
  ++cycle;
  // the governor times the cycles alike: not those that rebuilt the contact list
  if (params.adapt_threads && !rebuilt)
    governor_.measured(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

void System::apply_end_constraints() {
  for_each_tied_end([&](std::uint32_t k, std::size_t w) {
    const Wall& wall = walls[w].wall;
    particles.vy[k] = wall.vy;
    particles.y[k] = wall.py;
  });
}

void System::integrate() {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = particles.size();
  const bool tracked = held_.size() == n && x_build_.size() == n;
  const LeapfrogScope scope = tracked ? LeapfrogScope{held_.data(), x_build_.data(), y_build_.data()} : LeapfrogScope{};
  double d2 = 0.0;
#pragma omp parallel if (threaded()) num_threads(team()) reduction(max : d2)
  {
    const Block b = thread_block(n, omp_get_thread_num(), omp_get_num_threads(), 8);
    d2 = leapfrog_block(particles, params.dt, params.local_damping, b.begin, b.end, scope);
  }
  if (tracked) {
    finish_integrate(d2);
    if (params.adapt_threads && forces_seconds_ >= 0.0)
      governor_.measured(forces_seconds_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    forces_seconds_ = -1.0;
    return;
  }
  // not built yet for these discs: everything moved above, nothing measured
  for (WallSpec& ws : walls) {
    ws.wall.px += params.dt * ws.wall.vx;
    ws.wall.py += params.dt * ws.wall.vy;
  }
  apply_end_constraints();
  moved_known_ = false;
  bound_known_ = false;
  ++cycle;
}

double System::move_held_discs(bool gather, const std::function<void()>& control) {
  if (gather) {
    gather_forces_discs(particles, contacts, held_list_);
    boundary_forces();
  }
  if (control) control();
  leapfrog_discs(particles, params.dt, params.local_damping, held_list_);
  for (WallSpec& ws : walls) {
    ws.wall.px += params.dt * ws.wall.vx;
    ws.wall.py += params.dt * ws.wall.vy;
  }
  apply_end_constraints();
  double d2 = 0.0;
  for (const std::uint32_t k : held_list_) {
    const double dx = particles.x[k] - x_build_[k], dy = particles.y[k] - y_build_[k];
    d2 = std::max(d2, dx * dx + dy * dy);
  }
  return d2;
}

void System::finish_integrate(double d2) {
  note_moved(std::max(d2, move_held_discs(false)));
  ++cycle;
}

void System::note_moved(double d2) {
  moved2_ = d2;
  moved_known_ = true;
  bound_ = std::sqrt(d2);
  bound_known_ = true;
}

double System::largest_reach() const {
  double r = 0.0;
  for (std::size_t k = 0; k < particles.size(); ++k) r = std::max(r, std::abs(particles.x[k]) + std::abs(particles.y[k]));
  return r;
}

double System::membrane_wall_load(std::uint32_t w) const {
  return w < end_load_.size() ? end_load_[w] : 0.0;
}

double System::kinetic_energy(int group) const {
  const Particles& p = particles;
  double e = 0.0;
  for (const std::uint32_t k : p.index_of) {  // id order: the same bits in any array order
    if (group >= 0 && p.group[k] != group) continue;
    if (p.inv_mass[k] > 0) e += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) / p.inv_mass[k];
    if (p.inv_inertia[k] > 0) e += 0.5 * p.omega[k] * p.omega[k] / p.inv_inertia[k];
  }
  return e;
}

}  // namespace mdem
