// Tests of the persistent contact list (kernels/include/mdem/contacts.hpp) and of the claim in
// its header: results do not depend on the number of threads, the skin, when the list is rebuilt
// or how the particle arrays are ordered. Also the reference kernel against the fast one, the
// pair classes, the history merge and the gather.
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mdem/contacts.hpp"
#include "mdem/system.hpp"
#include "packing_support.hpp"

namespace mdem {
namespace {

using test::BoxSpec;
using test::make_box;
using test::same_bits;
using test::Threads;

constexpr double eps = std::numeric_limits<double>::epsilon();

// Every disc (by id), every touching contact (by key) and every touching wall contact of b
// bit for bit equal to a's. Returns a description of the first difference, empty if none.
std::string first_difference(const System& a, const System& b) {
  std::ostringstream why;
  if (std::string d = test::first_disc_difference(a, b); !d.empty()) return d;
  auto touching = [](const System& s) {
    std::map<std::uint64_t, test::ContactRecord> m;
    for (const auto& [k, r] : test::contacts_by_key(s.contacts)) {
      if (r.state & ContactState::touching) m[k] = r;
      else if (r.u_s != 0.0 || r.theta_r != 0.0) m[k] = r;  // an open contact must have forgotten
    }
    return m;
  };
  const auto ca = touching(a), cb = touching(b);
  if (ca.size() != cb.size()) {
    why << "touching contacts: " << ca.size() << " vs " << cb.size();
    return why.str();
  }
  for (const auto& [k, ra] : ca) {
    const auto it = cb.find(k);
    if (it == cb.end()) {
      why << "contact " << (k >> 32) << "-" << (k & 0xffffffffu) << " missing";
      return why.str();
    }
    const auto& rb = it->second;
    const double xa[9] = {ra.u_s, ra.theta_r, ra.fn, ra.ft, ra.moment, ra.fx, ra.fy, ra.torque_i, ra.torque_j};
    const double xb[9] = {rb.u_s, rb.theta_r, rb.fn, rb.ft, rb.moment, rb.fx, rb.fy, rb.torque_i, rb.torque_j};
    for (int f = 0; f < 9; ++f)
      if (!same_bits(xa[f], xb[f]) || ra.state != rb.state) {
        why << "contact " << (k >> 32) << "-" << (k & 0xffffffffu) << " field " << f << ": "
            << xa[f] << " vs " << xb[f];
        return why.str();
      }
  }
  auto walls = [](const System& s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, WallContacts::Entry> m;
    for (const auto& [k, e] : test::wall_contacts_by_id(s.wall_contacts))
      if (e.result.touching) m[k] = e;
    return m;
  };
  const auto wa = walls(a), wb = walls(b);
  if (wa.size() != wb.size()) return "touching wall contacts differ in number";
  for (const auto& [k, ea] : wa) {
    const auto it = wb.find(k);
    if (it == wb.end()) return "wall contact missing";
    const auto& eb = it->second;
    if (!same_bits(ea.history.u_s, eb.history.u_s) || !same_bits(ea.result.fn, eb.result.fn) ||
        !same_bits(ea.result.ft, eb.result.ft) || !same_bits(ea.result.torque_i, eb.result.torque_i))
      return "wall contact differs";
  }
  return {};
}

// One cycle as compute_forces() then integrate(): the bits of System::step(), with the contacts'
// fn, ft, moment and state stored (step() stores the forces only), for the cycles a test reads.
void measured_cycle(System& s) {
  s.compute_forces();
  s.integrate();
}

/// The squeezed packing the kernel comparisons run on: 40 x 30 discs with random velocities and
/// spins, a moving lid and a membrane chain at row 12 (pair and wall contacts, both classes).
BoxSpec squeezed_spec() {
  BoxSpec spec;
  spec.nx = 40;
  spec.ny = 30;
  spec.seed = 13;
  spec.v_rand = 0.05;
  spec.w_rand = 10.0;
  spec.side_walls = false;
  spec.lid_speed = 0.2;
  spec.chain_row = 12;
  return spec;
}
/// Its system with rolling on (alpha = 1), 50 cycles in.
System squeezed_start(const BoxSpec& spec) {
  System start = make_box(spec);
  start.params.specimen.alpha = 1.0;
  for (int n = 0; n < 50; ++n) start.step();
  return start;
}

// Counts of what the run exercised, so that a pass means something.
struct Exercise {
  std::size_t touching = 0, sliding = 0, rolling_slip = 0, boundary_touching = 0, wall_touching = 0;
};
Exercise exercise(const System& s) {
  Exercise e;
  for (std::size_t c = 0; c < s.contacts.size(); ++c) {
    const auto st = s.contacts.state[c];
    if (!(st & ContactState::touching)) continue;
    ++e.touching;
    e.sliding += (st & ContactState::sliding) ? 1 : 0;
    e.rolling_slip += (st & ContactState::rolling_slip) ? 1 : 0;
    e.boundary_touching += c >= s.contacts.n_specimen ? 1 : 0;
  }
  for (const auto& w : s.wall_contacts.entries) e.wall_touching += w.result.touching ? 1 : 0;
  return e;
}

// ---------------------------------------------------------------------------------------------

TEST(ContactsDeterminism, HistorySurvivesRebuildReorderAndSkin) {
  const Threads threads(1);  // 400 discs: threads only add overhead; thread counts are tested below
  BoxSpec spec;
  spec.nx = 20;
  spec.ny = 20;
  spec.chain_row = 7;  // one linked chain across the box: boundary pairs, links, excluded pairs
  spec.side_walls = false;
  spec.lid_speed = 0.5;  // m/s: 10 mm in 2000 cycles, the packing flows out sideways
  spec.seed = 21;
  const System initial = make_box(spec);

  System base = initial;  // reorder on, skin 1 mm, rebuild when a disc moved half the skin
  System every = initial;  // rebuilt (and reordered) every cycle
  System no_reorder = initial;
  no_reorder.params.reorder = false;
  System small_skin = initial;
  small_skin.params.skin = 2.5e-4;
  System big_skin = initial;
  big_skin.params.skin = 4.0e-3;
  System* runs[] = {&every, &no_reorder, &small_skin, &big_skin};
  const char* names[] = {"rebuild every cycle", "no reorder", "skin 0.25 mm", "skin 4 mm"};

  std::size_t max_sliding = 0, max_rolling_slip = 0, max_boundary = 0;
  std::set<std::uint64_t> ever_touching;
  const int cycles = 2000;
  for (int n = 0; n < cycles; ++n) {
    every.invalidate();
    measured_cycle(base);  // its contacts' states are read every cycle
    const bool compared = n % 100 == 99 || n == cycles - 1;
    for (System* s : runs) compared ? measured_cycle(*s) : s->step();
    if (compared) {
      for (int r = 0; r < 4; ++r) {
        const std::string diff = first_difference(base, *runs[r]);
        ASSERT_TRUE(diff.empty()) << names[r] << ", cycle " << n + 1 << ": " << diff;
      }
      const Exercise e = exercise(base);
      max_sliding = std::max(max_sliding, e.sliding);
      max_rolling_slip = std::max(max_rolling_slip, e.rolling_slip);
      max_boundary = std::max(max_boundary, e.boundary_touching);
    }
    for (std::size_t c = 0; c < base.contacts.size(); ++c)
      if (base.contacts.state[c] & ContactState::touching) ever_touching.insert(base.contacts.key[c]);
  }
  // what was exercised: rebuilds with carried history, contacts made and broken, slip of both
  // sliders, membrane (boundary) contacts
  EXPECT_GE(base.rebuilds, 5u);
  EXPECT_LT(base.rebuilds, every.rebuilds);
  EXPECT_GT(small_skin.rebuilds, base.rebuilds);
  EXPECT_LT(big_skin.rebuilds, base.rebuilds);
  const Exercise end = exercise(base);
  EXPECT_GT(ever_touching.size(), end.touching + 100);  // many contacts opened during the run
  EXPECT_GT(max_sliding, 10u);
  EXPECT_GT(max_rolling_slip, 10u);
  EXPECT_GT(max_boundary, 5u);
  EXPECT_GT(end.wall_touching, 10u);
}

TEST(ContactsDeterminism, OneThreadEqualsTwoThreads) {
  // every loop of these 2000 discs threaded
  ASSERT_TRUE(test::every_loop_threaded()) << "MDEM_PARALLEL_THRESHOLD=0 threads every loop";
  BoxSpec spec;
  spec.nx = 50;
  spec.ny = 40;  // 2000 discs
  spec.chain_row = 20;
  spec.side_walls = false;
  spec.lid_speed = 0.2;  // m/s: 20 mm in 10^4 cycles
  spec.seed = 5;
  const System initial = make_box(spec);
  System one = initial, two = initial;
  const int cycles = 10000;
  {
    const Threads t(1);
    for (int n = 0; n + 1 < cycles; ++n) one.step();
    measured_cycle(one);
  }
  {
    const Threads t(2);
    for (int n = 0; n + 1 < cycles; ++n) two.step();
    measured_cycle(two);
  }
  const std::string diff = first_difference(one, two);
  EXPECT_TRUE(diff.empty()) << diff;
  // and the array order itself is the same (the reorder is a deterministic counting sort)
  EXPECT_TRUE(std::equal(one.particles.id.begin(), one.particles.id.end(), two.particles.id.begin()));
  // the lid squeezed the packing out sideways: a flow with constant contact turnover
  const Exercise e = exercise(one);
  EXPECT_GT(one.rebuilds, 50u);
  EXPECT_GT(e.touching, 300u);
  EXPECT_GT(e.sliding, 50u);
  EXPECT_GT(e.rolling_slip, 20u);
}

// One run of the comparison below with the rolling lever `lever` over `cycles` cycles; returns
// the counts {compared, touching, sliding, rolling_slip, bit_different, resets}.
void reference_against_fast(RollingLever lever, int cycles, std::size_t counts[6]) {
  // The two kernels run the same contact law; any difference can only come from how the
  // compiler contracts (FMA) or reorders the few operations of one contact, a few roundings of
  // the terms of each result. The tolerance is 32 eps of the largest term of each result. The
  // two systems run side by side; should any value differ in a bit, the fast one is reset to the
  // reference state after that cycle, so that chaotic growth of round-off never enters the
  // comparison (in practice they stay bit-identical and no reset happens).
  const Threads one(1);  // the kernels' code paths do not depend on it; threads are tested above
  BoxSpec spec;
  spec.nx = 50;
  spec.ny = 40;  // 2000 discs
  spec.seed = 9;
  spec.v_rand = 0.05;
  spec.w_rand = 10.0;
  spec.side_walls = false;
  spec.lid_speed = 0.2;  // squeezed out sideways: about 2600 touching contacts, 370 sliding
  System ref = make_box(spec);
  ref.params.kernel = Kernel::reference;
  ref.params.specimen.lever = lever;
  ref.params.boundary.lever = lever;
  ref.params.specimen.rolling_length = 4e-4;  // m, used by the fixed lever only
  ref.params.boundary.rolling_length = 4e-4;
  System fast = ref;
  fast.params.kernel = Kernel::fast;
  const ContactParams& law = ref.params.specimen;
  std::size_t compared = 0, touching = 0, sliding = 0, rolling_slip = 0, bit_different = 0, resets = 0;
  for (int n = 0; n < cycles; ++n) {
    ref.compute_forces();
    fast.compute_forces();
    const ContactList &a = ref.contacts, &b = fast.contacts;
    ASSERT_EQ(a.size(), b.size());
    bool differs = false;
    for (std::size_t c = 0; c < a.size(); ++c) {
      ASSERT_EQ(a.key[c], b.key[c]);
      ASSERT_EQ(a.state[c], b.state[c]) << "cycle " << n << " contact " << c;
      const bool t = a.state[c] & ContactState::touching;
      const double f = t ? std::abs(a.fn[c]) + std::abs(a.ft[c]) : 0.0;  // N
      const double f_tol = 32.0 * eps * f;
      const double m_tol = 32.0 * eps * (std::abs(a.moment[c]) + 6e-3 * f);  // lever <= 6 mm
      const double us_tol = 32.0 * eps * (std::abs(a.u_s[c]) + law.mu * f / law.ks);
      const double tr_tol = 32.0 * eps * std::abs(a.theta_r[c]);
      ASSERT_NEAR(a.fn[c], b.fn[c], f_tol) << "cycle " << n;
      ASSERT_NEAR(a.ft[c], b.ft[c], f_tol) << "cycle " << n;
      ASSERT_NEAR(a.fx[c], b.fx[c], f_tol) << "cycle " << n;
      ASSERT_NEAR(a.fy[c], b.fy[c], f_tol) << "cycle " << n;
      ASSERT_NEAR(a.moment[c], b.moment[c], m_tol) << "cycle " << n;
      ASSERT_NEAR(a.torque_i(c), b.torque_i(c), m_tol) << "cycle " << n;
      ASSERT_NEAR(a.torque_j(c), b.torque_j(c), m_tol) << "cycle " << n;
      ASSERT_NEAR(a.u_s[c], b.u_s[c], us_tol) << "cycle " << n;
      ASSERT_NEAR(a.theta_r[c], b.theta_r[c], tr_tol) << "cycle " << n;
      ++compared;
      touching += t;
      sliding += (a.state[c] & ContactState::sliding) ? 1 : 0;
      rolling_slip += (a.state[c] & ContactState::rolling_slip) ? 1 : 0;
      const bool same = same_bits(a.fx[c], b.fx[c]) && same_bits(a.fy[c], b.fy[c]) &&
                        same_bits(a.torque_i(c), b.torque_i(c)) &&
                        same_bits(a.torque_j(c), b.torque_j(c)) && same_bits(a.u_s[c], b.u_s[c]) &&
                        same_bits(a.theta_r[c], b.theta_r[c]);
      bit_different += !same;
      differs = differs || !same;
    }
    ref.integrate();
    fast.integrate();
    if (differs) {
      fast = ref;
      fast.params.kernel = Kernel::fast;
      ++resets;
    }
  }
  const std::size_t out[6] = {compared, touching, sliding, rolling_slip, bit_different, resets};
  std::copy(out, out + 6, counts);
}

TEST(ContactsKernels, ReferenceAgreesWithFast) {
  // every rolling lever (the fast kernel computes r_eff only for the levers that use it), the
  // default one longest
  const std::pair<RollingLever, int> runs[] = {{RollingLever::mean_radius, 2000},
                                               {RollingLever::min_radius, 300},
                                               {RollingLever::contact_width, 300},
                                               {RollingLever::effective_radius, 300},
                                               {RollingLever::contact_chord, 300},
                                               {RollingLever::fixed, 300}};
  for (const auto& [lever, cycles] : runs) {
    std::size_t n[6];
    reference_against_fast(lever, cycles, n);
    const auto cyc = static_cast<std::size_t>(cycles);
    // touching evaluations, both sliders engaged (fewer per cycle in the short runs: the squeeze
    // is only starting)
    const std::size_t per = cycles >= 2000 ? 2 : 1;
    EXPECT_GT(n[1], cyc * 1000u * per) << "lever " << static_cast<int>(lever);
    EXPECT_GT(n[2], cyc * 50u * per) << "lever " << static_cast<int>(lever);
    EXPECT_GT(n[3], cyc * 10u * per) << "lever " << static_cast<int>(lever);
    EXPECT_EQ(n[4], 0u) << "lever " << static_cast<int>(lever) << ": not bit-identical";
    std::printf("reference vs fast, lever %d: %zu contact evaluations (%zu touching) compared, %zu not "
                "bit-identical, %zu resets (%zu sliding, %zu rolling-slip)\n", static_cast<int>(lever), n[0], n[1],
                n[4], n[5], n[2], n[3]);
  }
}

TEST(ContactsKernels, BlocksOfOpenContactsSkippedGiveTheLawsBits) {
  // System::step()'s pass (Store::forces) skips the law for a block of contacts whose discs all
  // stand apart, and the rebuild puts the pairs open at that time after the touching ones, so
  // that such blocks form. The skipped blocks must give what the law gives an open contact: the
  // springs forgotten (+0, even those the last cycle had loaded), forces and torques of zero, and
  // so the gathered disc forces bit for bit those of compute_forces(), which runs the law on
  // every contact (Store::all).
  const Threads one(1);
  BoxSpec spec;
  spec.nx = 40;
  spec.ny = 30;
  spec.seed = 21;
  spec.side_walls = false;
  spec.lid_speed = 0.5;
  spec.chain_row = 12;
  System s = make_box(spec);
  for (int n = 0; n < 200; ++n) s.step();
  // the blocks of eight contacts the pass will find all open (at least those: a lane count of
  // four splits each in two), counted from a measured pass of the same state
  System measured = s;
  measured.compute_forces();
  ASSERT_EQ(measured.rebuilds, s.rebuilds) << "a cycle without a rebuild: the same contact arrays";
  const ContactList& m = measured.contacts;
  std::size_t open_blocks = 0, loaded = 0;
  const std::size_t class_begin[2] = {0, m.n_specimen}, class_end[2] = {m.n_specimen, m.size()};
  for (int cls = 0; cls < 2; ++cls)
    for (std::size_t c = class_begin[cls]; c + 8 <= class_end[cls]; c += 8) {
      bool open = true;
      for (std::size_t q = c; q < c + 8; ++q) open = open && !(m.state[q] & ContactState::touching);
      if (!open) continue;
      ++open_blocks;
      s.contacts.u_s[c] = 1e-7;  // m: a spring the block's law would reset
      s.contacts.theta_r[c + 1] = -1e-4;
      loaded += 2;
    }
  EXPECT_GT(open_blocks, 20u) << "of " << m.size() / 8 << " blocks";

  System all = s, forces = s;
  all.compute_forces();
  all.integrate();
  forces.step();
  ASSERT_EQ(forces.rebuilds, s.rebuilds);
  const ContactList &a = all.contacts, &f = forces.contacts;
  ASSERT_EQ(a.size(), f.size());
  for (std::size_t c = 0; c < a.size(); ++c) {
    ASSERT_TRUE(same_bits(a.u_s[c], f.u_s[c]) && same_bits(a.theta_r[c], f.theta_r[c])) << "contact " << c;
    for (std::size_t q = 0; q < 4; ++q) ASSERT_EQ(a.result4[4 * c + q], f.result4[4 * c + q]) << "contact " << c;
  }
  // the discs' sums, through the step they take (step() moves most discs without storing them)
  const Particles &pa = all.particles, &pf = forces.particles;
  for (std::size_t k = 0; k < pa.size(); ++k)
    ASSERT_TRUE(same_bits(pa.vx[k], pf.vx[k]) && same_bits(pa.vy[k], pf.vy[k]) &&
                same_bits(pa.omega[k], pf.omega[k]) && same_bits(pa.x[k], pf.x[k]))
        << "disc " << pa.id[k];
  std::printf("%zu of %zu blocks of eight contacts all open, %zu springs set in them\n", open_blocks,
              a.size() / 8, loaded);
}

TEST(ContactsKernels, PairConstantsFollowRadiusGrowth) {
  // The fast pass reads each pair's radii, effective radius and sqrt(m_eff) from the contact
  // list (set at rebuild); the reference computes them from the discs. While the radii grow by
  // 1e-4 a cycle (noted with note_radius_growth, as the preparation does), the two stay
  // bit-identical over cycles that do not rebuild; the same growth left unnoted is seen by the
  // reference only.
  const Threads one(1);
  BoxSpec spec;
  spec.nx = 20;
  spec.ny = 15;
  spec.seed = 5;
  spec.side_walls = false;
  spec.lid_speed = 0.2;
  System ref = make_box(spec);
  ref.params.kernel = Kernel::reference;
  System fast = ref;
  fast.params.kernel = Kernel::fast;
  const auto grow = [](System& s, bool note) {
    double r_max = 0.0;
    for (double& r : s.particles.radius) {
      r *= 1.0 + 1e-4;
      r_max = std::max(r_max, r);
    }
    if (note) s.note_radius_growth(1e-4 * r_max);
  };
  const auto same_forces = [](const System& a, const System& b) {
    for (std::size_t k = 0; k < a.particles.size(); ++k)
      if (!same_bits(a.particles.fx[k], b.particles.fx[k]) || !same_bits(a.particles.torque[k], b.particles.torque[k]))
        return false;
    return true;
  };
  std::uint64_t without_rebuild = 0;
  for (int n = 0; n < 60; ++n) {
    grow(ref, true);
    grow(fast, true);
    const std::uint64_t r0 = fast.rebuilds;
    ref.compute_forces();
    fast.compute_forces();
    without_rebuild += fast.rebuilds == r0 ? 1 : 0;
    ASSERT_TRUE(same_forces(ref, fast)) << "cycle " << n;
    ref.integrate();
    fast.integrate();
  }
  EXPECT_GT(without_rebuild, 20u);
  // unnoted: the fast pass keeps the old constants (a force pass without a rebuild)
  ref.compute_forces();
  fast.compute_forces();
  grow(ref, false);
  grow(fast, false);
  const std::uint64_t r0 = fast.rebuilds;
  ref.compute_forces();
  fast.compute_forces();
  ASSERT_EQ(fast.rebuilds, r0);
  EXPECT_FALSE(same_forces(ref, fast));
}

TEST(ContactsKernels, AChosenSimdTargetIsTheOneTheKernelsRunOn) {
  // use_simd_target (bench/bench_main.cpp's MDEM_BENCH_TARGET): a target by name, then the best back
  const std::string best = simd_target();
  std::string choices;
  EXPECT_FALSE(use_simd_target("NO_SUCH_TARGET", choices));
  EXPECT_NE(choices.find(best), std::string::npos) << choices;
  const std::string last = choices.substr(choices.rfind(", ") == std::string::npos ? 0 : choices.rfind(", ") + 2);
  ASSERT_TRUE(use_simd_target(last, choices));
  EXPECT_EQ(std::string(simd_target()), last);
  ASSERT_TRUE(use_simd_target("", choices));
  EXPECT_EQ(std::string(simd_target()), best);
}

TEST(ContactsKernels, EverySimdTargetGivesTheSameBits) {
  // The law runs on the widest SIMD target the CPU supports (runtime dispatch): a run must not
  // depend on which. Every target with fused multiply-adds (AVX2, AVX-512) runs 300 cycles of the
  // squeezed packing (pair and wall contacts, both classes) from the same state and must give the
  // best target's bits; the older targets (SSE4, SSSE3, emulated) round each MulAdd twice: one force
  // pass from the same state, each force within 16 eps of its terms (a result passes through at
  // most 8 multiply-adds, each rounded once more, by at most an ulp of the terms) plus k_n times
  // 4 eps (r_i + r_j): the centre distance's own rounding (an ulp of r_i + r_j or two) enters the
  // overlap delta = r_i + r_j - |x_j - x_i| whole.
  const BoxSpec spec = squeezed_spec();
  const System start = squeezed_start(spec);
  const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();  // best first
  ASSERT_FALSE(targets.empty());
  System best;
  int fma_targets = 0;
  for (const std::int64_t target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    const bool fma = target <= HWY_AVX2;  // x86: lower bits are wider targets
    System s = start;
    for (int n = 0; n + 1 < (fma ? 300 : 1); ++n) s.step();
    measured_cycle(s);
    if (target == targets.front()) {
      best = s;
      ++fma_targets;
      continue;
    }
    if (fma) {
      ++fma_targets;
      const std::string diff = first_difference(best, s);
      EXPECT_TRUE(diff.empty()) << hwy::TargetName(target) << " against " << hwy::TargetName(targets.front())
                                << ": " << diff;
      continue;
    }
    System ref = start;
    hwy::SetSupportedTargetsForTest(targets.front());
    measured_cycle(ref);
    const ContactList &a = ref.contacts, &b = s.contacts;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t c = 0; c < a.size(); ++c) {
      const double tol = 16 * eps * (std::abs(a.fn[c]) + std::abs(a.ft[c])) +
                         start.params.specimen.kn * 4 * eps * (2 * spec.r_max);
      EXPECT_NEAR(a.fx[c], b.fx[c], tol) << hwy::TargetName(target);
      EXPECT_NEAR(a.fy[c], b.fy[c], tol) << hwy::TargetName(target);
    }
  }
  hwy::SetSupportedTargetsForTest(0);  // back to every target the CPU supports
  std::printf("SIMD targets compared: %zu (%d with FMA, bit for bit), best %s\n", targets.size(),
              fma_targets, hwy::TargetName(targets.front()));
  EXPECT_GT(exercise(best).sliding, 50u);
  EXPECT_GT(exercise(best).rolling_slip, 10u);
  EXPECT_GT(exercise(best).wall_touching, 10u);
}

TEST(ContactsKernels, PrefetchingGivesTheSameBitsAndStartsAtTheSizesItPaysAt) {
  // The passes' prefetches are hints: forced on for the squeezed packing (1200 discs, below both
  // sizes they start at), 300 cycles (pair and wall contacts, the blocks the prefetching loop
  // runs and the ones after it) must give the bits of the same cycles without them.
  const System start = squeezed_start(squeezed_spec());
  System plain = start, prefetched = start;
  use_prefetch(Prefetch::never);
  ASSERT_FALSE(prefetch_plan(1u << 30, 1u << 30).discs_j);
  for (int n = 0; n < 300; ++n) plain.step();
  use_prefetch(Prefetch::always);
  ASSERT_TRUE(prefetch_plan(1, 1).discs_j && prefetch_plan(1, 1).records);
  for (int n = 0; n < 300; ++n) prefetched.step();
  use_prefetch(Prefetch::automatic);
  measured_cycle(plain);
  measured_cycle(prefetched);
  const std::string diff = first_difference(plain, prefetched);
  EXPECT_TRUE(diff.empty()) << diff;
  EXPECT_GT(exercise(plain).sliding, 50u);
  // automatic: none for the paper's specimen, the pass's from 63k discs, both from 1M
  // (BM_system_step_scaled's sizes and pair counts)
  const PrefetchPlan paper = prefetch_plan(15840, 36808), p63k = prefetch_plan(63360, 148035),
                     p1m = prefetch_plan(1013760, 2378217);
  EXPECT_FALSE(paper.discs_j || paper.records);
  EXPECT_TRUE(p63k.discs_j && !p63k.records);
  EXPECT_TRUE(p1m.discs_j && p1m.records);
}

// ---------------------------------------------------------------------------------------------

TEST(ContactsClassify, EveryPairTakesTheClassOfItsGroupsAndLinksAreDroppedOnlyWhenAsked) {
  // two discs of each group, each pair of groups its own class; chain positions 0 and 1 in each
  // chain group (the two discs are linked neighbours)
  Particles p;
  std::uint32_t d[3][2];
  for (int g = 0; g < 3; ++g)
    for (int k = 0; k < 2; ++k)
      d[g][k] = p.add(0.02 * k, 0.02 * g, 5e-3, 2600.0, static_cast<Group>(g), g == 0 ? -1 : k);
  std::vector<PairIndex> pairs;
  for (std::uint32_t a = 0; a < p.size(); ++a)
    for (std::uint32_t b = a + 1; b < p.size(); ++b) pairs.push_back({a, b});

  // the default: every pair a specimen pair, none dropped
  ContactList all;
  all.rebuild(p, pairs);
  EXPECT_EQ(all.size(), pairs.size());
  EXPECT_EQ(all.n_specimen, pairs.size());

  // a table: inner-inner and left-left specimen, inner-right excluded, the rest boundary
  PairClasses t;
  t.by_groups.fill(PairClass::boundary);
  auto set = [&](int a, int b, PairClass c) { t.by_groups[a * 3 + b] = t.by_groups[b * 3 + a] = c; };
  set(0, 0, PairClass::specimen);
  set(1, 1, PairClass::specimen);
  set(0, 2, PairClass::excluded);
  for (int g = 0; g < 3; ++g)
    for (int h = 0; h < 3; ++h) {
      const PairClass want = t.by_groups[g * 3 + h];
      EXPECT_EQ(t.of(p, d[g][0], d[h][1]), want) << g << " " << h;
      EXPECT_EQ(t.of(p, d[h][1], d[g][0]), want) << "symmetric";
    }
  EXPECT_EQ(t.of(p, d[1][0], d[1][1]), PairClass::specimen);  // linked, but links are kept
  t.links_excluded = true;
  EXPECT_EQ(t.of(p, d[1][0], d[1][1]), PairClass::excluded);
  EXPECT_EQ(t.of(p, d[2][0], d[2][1]), PairClass::excluded);
  EXPECT_EQ(t.of(p, d[0][0], d[0][1]), PairClass::specimen);  // inner discs are in no chain

  // the list: excluded pairs dropped, specimen pairs first, then boundary pairs
  ContactList cl;
  cl.rebuild(p, pairs, t);
  // 15 pairs: 4 inner-right and the two links excluded; inner-inner specimen, left-left linked
  EXPECT_EQ(cl.size(), 15u - 4u - 2u);
  EXPECT_EQ(cl.n_specimen, 1u);
  for (std::size_t c = 0; c < cl.size(); ++c) {
    EXPECT_NE(t.of(p, cl.i[c], cl.j[c]), PairClass::excluded);
    EXPECT_EQ(t.of(p, cl.i[c], cl.j[c]) == PairClass::specimen, c < cl.n_specimen);
  }
}

TEST(ContactsList, HistoryMergeAndGather) {
  // A random set of discs; pairs built by hand; history written, then a rebuild with the arrays
  // permuted and part of the pairs replaced: the history follows the ids.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  for (int k = 0; k < 60; ++k) p.add(u(rng), u(rng), 5e-3, 2600.0);
  auto all_pairs = [&](double keep, unsigned seed) {
    std::mt19937_64 r(seed);
    std::vector<PairIndex> v;
    for (std::uint32_t a = 0; a < p.size(); ++a)
      for (std::uint32_t b = 0; b < p.size(); ++b)
        if (p.id[a] < p.id[b] && u(r) < keep) v.push_back({a, b});
    return v;
  };
  ContactList cl;
  cl.rebuild(p, all_pairs(0.3, 1));
  std::map<std::uint64_t, std::pair<double, double>> written;
  for (std::size_t c = 0; c < cl.size(); ++c) {
    cl.u_s[c] = 1e-6 * static_cast<double>(cl.key[c] % 1000 + 1);
    cl.theta_r[c] = -1e-4 * static_cast<double>(cl.key[c] % 777 + 1);
    written[cl.key[c]] = {cl.u_s[c], cl.theta_r[c]};
  }
  std::vector<std::uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  p.permute(order);
  const auto next = all_pairs(0.3, 2);  // overlaps the first set in about 30 %
  cl.rebuild(p, next);
  std::size_t carried = 0, fresh = 0;
  for (std::size_t c = 0; c < cl.size(); ++c) {
    const auto it = written.find(cl.key[c]);
    if (it != written.end()) {
      EXPECT_EQ(cl.u_s[c], it->second.first);
      EXPECT_EQ(cl.theta_r[c], it->second.second);
      ++carried;
    } else {
      EXPECT_EQ(cl.u_s[c], 0.0);
      EXPECT_EQ(cl.theta_r[c], 0.0);
      ++fresh;
    }
  }
  EXPECT_GT(carried, 50u);
  EXPECT_GT(fresh, 50u);

  // gather CSR: every contact appears once at each of its discs, ordered by partner id
  ASSERT_EQ(cl.gather_start.size(), p.size() + 1);
  ASSERT_EQ(cl.gather_entry.size(), 2 * cl.size());
  std::vector<int> seen(2 * cl.size(), 0);
  for (std::uint32_t k = 0; k < p.size(); ++k) {
    std::uint32_t last_partner = 0;
    for (std::uint32_t e = cl.gather_start[k]; e < cl.gather_start[k + 1]; ++e) {
      const std::uint32_t entry = cl.gather_entry[e], c = entry >> 1;
      const bool is_j = entry & 1u;
      EXPECT_EQ(is_j ? cl.j[c] : cl.i[c], k);
      const std::uint32_t partner = p.id[is_j ? cl.i[c] : cl.j[c]];
      if (e > cl.gather_start[k]) {
        EXPECT_GT(partner, last_partner);
      }
      last_partner = partner;
      ++seen[entry];
    }
  }
  for (int s : seen) EXPECT_EQ(s, 1);

  // gather sums: force on j is +f, on i is -f; torques per end
  for (std::size_t c = 0; c < cl.size(); ++c) {
    cl.fx[c] = 1.0 + static_cast<double>(c);
    cl.fy[c] = -0.5 * static_cast<double>(c);
    cl.torque_i(c) = 0.25;
    cl.torque_j(c) = -0.125;
  }
  cl.copy_results_for_gather();
  gather_forces(p, cl);
  std::vector<double> fx(p.size(), 0.0), fy(p.size(), 0.0), tq(p.size(), 0.0);
  for (std::size_t c = 0; c < cl.size(); ++c) {
    fx[cl.j[c]] += cl.fx[c];
    fy[cl.j[c]] += cl.fy[c];
    fx[cl.i[c]] -= cl.fx[c];
    fy[cl.i[c]] -= cl.fy[c];
    tq[cl.i[c]] += cl.torque_i(c);
    tq[cl.j[c]] += cl.torque_j(c);
  }
  for (std::size_t k = 0; k < p.size(); ++k) {
    // integers and dyadic fractions below 2^53: the sums are exact in any order
    EXPECT_EQ(p.fx[k], fx[k]);
    EXPECT_EQ(p.fy[k], fy[k]);
    EXPECT_EQ(p.torque[k], tq[k]);
  }
}

TEST(ContactsList, RebuildsWriteOverTheirOwnBuffersWhileThePairCountGrowsALittle) {
  // A rebuild sizes some twenty arrays by the pair count. An array put in a fresh buffer costs a
  // page fault at each page it first touches (about 9 us a fault on the Zen 5 VM: a rebuild of
  // 36.8k pairs 4.5 ms with 432 faults, 0.85 ms with none, docs/performance.md), and a buffer of
  // exactly the count moves each time the count grows by one. So from the third rebuild on, with
  // a few more pairs each time, no array moves: the results stay in the buffers they had, and the
  // keys, the history and the key order take by turns the two buffers of the last two rebuilds;
  // the history still follows the keys.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  for (int k = 0; k < 60; ++k) p.add(u(rng), u(rng), 5e-3, 2600.0);
  std::vector<PairIndex> all;
  for (std::uint32_t a = 0; a < p.size(); ++a)
    for (std::uint32_t b = a + 1; b < p.size(); ++b)
      if (u(rng) < 0.3) all.push_back({a, b});
  ASSERT_GT(all.size(), 450u);
  std::shuffle(all.begin(), all.end(), rng);
  const auto first = [&](std::size_t n) {
    return std::vector<PairIndex>(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n));
  };
  ContactList cl;
  const auto results = [&] {
    return std::vector<const void*>{cl.i.data(),      cl.j.data(),        cl.fx.data(),         cl.moment.data(),
                                    cl.torque.data(), cl.result4.data(),  cl.state.data(),      cl.pair_root_m.data(),
                                    cl.gather_entry.data(), cl.slice_entry.data(), cl.slice_side.data()};
  };
  const auto by_turns = [&] {
    return std::set<const void*>{cl.key.data(),       cl.old_key.data(),     cl.u_s.data(), cl.old_u_s.data(),
                                 cl.theta_r.data(),   cl.old_theta_r.data(), cl.key_order.data(),
                                 cl.old_key_order.data()};
  };
  cl.rebuild(p, first(400));
  cl.rebuild(p, first(401));
  const auto kept = results();
  const auto turns = by_turns();
  EXPECT_EQ(turns.size(), 8u);
  for (const std::size_t n : {403u, 406u, 410u, 420u, 440u}) {  // within an eighth of 401
    std::map<std::uint64_t, double> written;
    for (std::size_t c = 0; c < cl.size(); ++c) written[cl.key[c]] = cl.u_s[c] = 1e-6 * static_cast<double>(c + 1);
    cl.rebuild(p, first(n));
    ASSERT_EQ(cl.size(), n);
    EXPECT_EQ(results(), kept) << n << " pairs: an array moved to a new buffer";
    EXPECT_EQ(by_turns(), turns) << n << " pairs: the keys or the history moved to a new buffer";
    std::size_t carried = 0;
    for (std::size_t c = 0; c < cl.size(); ++c) {
      const auto it = written.find(cl.key[c]);
      EXPECT_EQ(cl.u_s[c], it == written.end() ? 0.0 : it->second);
      carried += it != written.end() ? 1 : 0;
    }
    EXPECT_GE(carried, 401u);
  }
}

/// A squeezed packing with a chain, 300 cycles on and then measured (every force stored): discs of
/// 0 to 7 gather entries, open and touching contacts; 37 x 23 = 851 discs, so the last slice is
/// short (3 discs past the last whole vector of 8 or 4).
System squeezed_chain_measured() {
  BoxSpec spec;
  spec.nx = 37;
  spec.ny = 23;
  spec.chain_row = 5;
  spec.side_walls = false;
  spec.lid_speed = 0.5;
  spec.seed = 12;
  System s = make_box(spec);
  for (int n = 0; n < 300; ++n) s.step();
  s.compute_forces();
  return s;
}

TEST(ContactsList, SlicedGatherGivesTheBitsOfTheCsrLoop) {
  // The gather runs on the sliced layout, a SIMD lane per disc; each disc must add its entries in
  // its CSR order, with the side's sign, exactly as the plain loop below does. A squeezed packing
  // with a chain gives discs of 0 to 7 entries, open and touching contacts.
  const System s = squeezed_chain_measured();
  Particles p = s.particles;  // its forces: the contacts' alone (no walls, no links)
  const ContactList& cl = s.contacts;
  gather_forces(p, cl);
  ASSERT_EQ(cl.slices(), (p.size() + ContactList::gather_lanes - 1) / ContactList::gather_lanes);
  std::size_t widest = 0, entries = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    double fx = 0.0, fy = 0.0, tq = 0.0;
    for (std::uint32_t e = cl.gather_start[k]; e < cl.gather_start[k + 1]; ++e) {
      const std::uint32_t entry = cl.gather_entry[e], c = entry >> 1;
      const double sign = (entry & 1u) ? 1.0 : -1.0;
      fx += sign * cl.fx[c];
      fy += sign * cl.fy[c];
      tq += (entry & 1u) ? cl.torque_j(c) : cl.torque_i(c);
    }
    ASSERT_TRUE(same_bits(p.fx[k], fx) && same_bits(p.fy[k], fy) && same_bits(p.torque[k], tq)) << "disc " << k;
    widest = std::max<std::size_t>(widest, cl.gather_start[k + 1] - cl.gather_start[k]);
    entries += cl.gather_start[k + 1] - cl.gather_start[k];
  }
  // the layout: every CSR entry once, in its disc's lane, in order, as its record's place and its
  // side bit; the rest padding (the zero record after the last contact's, side j)
  std::size_t listed = 0;
  ASSERT_EQ(cl.result4.size(), 4 * cl.size() + 4);
  for (std::size_t q = 4 * cl.size(); q < cl.result4.size(); ++q) EXPECT_TRUE(same_bits(cl.result4[q], 0.0));
  ASSERT_EQ(cl.slice_side.size(), cl.slice_entry.size() / ContactList::gather_lanes);
  for (std::size_t sl = 0; sl < cl.slices(); ++sl)
    for (std::uint32_t u = 0; u < cl.slice_width(sl); ++u)
      for (std::uint32_t l = 0; l < ContactList::gather_lanes; ++l) {
        const std::size_t k = ContactList::gather_lanes * sl + l;
        const std::size_t slot = cl.slice_start[sl] + ContactList::gather_lanes * u;
        const std::uint32_t at = cl.slice_entry[slot + l];
        const std::uint32_t side = (cl.slice_side[slot / ContactList::gather_lanes] >> l) & 1u;
        if (k < p.size() && u < cl.gather_start[k + 1] - cl.gather_start[k]) {
          const std::uint32_t e = cl.gather_entry[cl.gather_start[k] + u];
          EXPECT_EQ(at, 4 * (e >> 1));
          EXPECT_EQ(side, e & 1u);
          ++listed;
        } else {
          EXPECT_EQ(at, 4 * cl.size());
          EXPECT_EQ(side, 1u);
        }
      }
  EXPECT_EQ(listed, entries);
  EXPECT_GE(widest, 5u);
}

TEST(ContactsList, TheDiscPassStepsEachDiscUnderTheSumsTheGatherWouldStore) {
  // gather_and_step_block() keeps each vector of sums in registers and steps its discs at once:
  // the bits of gather_forces_block() then leapfrog_block(), on every SIMD target, with and
  // without local damping, with discs held (neither gathered nor moved), with the neighbour
  // check's distance or the speed bound's speed (the largest vx^2 + vy^2 of a disc moved, after
  // its step), and with a short last vector.
  const System s = squeezed_chain_measured();
  const ContactList& cl = s.contacts;
  const std::size_t n = s.particles.size(), slices = cl.slices();
  ASSERT_EQ(n % 4, 3u);
  std::vector<std::uint8_t> hold(n, 0);
  std::vector<double> x_ref(n), y_ref(n);
  for (std::size_t k = 0; k < n; ++k) {
    hold[k] = (k % 7 == 3 || k + 2 == n) ? 1 : 0;  // a held disc in the short last vector too
    x_ref[k] = s.particles.x[k] - 1e-5 * static_cast<double>(k % 11);
    y_ref[k] = s.particles.y[k] + 2e-6 * static_cast<double>(k % 5);
  }
  std::size_t compared = 0;
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    hwy::SetSupportedTargetsForTest(target);
    for (const double damping : {0.0, 0.3}) {
      for (const auto& [held, by_speed] : {std::pair{false, false}, {false, true}, {true, false}, {true, true}}) {
        const std::uint8_t* h = held ? hold.data() : nullptr;
        const LeapfrogScope scope = by_speed ? LeapfrogScope{h, nullptr, nullptr, true}
                                             : LeapfrogScope{h, x_ref.data(), y_ref.data()};
        Particles split = s.particles, fused = s.particles;
        // one block of slices, then the rest: the disc pass runs block by block
        const std::size_t cut = slices / 3;
        double d2_split = 0.0, d2_fused = 0.0;
        for (const auto& [s0, s1] : {std::pair{std::size_t{0}, cut}, std::pair{cut, slices}}) {
          gather_forces_block(split, cl, s0, s1, scope.hold);
          const std::size_t k0 = ContactList::gather_lanes * s0, k1 = std::min(n, ContactList::gather_lanes * s1);
          d2_split = std::max(d2_split, leapfrog_block(split, s.params.dt, damping, k0, k1, scope));
          d2_fused = std::max(d2_fused, gather_and_step_block(fused, cl, s0, s1, s.params.dt, damping, scope));
        }
        EXPECT_GT(d2_split, 0.0);
        EXPECT_TRUE(same_bits(d2_split, d2_fused)) << hwy::TargetName(target) << ": " << d2_split << " vs " << d2_fused;
        std::size_t moved = 0;
        for (std::size_t k = 0; k < n; ++k) {
          const double a[6] = {split.x[k], split.y[k], split.vx[k], split.vy[k], split.omega[k], split.theta[k]};
          const double b[6] = {fused.x[k], fused.y[k], fused.vx[k], fused.vy[k], fused.omega[k], fused.theta[k]};
          for (int f = 0; f < 6; ++f)
            ASSERT_TRUE(same_bits(a[f], b[f])) << hwy::TargetName(target) << ", damping " << damping << ", held "
                                               << held << ": disc " << k << " field " << f;
          moved += split.x[k] != s.particles.x[k] ? 1 : 0;
          // the fused pass leaves the discs' force arrays as they were
          ASSERT_TRUE(same_bits(fused.fx[k], s.particles.fx[k]) && same_bits(fused.torque[k], s.particles.torque[k]));
        }
        EXPECT_EQ(moved, held ? n - static_cast<std::size_t>(std::count(hold.begin(), hold.end(), 1)) : n);
        if (by_speed) {
          double v2 = 0.0;
          for (std::size_t k = 0; k < n; ++k)
            if (!held || hold[k] == 0) v2 = std::max(v2, split.vx[k] * split.vx[k] + split.vy[k] * split.vy[k]);
          EXPECT_TRUE(same_bits(d2_split, v2)) << hwy::TargetName(target) << ": " << d2_split << " vs " << v2;
        }
        ++compared;
      }
    }
  }
  hwy::SetSupportedTargetsForTest(0);  // back to every target the CPU supports
  EXPECT_GE(compared, 16u);
}

TEST(ContactsList, PairForcesMatchTheLawPerContact) {
  // pair_forces stores, per contact, what contact_law returns for that pair, with the force on j
  // turned into x, y components: checked against a direct call for a random packing.
  BoxSpec spec;
  spec.nx = 12;
  spec.ny = 10;
  spec.seed = 17;
  System s = make_box(spec);
  for (int n = 0; n < 20; ++n) s.step();  // some history
  std::map<std::uint64_t, ContactHistory> before;  // by key: a rebuild may reorder everything
  for (std::size_t c = 0; c < s.contacts.size(); ++c)
    before[s.contacts.key[c]] = {s.contacts.u_s[c], s.contacts.theta_r[c]};
  s.compute_forces();
  const Particles& p = s.particles;
  const ContactParams& law = s.params.specimen;
  std::size_t touching = 0;
  for (std::size_t c = 0; c < s.contacts.n_specimen; ++c) {
    const std::uint32_t a = s.contacts.i[c], b = s.contacts.j[c];
    const ContactGeometry g = disc_disc_geometry(p.x[a], p.y[a], p.vx[a], p.vy[a], p.omega[a],
                                                 p.radius[a], p.inv_mass[a], p.x[b], p.y[b], p.vx[b],
                                                 p.vy[b], p.omega[b], p.radius[b], p.inv_mass[b], law.lever);
    const auto it = before.find(s.contacts.key[c]);
    ContactHistory h = it == before.end() ? ContactHistory{} : it->second;
    const ContactResult r = dispatch_variant(variant_for(law), [&]<LawVariant V>() {
      return contact_law<V>(law, g, h, s.params.dt);
    });
    const double tol = 4.0 * eps * (r.fn + std::abs(r.ft));
    EXPECT_NEAR(s.contacts.fn[c], r.fn, tol);
    EXPECT_NEAR(s.contacts.ft[c], r.ft, tol);
    EXPECT_NEAR(s.contacts.fx[c], r.fn * g.nx - r.ft * g.ny, tol);
    EXPECT_NEAR(s.contacts.fy[c], r.fn * g.ny + r.ft * g.nx, tol);
    EXPECT_NEAR(s.contacts.moment[c], r.moment, 4.0 * eps * std::abs(r.moment) + 1e-300);
    EXPECT_EQ(s.contacts.u_s[c], h.u_s);
    EXPECT_EQ(s.contacts.theta_r[c], h.theta_r);
    touching += r.touching;
  }
  EXPECT_GT(touching, 50u);
}

}  // namespace
}  // namespace mdem
