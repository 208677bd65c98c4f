// Two families on the paper's test itself (issue #5: the end-to-end cycle and the boundaries): the
// reference assembly (15840 discs, two platens, two membranes under p0) as `mdem run` prepares and
// caches it, with the compression set up as run_scene does it (the biaxial module's
// set_compression_laws and begin_compression: the scene's law, platens closing at constant speed, the membranes at their
// prepared pressure, no servo), so that both follow the app's trajectory bit for bit.
//
// The reference is the cached file of the default scene, reference-<key>.state (key:
// reference_cache_name, mdem/viz/state_io.hpp), looked up in
//   $MDEM_REFERENCE            a state file (taken as it is), or a folder of cached references
//   <source>/runs/.mdem-cache  where `mdem run --out runs/NAME` run from the source tree caches it
//   <source>/.mdem-cache       where `mdem run` (run folder ./run) caches it
// The benchmarks do not prepare it (about 1-1.5 min): without it they are skipped with an error
// saying how to make one.
//
//   BM_biaxial_cycle  end to end: the compression's cycles (System::step: neighbour check and
//       rebuilds, pair forces, gather, wall contacts, membranes, leapfrog, platen motion; without
//       run_scene's measures every record_every cycles). Each repetition starts from the same
//       set-up reference, does 10 untimed cycles (the first builds the contact list), then times
//       1000 cycles (MDEM_BIAXIAL_CYCLES=n in the environment: n, for smoke tests), at 1 and 2
//       threads and (threads:0) at the count the system picks cycle by cycle (adapt_threads).
//       Counters as bench_cycle.cpp's: discs/s (disc-cycles per second, membrane discs
//       included), s/pair, pairs and touching contacts at the end, rebuilds per cycle.
//   BM_biaxial_rebuild  one rebuild of the neighbour lists (System's cell list, Morton order and
//       permutation, candidate pairs, contact list with its history merge, pair constants and
//       gather slices, wall contacts) on the compression after 10 cycles, forced before every
//       cycle (System::invalidate) at 1 and 2 threads; the time shown is the whole cycle, the
//       counter rebuild_s the rebuild alone (System::rebuild_seconds a cycle).
//   BM_boundaries  the boundary part of one force pass (System::compute_forces): the disc-wall
//       contacts (WallContacts::apply) and the membranes (MembraneChain::apply, then damp), on
//       the compression after 10 cycles and one force pass. The membrane discs' contacts with
//       the specimen are pairs of the contact list and are timed in the pair pass, not here. The
//       wall-contact histories, the links' rest lengths and the forces on the discs touched are
//       put back before every iteration (outside the timed region: manual timing), so that each
//       does the same work. Serial code: 1 thread. Counters: wall contacts (candidates within the
//       skin) and wall touching, membrane discs, s/membrane disc (the time shown, walls and
//       membranes, per membrane disc), membranes s/disc (the membranes' part per membrane disc),
//       walls s/contact (the walls' part per candidate wall contact).
//   mdem_bench --benchmark_filter='BM_biaxial|BM_boundaries' --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "mdem/biaxial/compression.hpp"
#include "mdem/biaxial/laws.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"
#include "mdem/viz/state_io.hpp"

namespace mdem::bench {
namespace {

namespace fs = std::filesystem;

constexpr int warmup_cycles = 10;            // the first does the initial build
constexpr int adapt_warmup_cycles = 300;     // threads:0
constexpr long default_timed_cycles = 1000;  // per repetition

/// The compression of the default scene, set up on its reference assembly, before its first cycle.
struct Reference {
  fs::path file;
  System start;
  CompressionStart compression;
};

/// Where to look for the default scene's reference (see the top of the file), in order.
std::vector<fs::path> reference_candidates(const Scene& sc) {
  const std::string name = reference_cache_name(sc);
  std::vector<fs::path> files;
  if (const char* env = std::getenv("MDEM_REFERENCE"); env && *env) {
    const fs::path p = env;
    files.push_back(fs::is_directory(p) ? p / name : p);
    return files;
  }
  // the cache folders of a run into <source>/runs/NAME and into <source>/run
  const fs::path src = MDEM_SOURCE_DIR;
  for (const fs::path& out : {src / "runs" / "NAME", src / "run"})
    files.push_back(reference_cache_dir(sc, out) / name);
  return files;
}

/// Loaded and set up once. nullptr and `error` set if there is none or it cannot be used.
const Reference* reference(std::string& error) {
  static std::string failed;
  static std::unique_ptr<Reference> ref;
  if (ref) return ref.get();
  if (!failed.empty()) {
    error = failed;
    return nullptr;
  }
  const Scene sc;  // the default scene: the paper's alpha = 5 test
  std::string looked;
  for (const fs::path& f : reference_candidates(sc)) {
    looked += (looked.empty() ? "" : ", ") + f.string();
    if (!fs::is_regular_file(f)) continue;
    auto r = std::make_unique<Reference>();
    r->file = f;
    r->start = scene_system(sc);
    try {
      load_state(f, r->start);
    } catch (const std::exception& e) {
      failed = std::string("cannot read the reference assembly: ") + e.what();
      error = failed;
      return nullptr;
    }
    if (r->start.walls.size() != 2 || r->start.membranes.size() != 2) {
      failed = f.string() + " is not a biaxial reference assembly (" +
               std::to_string(r->start.walls.size()) + " walls, " +
               std::to_string(r->start.membranes.size()) + " membranes; 2 and 2 expected)";
      error = failed;
      return nullptr;
    }
    set_compression_laws(r->start, sc);
    r->compression = begin_compression(r->start, sc);
    ref = std::move(r);
    return ref.get();
  }
  failed = "no cached reference assembly of the default scene (looked for " + looked +
           "); make one with `mdem run --out runs/reference --set loading.cycles=3000` in the source "
           "tree (it prepares and caches it, about 1-1.5 min), or set MDEM_REFERENCE to a "
           "reference-*.state file or to the .mdem-cache folder that holds it";
  error = failed;
  return nullptr;
}

const Reference* reference_or_skip(benchmark::State& state) {
  std::string error;
  const Reference* r = reference(error);
  if (!r) state.SkipWithError(("mdem reference not available: " + error).c_str());
  return r;
}

// arg 0 threads
void BM_biaxial_cycle(benchmark::State& state) {
  const Reference* ref = reference_or_skip(state);
  if (!ref) return;
  const bool adapt = use_threads(state, static_cast<int>(state.range(0)));
  System sys = ref->start;
  sys.params.adapt_threads = adapt;
  // adapted: long enough for the governor's first windows (its start-up probe)
  for (int k = 0; k < (adapt ? adapt_warmup_cycles : warmup_cycles); ++k) sys.step();
  const std::uint64_t rebuilds0 = sys.rebuilds;
  for (auto _ : state) {
    sys.step();
    benchmark::ClobberMemory();
  }
  cycle_counters(state, sys, rebuilds0);
  governor_counters(state, sys);
  state.SetLabel(ref->file.filename().string());
}

void BM_biaxial_rebuild(benchmark::State& state) {
  const Reference* ref = reference_or_skip(state);
  if (!ref) return;
  use_threads(state, static_cast<int>(state.range(0)));
  System sys = ref->start;
  for (int k = 0; k < warmup_cycles; ++k) sys.step();
  const double seconds0 = sys.rebuild_seconds;
  const std::uint64_t rebuilds0 = sys.rebuilds;
  for (auto _ : state) {
    sys.invalidate();
    sys.step();
    benchmark::ClobberMemory();
  }
  const auto n = static_cast<double>(sys.rebuilds - rebuilds0);
  state.counters["rebuild_s"] = n > 0 ? (sys.rebuild_seconds - seconds0) / n : 0.0;
  state.counters["pairs"] = static_cast<double>(sys.contacts.size());
}
BENCHMARK(BM_biaxial_rebuild)->ArgName("threads")->Arg(1)->Arg(2)->Iterations(200)->UseRealTime()
    ->Apply(spread_statistics)->Unit(benchmark::kMicrosecond);

[[maybe_unused]] const bool registered = [] {
  const char* env = std::getenv("MDEM_BIAXIAL_CYCLES");
  const long cycles = env && std::atol(env) > 0 ? std::atol(env) : default_timed_cycles;
  benchmark::RegisterBenchmark("BM_biaxial_cycle", BM_biaxial_cycle)
      ->ArgNames({"threads"})
      ->Arg(1)
      ->Arg(2)
      ->Arg(0)  // the count chosen cycle by cycle (SystemParams::adapt_threads), up to the cores
      ->Iterations(cycles)
      ->UseRealTime()
      ->Apply(spread_statistics)
      ->Unit(benchmark::kMillisecond);
  return true;
}();

void BM_boundaries(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const Reference* ref = reference_or_skip(state);
  if (!ref) return;
  use_threads(state, 1);
  state.counters["omp_threads"] = 1;
  System sys = ref->start;
  for (int k = 0; k < warmup_cycles; ++k) sys.step();
  sys.compute_forces();  // wall contacts and membranes as in the force pass of cycle 11

  // what an iteration changes: the wall contacts (histories, results), the links' rest lengths
  // (tension_only), the forces and torques on the discs touched
  Particles& p = sys.particles;
  const std::vector<WallContacts::Entry> entries0 = sys.wall_contacts.entries;
  std::vector<std::vector<double>> rest0;
  std::vector<std::uint32_t> touched;
  std::size_t n_mdisc = 0;
  for (const MembraneChain& m : sys.membranes) {
    rest0.push_back(m.rest);
    n_mdisc += m.ids.size();
    for (const std::uint32_t id : m.ids) touched.push_back(p.index_of[id]);
  }
  for (const WallContacts::Entry& e : entries0) touched.push_back(e.particle);
  std::vector<double> fx0, fy0, torque0;
  for (const std::uint32_t k : touched) {
    fx0.push_back(p.fx[k]);
    fy0.push_back(p.fy[k]);
    torque0.push_back(p.torque[k]);
  }

  double wall_seconds = 0, membrane_seconds = 0;
  for (auto _ : state) {
    sys.wall_contacts.entries = entries0;
    for (std::size_t m = 0; m < sys.membranes.size(); ++m) sys.membranes[m].rest = rest0[m];
    for (std::size_t q = 0; q < touched.size(); ++q) {
      p.fx[touched[q]] = fx0[q];
      p.fy[touched[q]] = fy0[q];
      p.torque[touched[q]] = torque0[q];
    }
    benchmark::ClobberMemory();
    const auto t0 = Clock::now();
    sys.wall_contacts.apply(p, sys.walls, sys.params.dt);
    benchmark::ClobberMemory();
    const auto t1 = Clock::now();
    for (MembraneChain& m : sys.membranes) m.apply(p);
    for (const MembraneChain& m : sys.membranes) m.damp(p);
    benchmark::ClobberMemory();
    const auto t2 = Clock::now();
    const double w = std::chrono::duration<double>(t1 - t0).count();
    const double m = std::chrono::duration<double>(t2 - t1).count();
    wall_seconds += w;
    membrane_seconds += m;
    state.SetIterationTime(w + m);
  }
  const auto n_wall = static_cast<double>(entries0.size());
  std::size_t n_wall_touching = 0;
  for (std::uint32_t w = 0; w < sys.walls.size(); ++w) n_wall_touching += sys.wall_contacts.touching(w);
  state.counters["wall contacts"] = n_wall;
  state.counters["wall touching"] = static_cast<double>(n_wall_touching);
  state.counters["membrane discs"] = static_cast<double>(n_mdisc);
  state.counters["s/membrane disc"] = seconds_per(static_cast<double>(n_mdisc));  // all of it
  state.counters["membranes s/disc"] =
      benchmark::Counter(membrane_seconds / static_cast<double>(n_mdisc), benchmark::Counter::kAvgIterations);
  state.counters["walls s/contact"] =
      benchmark::Counter(wall_seconds / n_wall, benchmark::Counter::kAvgIterations);
  state.SetLabel(ref->file.filename().string());
}
BENCHMARK(BM_boundaries)->UseManualTime()->Apply(spread_statistics)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
