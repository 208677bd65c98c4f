// Nothing lost: a run killed with SIGKILL, or stopped by SIGINT/SIGTERM, and resumed with
// `mdem run --resume` ends with a history.csv and a final.state byte for byte those of a run that
// was never stopped; checkpoints are exact and do not change the run; a bad checkpoint or a
// changed scene is refused; a NaN stops the run naming the disc, the cycle and the quantity and
// keeps the last good checkpoint.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <csignal>
#include <limits>
#include <map>
#include <optional>

#include "app_support.hpp"
#include "biaxial_run.hpp"
#include "checkpoint.hpp"
#include "mdem/biaxial/platens.hpp"
#include "mdem/biaxial/specimen.hpp"
#include "mdem/scene.hpp"
#include "mdem/viz/state_io.hpp"
#include "packing_support.hpp"

using namespace mdem;
using namespace mdem::test;

namespace {

// One reference-assembly cache for every test here (each ctest case is its own process).
const std::string kCache = MDEM_TEST_CACHE;

std::vector<std::string> small_run(const fs::path& out, const std::vector<std::string>& sets) {
  std::vector<std::string> a = {"run",  (source_dir() / "scenes" / "small_biaxial.toml").string(),
                                "--out", out.string(), "--set", "run.cache=\"" + kCache + "\"",
                                "--threads", "1", "--quiet"};
  for (const std::string& s : sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  return a;
}

std::size_t lines(const fs::path& f) {
  const std::string s = slurp(f);
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

// The uninterrupted run (no checkpoints at all) that every resumed run must match.
const fs::path& uninterrupted() {
  static const fs::path dir = [] {
    const fs::path d = fresh_dir("resume_whole");
    const Result r = run_mdem(small_run(d / "out", {"output.checkpoint_every=0"}), d);
    EXPECT_EQ(r.code, 0) << r.err;
    return d / "out";
  }();
  return dir;
}

void expect_same_run(const fs::path& a, const fs::path& b) {
  EXPECT_TRUE(slurp(a / "history.csv") == slurp(b / "history.csv")) << "history.csv differs";
  EXPECT_TRUE(slurp(a / "final.state") == slurp(b / "final.state")) << "final.state differs";
  EXPECT_EQ(slurp(a / "particles.pvd"), slurp(b / "particles.pvd"));
  EXPECT_EQ(slurp(a / "contacts.pvd"), slurp(b / "contacts.pvd"));
  EXPECT_FALSE(fs::exists(b / "checkpoint.state")) << "a complete run keeps no checkpoint";
}

}  // namespace

// kill -9 in the middle of the compression, after a checkpoint was written: --resume continues
// from it and the run ends bit-identical to the uninterrupted one (which wrote no checkpoint: the
// checkpoints do not change the run, and the reference assembly it cached serves the run with
// checkpoints too, output.checkpoint_every not being part of the cache key).
TEST(Resume, AfterKill9TheRunEndsBitIdenticalToAnUninterruptedOne) {
  const fs::path& whole = uninterrupted();
  const fs::path dir = fresh_dir("resume_kill");
  const fs::path out = dir / "out";
  const pid_t pid = spawn_mdem(small_run(out, {"output.checkpoint_every=2000"}), dir / "o1", dir / "e1");
  int code = -1;
  ASSERT_TRUE(wait_for([&] { return fs::exists(out / "checkpoint.state") || child_done(pid, &code); }, 120));
  ASSERT_EQ(code, -1) << "the run ended before its first checkpoint: " << slurp(dir / "e1");
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_child(pid), 128 + SIGKILL);
  EXPECT_LT(lines(out / "history.csv"), lines(whole / "history.csv")) << "killed in the middle";
  EXPECT_FALSE(fs::exists(out / "final.state"));
  EXPECT_NE(slurp(out / "log.txt").find("reference assembly from the cache"), std::string::npos);

  const Result r = run_mdem({"run", "--resume", out.string(), "--quiet"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(out / "log.txt").find("resume: from the checkpoint after compression cycle"), std::string::npos);
  expect_same_run(whole, out);
  fs::remove_all(dir);
}

// SIGINT and SIGTERM at whatever cycle the signal lands on (not a multiple of anything): the run
// writes a checkpoint at the end of that cycle, says so, exits with 130 / 143, and --resume (on
// two threads this time: results do not depend on it) ends bit-identical.
TEST(Resume, AfterSigintOrSigtermTheRunEndsBitIdenticalToAnUninterruptedOne) {
  const fs::path& whole = uninterrupted();
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig == SIGINT ? "SIGINT" : "SIGTERM");
    const fs::path dir = fresh_dir("resume_signal");
    const fs::path out = dir / "out";
    const pid_t pid = spawn_mdem(small_run(out, {"output.checkpoint_every=0"}), dir / "o1", dir / "e1");
    int code = -1;
    // 40 rows of history: well into the compression (200 rows in all)
    ASSERT_TRUE(wait_for([&] { return lines(out / "history.csv") > 40 + 25 || child_done(pid, &code); }, 120));
    ASSERT_EQ(code, -1) << "the run ended before the signal";
    ::kill(pid, sig);
    EXPECT_EQ(wait_child(pid), 128 + sig);
    const std::string err = slurp(dir / "e1");
    EXPECT_NE(err.find(sig == SIGINT ? "interrupted by SIGINT after compression cycle"
                                     : "interrupted by SIGTERM after compression cycle"),
              std::string::npos)
        << err;
    EXPECT_NE(err.find("mdem run --resume " + out.string()), std::string::npos) << err;
    ASSERT_TRUE(fs::exists(out / "checkpoint.state"));
    EXPECT_FALSE(fs::exists(out / "final.state"));

    const Result r = run_mdem({"run", "--resume", out.string(), "--threads", "2", "--quiet"}, dir);
    ASSERT_EQ(r.code, 0) << r.err;
    expect_same_run(whole, out);
    fs::remove_all(dir);
  }
}

// A folder that --resume must refuse: exit code 2, a message naming what is wrong, and the folder
// left exactly as it was.
TEST(Resume, BadCheckpointsAndChangedScenesAreRefusedAndNothingIsWritten) {
  // an interrupted run to spoil: stopped (as by SIGINT) after 1500 compression cycles
  const fs::path dir = fresh_dir("resume_bad");
  const fs::path src = dir / "src";
  {
    const Scene sc = load_scene(source_dir() / "scenes" / "small_biaxial.toml", {"run.cache=\"" + kCache + "\""});
    RunOptions opt;
    opt.out = src;
    opt.progress = 0;
    opt.scene_text = to_toml(sc);
    opt.after_cycle = [](System&, std::int64_t c) {
      if (c == 1500) request_interrupt(SIGINT);
    };
    EXPECT_THROW(run_scene(sc, opt), Interrupted);
    request_interrupt(0);
  }
  ASSERT_TRUE(fs::exists(src / "checkpoint.state"));
  System probe;
  EXPECT_EQ(LoopState::from_meta(load_checkpoint(src / "checkpoint.state", probe).meta).cycle, 1500);

  struct Case {
    std::string name;
    std::function<void(const fs::path&)> spoil;
    std::string expect;
  };
  auto flip = [](const fs::path& f, std::size_t at) {
    std::string b = slurp(f);
    b[at % b.size()] = static_cast<char>(b[at % b.size()] ^ 0x20);
    write_file(f, b);
  };
  const std::vector<Case> cases = {
      {"corrupt checkpoint (one byte)", [&](const fs::path& d) { flip(d / "checkpoint.state", 5000); },
       "checksum mismatch (corrupt file)"},
      {"truncated checkpoint",
       [&](const fs::path& d) {
         const std::string b = slurp(d / "checkpoint.state");
         write_file(d / "checkpoint.state", b.substr(0, b.size() / 2));
       },
       "truncated or padded"},
      {"foreign checkpoint (a state file)",
       [&](const fs::path& d) { fs::copy_file(d / "reference.state", d / "checkpoint.state", fs::copy_options::overwrite_existing); },
       "a state file, not a checkpoint"},
      {"foreign checkpoint (not mdem's)", [&](const fs::path& d) { write_file(d / "checkpoint.state", "PK\x03\x04 a zip file"); },
       "not an mdem checkpoint"},
      {"empty checkpoint", [&](const fs::path& d) { write_file(d / "checkpoint.state", ""); }, "not an mdem checkpoint"},
      {"another format version",
       [&](const fs::path& d) {
         std::string b = slurp(d / "checkpoint.state");
         b[8] = 9;
         write_file(d / "checkpoint.state", b);
       },
       "format version 9, this mdem reads version 3"},
      {"changed scene",
       [&](const fs::path& d) {
         std::string s = slurp(d / "scene.toml");
         const auto at = s.find("alpha = 5.0");
         ASSERT_NE(at, std::string::npos);
         s.replace(at, 11, "alpha = 1.0");
         write_file(d / "scene.toml", s);
       },
       "contact.alpha = 1.0 (the checkpoint's run: 5.0)"},
      {"invalid scene", [&](const fs::path& d) { write_file(d / "scene.toml", "[contact]\nalpha = -1\n"); },
       "contact.alpha: must be >= 0"},
      {"edited history.csv", [&](const fs::path& d) { flip(d / "history.csv", 3000); },
       "history.csv does not begin with the"},
      {"cut history.csv",
       [&](const fs::path& d) { fs::resize_file(d / "history.csv", fs::file_size(d / "history.csv") / 2); },
       "history.csv does not begin with the"},
      {"no checkpoint", [&](const fs::path& d) { fs::remove(d / "checkpoint.state"); }, "no checkpoint.state"},
      {"a complete run",
       [&](const fs::path& d) {
         fs::remove(d / "checkpoint.state");
         fs::copy_file(d / "reference.state", d / "final.state");
       },
       "the run is complete"},
  };
  int n = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path d = dir / ("case" + std::to_string(n++));
    fs::copy(src, d, fs::copy_options::recursive);
    c.spoil(d);
    const auto before = snapshot(d);
    const Result r = run_mdem({"run", "--resume", d.string(), "--quiet"}, dir);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << "want \"" << c.expect << "\" in: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(snapshot(d) == before) << "the folder changed";
  }
  std::cout << "[ bad resume folders ] " << cases.size() << " cases\n";
  fs::remove_all(dir);
}

// A NaN (or an infinity) in a disc stops the run with the disc id, the cycle and the quantity;
// the last checkpoint, written before it, is kept and still loads (a checkpoint is never written
// from a state that is not finite).
TEST(Resume, NonFiniteValueStopsTheRunNamingDiscCycleAndQuantityAndKeepsTheLastGoodCheckpoint) {
  struct Case {
    const char* quantity;
    double value;
    const char* text;
  };
  for (const Case q : {Case{"vx", std::numeric_limits<double>::quiet_NaN(), "vx = nan"},
                       Case{"x", std::numeric_limits<double>::infinity(), "x = inf"}}) {
    SCOPED_TRACE(q.quantity);
    const fs::path dir = fresh_dir("resume_nan");
    const Scene sc = load_scene(source_dir() / "scenes" / "small_biaxial.toml",
                                {"run.cache=\"" + kCache + "\"", "output.checkpoint_every=1000", "output.record_every=100"});
    RunOptions opt;
    opt.out = dir / "out";
    opt.progress = 0;
    opt.scene_text = to_toml(sc);
    const std::string quantity = q.quantity;
    opt.after_cycle = [&](System& sys, std::int64_t c) {
      if (c != 3600) return;  // 3600 cycles done: the check of cycle 3600 (a history row) finds it
      // disc 0: the lowest id, reported first even once the NaN has spread to its neighbours' forces
      const std::uint32_t k = sys.particles.index_of[0];
      (quantity == "vx" ? sys.particles.vx : sys.particles.x)[k] = q.value;
    };
    std::string what;
    try {
      run_scene(sc, opt);
    } catch (const NonFiniteError& e) {
      what = e.what();
    }
    EXPECT_EQ(what.rfind(std::string("compress: disc 0: ") + q.text + " at cycle ", 0), 0u) << what;
    EXPECT_NE(what.find(" at cycle "), std::string::npos) << what;
    EXPECT_NE(what.find("(compression cycle 3600"), std::string::npos) << what;
    EXPECT_NE(what.find("the last good checkpoint (compression cycle 3000) is kept: " +
                        (opt.out / "checkpoint.state").string()),
              std::string::npos)
        << what;
    System back;
    const Checkpoint ck = load_checkpoint(opt.out / "checkpoint.state", back);
    EXPECT_EQ(LoopState::from_meta(ck.meta).cycle, 3000);
    EXPECT_EQ(find_non_finite(back), "");
    fs::remove_all(dir);
  }
}

// ---- the preparation

namespace {

struct PhaseCycle {
  int phase;
  std::int64_t cycle;
};

// The small scene's preparation (mdem prepare, one thread) into out with its own cache (nothing
// from any other test's), checkpoint_every cycles between checkpoints; `at`, if given, sends
// itself SIGINT after that cycle of that phase.
int prepare_small(const fs::path& out, const fs::path& cache, std::int64_t checkpoint_every,
                  std::optional<PhaseCycle> at, std::map<int, std::int64_t>* cycles = nullptr, bool resume = false) {
  const Scene sc = load_scene(source_dir() / "scenes" / "small_biaxial.toml",
                              {"run.cache=\"" + cache.string() + "\"", "run.threads=1",
                               "output.checkpoint_every=" + std::to_string(checkpoint_every)});
  RunOptions opt;
  opt.out = out;
  opt.progress = 0;
  opt.scene_text = to_toml(sc);
  opt.prepare_only = true;
  opt.resume = resume;
  opt.after_preparation_cycle = [&](System&, const PreparationState& s) {
    if (cycles) (*cycles)[s.phase] = s.cycle;
    if (at && s.phase == at->phase && s.cycle == at->cycle) request_interrupt(SIGINT);
  };
  return run_scene(sc, opt);
}

}  // namespace

// The preparation stopped (as by SIGINT) in the middle of each of its phases writes a checkpoint
// of that phase and cycle and caches nothing (it also wrote one every 700 cycles: checkpoints do
// not change the preparation); resumed, it ends with a reference.state and a cached assembly byte for byte those
// of a preparation never stopped; log.txt tells the stop and the resume. A changed scene (here
// run.cache) is refused, and nothing is written.
TEST(ResumePreparation, StoppedInEachPhaseItResumesToTheSameReferenceAssembly) {
  const fs::path dir = fresh_dir("resume_phases");
  std::map<int, std::int64_t> cycles;  // the cycles of each phase of the uninterrupted preparation
  ASSERT_EQ(prepare_small(dir / "whole", dir / "cache_whole", 0, std::nullopt, &cycles), 0);
  const std::string whole = slurp(dir / "whole" / "reference.state");
  ASSERT_EQ(cycles.size(), 4u);
  std::cout << "[ preparation cycles ] generate " << cycles[0] << ", compact " << cycles[1] << ", consolidate "
            << cycles[2] << ", relax " << cycles[3] << '\n';
  EXPECT_EQ(cycles[0], table1_scene().preparation.growth_cycles);  // the growth, then each settle to equilibrium
  for (int phase = PreparationState::generate; phase <= PreparationState::relax; ++phase) {
    SCOPED_TRACE(phase_name(phase));
    const fs::path out = dir / phase_name(phase);
    const fs::path cache = dir / (std::string("cache_") + phase_name(phase));
    const std::int64_t at = cycles[phase] / 2 + 1;  // not a multiple of anything
    EXPECT_THROW(prepare_small(out, cache, 700, PhaseCycle{phase, at}), Interrupted);
    request_interrupt(0);
    ASSERT_TRUE(fs::exists(out / "checkpoint.state"));
    EXPECT_FALSE(fs::exists(out / "reference.state"));
    EXPECT_FALSE(fs::exists(cache)) << "nothing cached before the assembly is ready";
    System probe;
    const Checkpoint ck = load_checkpoint(out / "checkpoint.state", probe);
    EXPECT_EQ(ck.labels.at("phase"), phase_name(phase));
    EXPECT_EQ(ck.labels.at("command"), "prepare");
    EXPECT_EQ(ck.meta.at("phase_cycle"), static_cast<double>(at));
    EXPECT_EQ(probe.membranes.size(), phase >= PreparationState::consolidate ? 2u : 0u);
    if (phase == PreparationState::consolidate) {
      // a changed scene is refused, run.cache too, and the folder is left as it was
      const fs::path bad = dir / "bad";
      fs::copy(out, bad, fs::copy_options::recursive);
      std::string sc = slurp(bad / "scene.toml");
      const auto c = sc.find(cache.string());
      ASSERT_NE(c, std::string::npos);
      sc.replace(c, cache.string().size(), (dir / "elsewhere").string());
      write_file(bad / "scene.toml", sc);
      const auto before = snapshot(bad);
      const Result r = run_mdem({"run", "--resume", bad.string(), "--quiet"}, dir);
      EXPECT_EQ(r.code, 2) << r.err;
      EXPECT_NE(r.err.find("run.cache = \"" + (dir / "elsewhere").string() + "\" (the checkpoint's run: \"" +
                           cache.string() + "\")"),
                std::string::npos)
          << r.err;
      EXPECT_TRUE(snapshot(bad) == before) << "the folder changed";
      EXPECT_FALSE(fs::exists(dir / "elsewhere"));
    }
    ASSERT_EQ(prepare_small(out, cache, 700, std::nullopt, nullptr, true), 0);
    EXPECT_TRUE(slurp(out / "reference.state") == whole) << "reference.state differs";
    EXPECT_TRUE(slurp(cache / reference_cache_name(load_scene(out / "scene.toml", {}))) == whole)
        << "the cached assembly differs";
    EXPECT_FALSE(fs::exists(out / "checkpoint.state")) << "a complete preparation keeps no checkpoint";
    const std::string log = slurp(out / "log.txt");
    const std::string where = "preparation cycle " + std::to_string(static_cast<std::uint64_t>(probe.cycle)) + " (" +
                              phase_name(phase) + ", cycle " + std::to_string(at) + " of the phase";
    EXPECT_NE(log.find("stopped: interrupted by SIGINT while preparing the reference assembly, after " + where),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("resume: the preparation from the checkpoint after " + where), std::string::npos) << log;
  }
  fs::remove_all(dir);
}

// mdem run killed with SIGKILL while it consolidates (just after a checkpoint of that phase):
// `mdem run --resume` finishes the preparation, caches the assembly and runs the compression; its
// reference.state, history.csv and final.state are byte for byte those of a run never stopped.
// mdem prepare stopped by SIGTERM writes its checkpoint, says how to go on and exits with 143;
// `mdem run --resume` of its folder finishes it as the preparation it was (no compression).
TEST(ResumePreparation, KilledWithSigkillOrStoppedBySigtermItResumesBitIdentically) {
  const fs::path dir = fresh_dir("resume_prep_kill");
  auto run_args = [&](const fs::path& out, const fs::path& cache, std::int64_t every) {
    return std::vector<std::string>{"run", (source_dir() / "scenes" / "small_biaxial.toml").string(), "--out",
                                    out.string(), "--set", "run.cache=\"" + cache.string() + "\"", "--set",
                                    "loading.cycles=2000", "--set", "output.checkpoint_every=" + std::to_string(every),
                                    "--threads", "1", "--quiet"};
  };
  const Result w = run_mdem(run_args(dir / "whole", dir / "cache_whole", 0), dir);
  ASSERT_EQ(w.code, 0) << w.err;

  // SIGKILL
  const fs::path out = dir / "killed";
  const pid_t pid = spawn_mdem(run_args(out, dir / "cache_killed", 1000), dir / "o1", dir / "e1");
  int code = -1;
  // the compaction is over; then the next checkpoint is the consolidation's
  ASSERT_TRUE(wait_for([&] { return slurp(out / "log.txt").find("compact: frame") != std::string::npos ||
                                    child_done(pid, &code); }, 120));
  ASSERT_EQ(code, -1) << "it ended before the consolidation: " << slurp(dir / "e1");
  const std::string compact_checkpoint = slurp(out / "checkpoint.state");
  ASSERT_TRUE(wait_for([&] { return slurp(out / "checkpoint.state") != compact_checkpoint || child_done(pid, &code); },
                       120));
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_child(pid), 128 + SIGKILL);
  ASSERT_EQ(code, -1) << "it ended before a checkpoint of the consolidation: " << slurp(dir / "e1");
  EXPECT_FALSE(fs::exists(out / "reference.state")) << "killed before the assembly was ready";
  {
    System probe;
    EXPECT_EQ(load_checkpoint(out / "checkpoint.state", probe).labels.at("phase"), "consolidate");
  }
  const Result r = run_mdem({"run", "--resume", out.string(), "--quiet"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(out / "log.txt").find("resume: the preparation from the checkpoint after preparation cycle"),
            std::string::npos);
  EXPECT_TRUE(slurp(out / "reference.state") == slurp(dir / "whole" / "reference.state")) << "reference.state differs";
  expect_same_run(dir / "whole", out);

  // SIGTERM to mdem prepare
  const fs::path prep = dir / "stopped";
  const pid_t p2 = spawn_mdem({"prepare", (source_dir() / "scenes" / "small_biaxial.toml").string(), "--out",
                               prep.string(), "--set", "run.cache=\"" + (dir / "cache_stopped").string() + "\"",
                               "--set", "output.checkpoint_every=0", "--threads", "1", "--quiet"},
                              dir / "o2", dir / "e2");
  code = -1;
  ASSERT_TRUE(wait_for([&] { return slurp(prep / "log.txt").find("compact: frame") != std::string::npos ||
                                    child_done(p2, &code); }, 120));
  ASSERT_EQ(code, -1) << "it ended before the signal: " << slurp(dir / "e2");
  ::kill(p2, SIGTERM);
  EXPECT_EQ(wait_child(p2), 128 + SIGTERM);
  const std::string err = slurp(dir / "e2");
  EXPECT_NE(err.find("interrupted by SIGTERM while preparing the reference assembly, after preparation cycle"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("continue with: mdem prepare --resume " + prep.string()), std::string::npos) << err;
  EXPECT_NE(slurp(prep / "log.txt").find("stopped: interrupted by SIGTERM"), std::string::npos);
  ASSERT_TRUE(fs::exists(prep / "checkpoint.state"));
  EXPECT_FALSE(fs::exists(prep / "reference.state"));
  const Result r2 = run_mdem({"run", "--resume", prep.string(), "--quiet"}, dir);
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_TRUE(slurp(prep / "reference.state") == slurp(dir / "whole" / "reference.state")) << "reference.state differs";
  EXPECT_TRUE(fs::exists(prep / "summary.json"));
  EXPECT_FALSE(fs::exists(prep / "history.csv")) << "a preparation, resumed, is still a preparation";
  EXPECT_FALSE(fs::exists(prep / "checkpoint.state"));
  fs::remove_all(dir);
}

// A particle file's preparation goes on from the file's discs: a file that changed since the
// checkpoint is refused, naming it.
TEST(ResumePreparation, AChangedParticleFileIsRefused) {
  const fs::path dir = fresh_dir("resume_prep_file");
  std::string csv = "x,y,r\n";
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 10; ++i)
      csv += std::to_string(0.005 + 0.0101 * i) + "," + std::to_string(0.005 + 0.0101 * j) + ",0.005\n";
  const fs::path f = dir / "lattice.csv";
  write_file(f, csv);
  const Scene sc = load_scene("", {"specimen.file=\"" + f.string() + "\"", "run.cache=\"" + (dir / "cache").string() + "\""});
  RunOptions opt;
  opt.out = dir / "out";
  opt.progress = 0;
  opt.scene_text = to_toml(sc);
  request_interrupt(SIGTERM);  // before the first cycle: it stops after it
  try {
    run_scene(sc, opt);
    ADD_FAILURE() << "not interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
    // a particle file's discs do not grow: the first cycle is the compaction's
    EXPECT_NE(std::string(e.what()).find("after preparation cycle 1 (compact, cycle 1 of the phase)"), std::string::npos)
        << e.what();
  }
  request_interrupt(0);
  ASSERT_TRUE(fs::exists(opt.out / "checkpoint.state"));
  const auto before = snapshot(opt.out);
  // mdem prepare --resume of mdem run's checkpoint is refused too
  const Result p = run_mdem({"prepare", "--resume", opt.out.string(), "--quiet"}, dir);
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_NE(p.err.find("its checkpoint is of mdem run"), std::string::npos) << p.err;
  write_file(f, csv + "0.5,0.5,0.005\n");
  const Result r = run_mdem({"run", "--resume", opt.out.string(), "--quiet"}, dir);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("specimen.file " + f.string() + " has changed since the checkpoint"), std::string::npos) << r.err;
  EXPECT_TRUE(snapshot(opt.out) == before);
  fs::remove_all(dir);
}

// ---- the parts

// A checkpoint restores a System exactly: the original and the restored one, run on side by
// side, stay identical bit for bit through rebuilds and reorders, diagnostic sums included.
TEST(Checkpoint, RestoresASystemExactly) {
  System a = table1_system();
  a.params.specimen = table1_law(0.0);
  SpecimenSpec s = specimen_spec(table1_scene());
  s.count = 150;
  s.width = 0.15;
  s.height = 0.15;
  s.seed = 3;
  const DiscSet d = random_discs(s);
  for (std::size_t k = 0; k < d.r.size(); ++k) {
    const std::uint32_t id = a.particles.add(d.x[k], d.y[k], d.r[k], 2600);
    a.particles.vx[id] = 0.3 * std::sin(static_cast<double>(k));
    a.particles.vy[id] = 0.3 * std::cos(static_cast<double>(k));
  }
  a.params.specimen.alpha = 1.0;
  a.params.skin = 2e-4;  // rebuilds every few cycles
  a.params.local_damping = 0.1;
  a.walls = frame_walls(0.15, 0.15, a.params.specimen, a.params.specimen);
  for (int c = 0; c < 777; ++c) a.step();
  const fs::path dir = fresh_dir("ckpt_exact");
  save_checkpoint(dir / "c.state", a, {{"answer", 42.0}}, {{"scene", "x"}});
  System b;  // the scene's part of the params; the phase's (laws, step, local damping) come with the checkpoint
  b.params.skin = a.params.skin;
  b.params.kernel = a.params.kernel;
  b.params.reorder = a.params.reorder;
  b.params.pairs = a.params.pairs;
  const Checkpoint ck = load_checkpoint(dir / "c.state", b);
  EXPECT_EQ(b.params.specimen.alpha, 1.0);
  EXPECT_EQ(b.params.specimen.kn, a.params.specimen.kn);
  EXPECT_EQ(b.params.boundary.kn, a.params.boundary.kn);
  EXPECT_EQ(b.params.dt, a.params.dt);
  EXPECT_EQ(b.params.local_damping, 0.1);
  EXPECT_EQ(ck.meta.at("answer"), 42.0);
  EXPECT_EQ(ck.labels.at("scene"), "x");
  const std::uint64_t rebuilds_a = a.rebuilds;
  b.rebuilds = a.rebuilds;
  for (int c = 0; c < 500; ++c) {
    a.step();
    b.step();
  }
  EXPECT_GT(a.rebuilds, rebuilds_a + 5);
  EXPECT_EQ(a.rebuilds, b.rebuilds);
  EXPECT_EQ(a.particles.x, b.particles.x);
  EXPECT_EQ(a.particles.omega, b.particles.omega);
  EXPECT_EQ(a.particles.id, b.particles.id);  // the same array order
  EXPECT_EQ(a.contacts.key, b.contacts.key);
  EXPECT_EQ(a.contacts.fx, b.contacts.fx);
  save_state(dir / "a.state", a, {});
  save_state(dir / "b.state", b, {});
  EXPECT_TRUE(slurp(dir / "a.state") == slurp(dir / "b.state"));
  // a state file is not a checkpoint, nor the other way round
  EXPECT_THROW(load_checkpoint(dir / "a.state", b), std::runtime_error);
  EXPECT_THROW(load_state(dir / "c.state", b), std::runtime_error);
  fs::remove_all(dir);
}

TEST(Checkpoint, LoopStateRoundTripsThroughTheMeta) {
  LoopState s;
  s.cycle = 123456;
  s.next_stage = 3;
  s.peak_ratio = 4.5678901234567891;
  s.eps_at_peak = 0.0295;
  s.max_membrane_share = 0.017;
  s.h0 = 1.8301;
  s.a0 = 1.51;
  s.platen_speed = 0.0335;
  s.preparation_cycles = 129000;
  s.tracers = 281;
  s.reference_from_cache = true;
  s.preparation_seconds = 1.25;
  s.snapshots = 4;
  s.last_snapshot_time = 3.3;
  s.history_bytes = 98765;
  const LoopState b = LoopState::from_meta(s.to_meta());
  EXPECT_EQ(b.to_meta(), s.to_meta());
  StateMeta m = s.to_meta();
  m.erase("h0");
  EXPECT_THROW(LoopState::from_meta(m), std::runtime_error);
  m = s.to_meta();
  m["cycle"] = 1.5;
  EXPECT_THROW(LoopState::from_meta(m), std::runtime_error);
}

TEST(Checkpoint, SceneChangesNameEveryChangedKeyButTheThreadCount) {
  Scene a;
  Scene b = a;
  EXPECT_EQ(scene_changes(to_toml(a), to_toml(b)), "");
  b.run.threads = 2;
  EXPECT_EQ(scene_changes(to_toml(a), to_toml(b)), "");
  b.contact.alpha = 1.0;
  b.specimen.file = "a # b.csv";
  EXPECT_EQ(scene_changes(to_toml(b), to_toml(a)),
            "contact.alpha = 1.0 (the checkpoint's run: 5.0); specimen.file = \"a # b.csv\" (the checkpoint's run: \"\")");
}

// check_finite: the phase, the first non-finite value (mdem/health.hpp finds it), the cycle.
TEST(Checkpoint, CheckFiniteNamesThePhaseTheDiscTheQuantityAndTheCycle) {
  System sys;
  for (int k = 0; k < 5; ++k) sys.particles.add(0.01 * k, 0.0, 0.004, 2600);
  sys.cycle = 1234;
  EXPECT_EQ(find_non_finite(sys), "");
  EXPECT_NO_THROW(check_finite(sys, "compress"));
  sys.particles.torque[sys.particles.index_of[3]] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(find_non_finite(sys), "disc 3: torque = nan");
  try {
    check_finite(sys, "compress", " (compression cycle 34)");
    ADD_FAILURE() << "no error";
  } catch (const NonFiniteError& e) {
    EXPECT_EQ(std::string(e.what()), "compress: disc 3: torque = nan at cycle 1234 (compression cycle 34)");
  }
}
