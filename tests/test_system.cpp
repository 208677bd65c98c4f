// Tests of one cycle of the System (kernels/include/mdem/system.hpp): step() in one pass over the
// discs gives the bits of compute_forces() then integrate(), on 1, 2 and 3 threads, with walls, a
// membrane chain and local damping acting; the neighbour check that integrate() folds into the
// leapfrog rebuilds exactly when a disc has moved half the skin from where it was at the last
// rebuild, measured here from the build positions System reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "mdem/stress.hpp"
#include "mdem/system.hpp"
#include "packing_support.hpp"

namespace mdem {
namespace {

using test::BoxSpec;
using test::make_box;
using test::same_bits;
using test::Threads;

/// "" if every disc (by id) and every wall is bit for bit the same in a and b, else the first
/// difference. With `forces` false, the discs' motion only: System::step() does not store the
/// forces of the discs it moves straight from the gather (a difference in them would show in
/// their velocities the same cycle).
std::string first_disc_or_wall_difference(const System& a, const System& b, bool forces = true) {
  if (std::string d = test::first_disc_difference(a, b, forces); !d.empty()) return d;
  for (std::size_t w = 0; w < a.walls.size(); ++w)
    if (!same_bits(a.walls[w].wall.py, b.walls[w].wall.py) || !same_bits(a.wall_load(w), b.wall_load(w)))
      return "wall " + std::to_string(w);
  return {};
}

// A lid squeezing a packing with a membrane chain across it out sideways: wall contacts, links,
// the chain's pressure and local damping, boundary pairs, rebuilds every few cycles.
BoxSpec squeezed_box() {
  BoxSpec spec;
  spec.nx = 31;  // 713 discs: the last block of the disc pass is not a whole vector
  spec.ny = 23;
  spec.chain_row = 9;
  spec.side_walls = false;
  spec.lid_speed = 0.5;  // m/s
  spec.seed = 33;
  return spec;
}

TEST(SystemCycle, StepGivesTheBitsOfComputeForcesThenIntegrate) {
  ASSERT_TRUE(test::every_loop_threaded()) << "MDEM_PARALLEL_THRESHOLD=0 threads every loop";
  // the chain across the middle, and the chain on the floor (its discs in wall contacts too)
  for (const int chain_row : {9, 0}) {
    BoxSpec spec = squeezed_box();
    spec.chain_row = chain_row;
    System initial = make_box(spec);
    initial.membranes[0].pressure = 2.0e4;  // Pa: the chain's follower pressure acts too
    initial.params.local_damping = 0.3;     // the damped leapfrog
    for (const int threads : {1, 2, 3}) {
      const Threads t(threads);
      System fused = initial, split = initial;
      for (int n = 0; n < 1500; ++n) {
        fused.step();
        split.compute_forces();
        split.integrate();
        if (n % 100 == 99) {
          const std::string diff = first_disc_or_wall_difference(fused, split, false);
          ASSERT_TRUE(diff.empty()) << "chain row " << chain_row << ", " << threads << " threads, cycle " << n + 1
                                    << ": " << diff;
        }
      }
      EXPECT_EQ(fused.rebuilds, split.rebuilds);
      EXPECT_GT(fused.rebuilds, 10u) << "the lid made the discs move: rebuilds were exercised";
      EXPECT_EQ(fused.cycle, 1500u);
    }
  }
}

TEST(SystemCycle, StepWithAControlGivesTheBitsOfAControlBetweenTheTwoHalves) {
  // a servo on the lid (its speed from this cycle's wall and membrane end loads), run inside
  // step() and between compute_forces() and integrate(): the same bits
  ASSERT_TRUE(test::every_loop_threaded()) << "MDEM_PARALLEL_THRESHOLD=0 threads every loop";
  System initial = make_box(squeezed_box());
  initial.membranes[0].pressure = 2.0e4;  // Pa
  for (const int threads : {1, 2}) {
    const Threads t(threads);
    System fused = initial, split = initial;
    const auto servo = [](System& s) {
      s.walls[1].wall.vy = -0.5 + 2.0e-6 * (s.wall_load(1) + s.membrane_wall_load(1));  // m/s
    };
    double slowest = 0.0;
    for (int n = 0; n < 600; ++n) {
      fused.step([&] { servo(fused); });
      split.compute_forces();
      servo(split);
      split.integrate();
      slowest = std::max(slowest, fused.walls[1].wall.vy);
    }
    const std::string diff = first_disc_or_wall_difference(fused, split, false);
    EXPECT_TRUE(diff.empty()) << threads << " threads: " << diff;
    EXPECT_TRUE(same_bits(fused.walls[1].wall.vy, split.walls[1].wall.vy));
    EXPECT_GT(slowest, -0.5) << "the load slowed the lid: the control saw it";
  }
}

TEST(SystemCycle, StepStoresTheForcesOnlyAndTheMeasuresSayIt) {
  // step() leaves the contacts' fn, ft, moment and state as the last compute_forces() stored
  // them; a measure taken then is refused by name, and one compute_forces() makes them current
  // (the values of a step-by-step run's pass in the same cycle).
  System s = make_box(squeezed_box());
  for (int n = 0; n < 50; ++n) s.step();
  System measured = s;
  ASSERT_FALSE(s.contacts.measured);
  try {
    (void)pair_stress(s.particles, s.contacts, 0, s.contacts.size(), 1.0);
    FAIL() << "pair_stress after step() did not throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("pair_stress"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("System::step"), std::string::npos) << e.what();
  }
  measured.compute_forces();
  ASSERT_TRUE(measured.contacts.measured);
  const StressResult r = pair_stress(measured.particles, measured.contacts, 0, measured.contacts.size(), 1.0);
  EXPECT_GT(measured.contacts.touching_count(0, measured.contacts.size()), 100u);
  EXPECT_GT(r.sigma(1, 1), 0.0) << "the lid squeezes the packing (compression positive)";
}

TEST(SystemCycle, AdaptedThreadCountsGiveTheBitsOfOneThread) {
  // params.adapt_threads switches between 1 and 2 threads during the run (its probes): no bit
  // changes
  ASSERT_TRUE(test::every_loop_threaded()) << "MDEM_PARALLEL_THRESHOLD=0 threads every loop";
  const System initial = make_box(squeezed_box());
  System one = initial, adapted = initial;
  adapted.params.adapt_threads = true;
  {
    const Threads t(1);
    for (int n = 0; n < 3000; ++n) one.step();
  }
  {
    const Threads t(2);
    for (int n = 0; n < 3000; ++n) adapted.step();
  }
  EXPECT_GT(adapted.governor().seconds_per_cycle(1), 0.0) << "it tried 1 thread";
  EXPECT_GT(adapted.governor().seconds_per_cycle(2), 0.0) << "and 2";
  const std::string diff = first_disc_or_wall_difference(one, adapted);
  EXPECT_TRUE(diff.empty()) << diff;
}

TEST(SystemCycle, TheThreadLayoutKeepsWhatThreadsShareTogether) {
  // After each rebuild (system.cpp, "The thread layout"): the discs walls and membranes act on at
  // the end of the arrays, the others in parts of whole 256-disc blocks, each part's discs with
  // a partner in another part at its start; the contacts of each class in the order of the part
  // that computes them, those across parts first in each, and in each of those by disc i (the
  // touching pairs, then the open ones). And the same order on 1 and 2 threads.
  BoxSpec spec = squeezed_box();
  spec.nx = 48;  // 1920 discs: 6 blocks of the disc pass not held, parts of 1 or 2 blocks
  spec.ny = 40;
  spec.chain_row = 20;
  System one = make_box(spec), two = one;
  ASSERT_TRUE(one.params.reorder);
  for (int n = 0; n < 400; ++n) {
    {
      const Threads t(1);
      one.step();
    }
    const Threads t(2);
    two.step();
  }
  ASSERT_GT(two.rebuilds, 5u);
  EXPECT_TRUE(std::equal(one.particles.id.begin(), one.particles.id.end(), two.particles.id.begin()));
  const System& s = two;
  const Particles& p = s.particles;
  const System::Layout l = s.layout();
  const std::size_t n = p.size(), parts = System::layout_parts;
  ASSERT_EQ(l.part_begin.size(), parts + 1);
  // held: the discs within the skin of a wall (as at the last rebuild: the wall contacts) and the
  // membrane discs
  std::vector<int> held(n, 0);
  for (const WallContacts::Entry& e : s.wall_contacts.entries) held[e.particle] = 1;
  for (const std::uint32_t id : s.membranes[0].ids) held[p.index_of[id]] = 1;
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(held[k], k >= l.free_discs ? 1 : 0) << "disc " << k;
  EXPECT_GT(n - l.free_discs, 48u) << "the chain and the discs along floor and lid";
  EXPECT_EQ(l.part_begin[0], 0u);
  EXPECT_EQ(l.part_begin[parts], l.free_discs);
  for (std::size_t u = 0; u + 1 < parts; ++u) {
    EXPECT_LE(l.part_begin[u], l.part_begin[u + 1]);
    EXPECT_EQ(l.part_begin[u + 1] % 256, l.part_begin[u + 1] == l.free_discs ? l.free_discs % 256 : 0u);
  }
  const auto part = [&](std::uint32_t k) {
    std::uint32_t u = 0;
    while (u < parts && k >= l.part_begin[u + 1]) ++u;
    return u;  // parts for a held disc
  };
  // a part's discs with a partner in another part (the contacts are a subset of the candidate
  // pairs the layout used, but the links excluded are between held discs) come first
  std::vector<int> border(n, 0);
  std::size_t across = 0;
  for (std::size_t c = 0; c < s.contacts.size(); ++c) {
    const std::uint32_t pi = part(s.contacts.i[c]), pj = part(s.contacts.j[c]);
    if (pi != pj && pi < parts && pj < parts) border[s.contacts.i[c]] = border[s.contacts.j[c]] = 1, ++across;
  }
  EXPECT_GT(across, 20u) << "the parts meet";
  for (std::size_t u = 0; u < parts; ++u)
    for (std::size_t k = l.part_begin[u]; k + 1 < l.part_begin[u + 1]; ++k)
      EXPECT_GE(border[k], border[k + 1]) << "part " << u << ", disc " << k;
  // contacts by the part that computes them
  const std::size_t from[3] = {0, s.contacts.n_specimen, s.contacts.size()};
  for (int cls = 0; cls < 2; ++cls) {
    const std::vector<std::size_t>& split = l.contact_split[cls];
    ASSERT_EQ(split.size(), parts + 1) << "class " << cls << " is in the layout's order";
    EXPECT_EQ(split[0], 0u);
    EXPECT_EQ(split[parts], from[cls + 1] - from[cls]);
    for (std::uint32_t u = 0; u < parts; ++u) {
      bool crossing = true;  // still among the part's contacts across parts
      int descents = 0;      // in the group so far: i falls once, from the touching to the open pairs
      for (std::size_t c = from[cls] + split[u]; c < from[cls] + split[u + 1]; ++c) {
        const std::uint32_t pi = part(s.contacts.i[c]), pj = part(s.contacts.j[c]);
        const std::uint32_t owner = std::min(pi, pj) < parts ? std::min(pi, pj) : 0;
        ASSERT_EQ(owner, u) << "class " << cls << ", contact " << c;
        if (pi == pj && crossing) {
          crossing = false;
          descents = 0;
        } else if (pi != pj) {
          EXPECT_TRUE(crossing) << "class " << cls << ", contact " << c << " across parts after one within";
        }
        if (c > from[cls] + split[u] && s.contacts.i[c] < s.contacts.i[c - 1] && (pi != pj) == crossing &&
            (part(s.contacts.i[c - 1]) != part(s.contacts.j[c - 1])) == crossing)
          ++descents;
        EXPECT_LE(descents, 1) << "class " << cls << ", contact " << c << ": by disc i, touching then open";
      }
    }
  }
}

TEST(SystemCycle, RebuildsExactlyWhenADiscMovedHalfTheSkin) {
  // Before every cycle: is a rebuild due by the rule of system.hpp, from the positions now and
  // those at the last rebuild (build_state)? The count of rebuilds must follow, whether step()
  // measured the distances or bounded them by the speeds.
  ASSERT_TRUE(test::every_loop_threaded()) << "MDEM_PARALLEL_THRESHOLD=0 threads every loop";
  const Threads t(2);
  System s = make_box(squeezed_box());
  s.step();  // the first build
  std::uint64_t due = 0;
  const int cycles = 2000;
  for (int n = 0; n < cycles; ++n) {
    const System::BuildState b = s.build_state();
    double d_disc = 0.0;
    for (std::size_t k = 0; k < s.particles.size(); ++k)
      d_disc = std::max(d_disc, std::hypot(s.particles.x[k] - b.x[k], s.particles.y[k] - b.y[k]));
    double d_wall = 0.0;
    for (std::size_t w = 0; w < s.walls.size(); ++w)
      d_wall = std::max(d_wall, std::hypot(s.walls[w].wall.px - b.wall_x[w], s.walls[w].wall.py - b.wall_y[w]));
    const double skin = s.params.skin;
    // not on the threshold itself, where the order of the square root could decide
    const double margin = 1e-12;
    const bool clearly_due = 2.0 * d_disc > skin * (1 + margin) || d_disc + d_wall > skin * (1 + margin);
    const bool clearly_not = 2.0 * d_disc < skin * (1 - margin) && d_disc + d_wall < skin * (1 - margin);
    const std::uint64_t before = s.rebuilds;
    s.step();
    if (clearly_due) {
      EXPECT_EQ(s.rebuilds, before + 1) << "cycle " << n << ": a disc moved " << d_disc << " m";
      ++due;
    }
    if (clearly_not) {
      EXPECT_EQ(s.rebuilds, before) << "cycle " << n << ": at most " << d_disc << " m";
    }
  }
  EXPECT_GT(due, 20u);
  // most of those checks were the speed bound's (system.cpp, "The neighbour check by speed"),
  // which read no build position (1866 of the 2000 here), and it handed the cycles near a rebuild
  // to the exact check: the rule above held on both
  EXPECT_GT(s.speed_checked, static_cast<std::uint64_t>(cycles) / 2);
  EXPECT_LT(s.speed_checked + due, static_cast<std::uint64_t>(cycles));
}

TEST(SystemCycle, HandMovedDiscsNeedInvalidate) {
  // integrate() measures the displacements it makes; a disc moved by hand beyond half the skin
  // is rebuilt for once invalidate() says so: it then meets the disc it was moved onto.
  System s = make_box(squeezed_box());
  s.step();
  const std::uint32_t a = s.particles.index_of[0], b = s.particles.index_of[200];
  s.particles.x[a] = s.particles.x[b];
  s.particles.y[a] = s.particles.y[b] + 1.5 * s.particles.radius[b];
  s.invalidate();
  const std::uint64_t before = s.rebuilds;
  s.compute_forces();
  EXPECT_EQ(s.rebuilds, before + 1);
  bool found = false;
  for (std::size_t c = 0; c < s.contacts.size(); ++c)
    found = found || s.contacts.key[c] == contact_key(0, 200);
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace mdem
