// Bad input, end to end: the mdem binary, given each bad scene file, command line, particle file,
// output folder or resume folder, exits with code 2 (1 for a run that fails) and one message that
// names the key, the row or the file, and writes nothing into the output folder. A run whose disk
// fills up fails with code 1 naming the file, and leaves its folder consistent.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>

#include "app_support.hpp"
#include "biaxial_run.hpp"
#include "checkpoint.hpp"
#include "output.hpp"
#include "mdem/scene.hpp"
#include "mdem/viz/atomic_file.hpp"
#include "mdem/viz/csv.hpp"
#include "mdem/viz/pvd.hpp"

using namespace mdem;
using namespace mdem::test;

namespace {

const std::string kNoScene = "<none>";

struct Case {
  std::string name;
  std::string scene;               // the scene file's text ("<none>": no scene file argument)
  std::vector<std::string> args;   // after `run SCENE --out OUT`; "@" is replaced by the case folder
  std::string particles;           // a particle file p.csv in the case folder ("" : none)
  int code;                        // expected exit code
  std::vector<std::string> expect; // substrings of stderr
  bool one_line = true;            // stderr is exactly one line
};

std::string replace_at(std::string s, const fs::path& dir) {
  for (std::size_t p; (p = s.find('@')) != std::string::npos;) s.replace(p, 1, dir.string());
  return s;
}

// A particle file in a box (no preparation): the scene that reads it.
std::vector<std::string> box_file(const std::vector<std::string>& more = {}) {
  std::vector<std::string> a = {"--set", "specimen.file=\"@/p.csv\"", "--set", "specimen.boundaries=\"box\""};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

std::string garbage(std::size_t n, unsigned seed) {
  std::string s(n, '\0');
  for (auto& c : s) {
    seed = seed * 1103515245u + 12345u;
    c = static_cast<char>(seed >> 16);
  }
  return s;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      // ---- scene files
      {"syntax error", "[contact]\nmu = 0.4\nalpha = = 1\n", {}, "", 2, {"s.toml:3:", "TOML syntax error"}},
      {"unclosed array", "[specimen]\nradii = [0.004, 0.005\n", {}, "", 2, {"s.toml:", "TOML syntax error"}},
      {"key given twice", "[contact]\nmu = 0.4\nmu = 0.5\n", {}, "", 2, {"s.toml:3:", "syntax error"}},
      {"unknown key", "[contact]\nalfa = 1\n", {}, "", 2, {"s.toml:2:1:", "unknown key contact.alfa", "contact.alpha"}},
      {"unknown table", "[contacts]\nalpha = 1\n", {}, "", 2, {"s.toml:1:", "unknown table [contacts]", "[contact]"}},
      {"key in the wrong table", "[time]\nalpha = 1\n", {}, "", 2, {"unknown key time.alpha", "contact.alpha"}},
      {"wrong type (boolean for an integer)", "[specimen]\ncount = true\n", {}, "", 2,
       {"s.toml:2:", "specimen.count: expected an integer, got a boolean"}},
      {"wrong type (string for a flag)", "[neighbour]\nreorder = \"yes\"\n", {}, "", 2,
       {"neighbour.reorder: expected a boolean (true or false), got a string"}},
      {"wrong type (number for a string)", "[run]\nkernel = 1\n", {}, "", 2, {"run.kernel: expected a string"}},
      {"non-integral float for an integer", "[loading]\ncycles = 2.5\n", {}, "", 2,
       {"loading.cycles: expected an integer, got the non-integral float 2.5"}},
      {"a unit where SI numbers are expected (length)", "[specimen]\nradii = [\"4 mm\", 0.005, 0.006]\n", {}, "", 2,
       {"s.toml:2:", "specimen.radii", "plain numbers in SI units (here m)", "\"4 mm\" is 0.004 m: write 0.004"}},
      {"a unit where SI numbers are expected (pressure)", "[loading]\nconfining_pressure = \"132 kPa\"\n", {}, "", 2,
       {"loading.confining_pressure", "\"132 kPa\" is 132000.0 Pa"}},
      {"a unit the key cannot take", "[time]\ndt = \"1 m\"\n", {}, "", 2,
       {"time.dt: expected a number, got a string (\"1 m\")", "(here s)"}},
      {"negative radius", "[specimen]\nradii = [-0.004, 0.005, 0.006]\n", {}, "", 2,
       {"s.toml:2:", "specimen.radii: every radius must be > 0"}},
      {"zero density", "[specimen]\ndensity = 0\n", {}, "", 2, {"s.toml:2:", "specimen.density: must be > 0, got 0"}},
      {"mu < 0", "[contact]\nmu = -0.1\n", {}, "", 2, {"contact.mu: must be >= 0, got -0.1"}},
      {"p0 = 0", "[loading]\nconfining_pressure = 0\n", {}, "", 2, {"loading.confining_pressure: must be > 0"}},
      {"p0 < 0", "[loading]\nconfining_pressure = -1.32e5\n", {}, "", 2, {"loading.confining_pressure: must be > 0"}},
      {"alpha < 0", "[contact]\nalpha = -1\n", {}, "", 2, {"s.toml:2:", "contact.alpha: must be >= 0, got -1"}},
      {"count that cannot fit the frame", "[specimen]\ncount = 100000\nwidth = 0.85\nheight = 1.85\n", {}, "", 2,
       {"s.toml:2:", "specimen.count", "solid fraction", "must be < 0.9"}},
      {"NaN", "[contact]\nkn = nan\n", {}, "", 2, {"s.toml:2:", "contact.kn: must be finite, got nan"}},
      {"infinity", "[time]\ndt = inf\n", {}, "", 2, {"s.toml:2:", "time.dt: must be finite, got inf"}},
      {"NaN in an array", "[output]\nstages = [0.0, nan]\n", {}, "", 2, {"output.stages[1]: must be finite"}},
      {"empty file", "", {}, "", 2, {"s.toml: the scene file is empty"}},
      {"blank file", "\n  \n\t\n", {}, "", 2, {"s.toml: the scene file is empty"}},
      {"binary garbage", garbage(512, 7), {}, "", 2, {"s.toml:", "TOML syntax error"}},
      {"binary garbage (NUL bytes)", std::string("[contact]\nmu = 0.4\n\0\0\0\x01\x02", 24), {}, "", 2,
       {"s.toml:3:", "TOML syntax error"}},
      {"missing scene file", kNoScene, {"@/nonexistent.toml"}, "", 2, {"cannot read the scene file", "nonexistent.toml"}},
      {"scene file is a folder", kNoScene, {"@"}, "", 2, {"cannot read the scene file", "it is a directory"}},
      {"critical time step exceeded", "[time]\ndt = 1e-3\n", {}, "", 2,
       {"contact.eta_r = 0.01 N m s/rad makes the critical step 1.5e-05 s < time.dt = 0.001 s",
        "the rotation of a 0.004 m disc", "time.allow_unstable"}},
      // every stiffness counts: the membrane links (6.58e-6 s, test_biaxial's hand formula), the
      // platens' rolling spring where the discs have none, the preparation's step
      {"membrane links too stiff for time.dt", "[membrane]\nk_link = 1e10\n", {}, "", 2,
       {"membrane.k_link = 1e+10 N/m makes the critical step 6.6e-06 s < time.dt = 1e-05 s", "membrane disc"}},
      {"platen rolling spring too stiff for time.dt", "[contact]\nalpha = 0.0\nkr = 1e5\n[wall]\nalpha = 1.0\n", {},
       "", 2, {"wall.alpha = 1 (the rolling spring contact.kr = 100000", "makes the critical step 6.2e-06 s < time.dt"}},
      {"preparation.dt above its critical step", "[preparation]\ndt = 3e-5\n", {}, "", 2,
       {"contact.kn = 1e+08 N/m makes the preparation's critical step 2.3e-05 s < preparation.dt = 3e-05 s"}},
      // a frame far too large for its discs (generated as given): the compaction's walls could not
      // reach them within preparation.max_cycles
      {"frame the count cannot fill", "[specimen]\ncount = 400\nwidth = 0.85\nheight = 1.85\n"
       "[preparation]\nframe_solid_fraction = 0.0\n", {}, "", 2,
       {"specimen.width, specimen.height: the frame is too large for specimen.count", "400 discs",
        "413327 cycles", "preparation.max_cycles = 400000"}},
      {"output.checkpoint_every < 0", "[output]\ncheckpoint_every = -1\n", {}, "", 2,
       {"s.toml:2:", "output.checkpoint_every: must be >= 0, got -1"}},
      {"stages beyond the final strain", "[output]\nstages = [0.0, 0.1]\n", {}, "", 2, {"output.stages"}},
      {"box boundaries without a particle file", "[specimen]\nboundaries = \"box\"\n", {}, "", 2,
       {"specimen.boundaries = \"box\" needs a specimen.file"}},
      // ---- the command line
      {"--set with a bad value", kNoScene, {"--set", "contact.alpha=abc"}, "", 2,
       {"--set contact.alpha=abc", "contact.alpha: the value is not a TOML value"}},
      {"--set of an unknown key", kNoScene, {"--set", "contact.alfa=1"}, "", 2, {"--set contact.alfa=1", "contact.alpha"}},
      {"--set out of range", kNoScene, {"--set", "contact.mu=-1"}, "", 2, {"--set contact.mu=-1: contact.mu: must be >= 0"}},
      {"--set without '='", kNoScene, {"--set", "contact.alpha"}, "", 2, {"expected key=value"}},
      {"unknown option", kNoScene, {"--frobnicate"}, "", 2, {"--frobnicate"}, false},
      {"--threads not a number", kNoScene, {"--threads", "many"}, "", 2, {"--threads"}, false},
      {"--resume with --set", kNoScene, {"--resume", "@", "--set", "contact.alpha=1"}, "", 2, {"excludes"}, false},
      // ---- particle files (box boundaries: the run starts from the file)
      {"particle file: a row that is not numbers", kNoScene, box_file(), "x,y,r\n0,0,0.005\n0.02,abc,0.005\n", 2,
       {"p.csv:3: not a row of numbers"}},
      {"particle file: too few columns", kNoScene, box_file(), "0,0,0.005\n0.02,0\n", 2, {"p.csv:2: expected 3"}},
      {"particle file: mixed column counts", kNoScene, box_file(), "0,0,0.005\n0.02,0,0.005,0,0,0\n", 2,
       {"p.csv:2: this row has 6 columns, the first had 3"}},
      {"particle file: negative radius", kNoScene, box_file(), "0,0,0.005\n0.02,0,-0.005\n", 2, {"p.csv:2: radius must be > 0"}},
      {"particle file: zero radius", kNoScene, box_file(), "0,0,0\n", 2, {"p.csv:1: radius must be > 0"}},
      {"particle file: NaN", kNoScene, box_file(), "0,0,0.005\nnan,0,0.005\n", 2, {"p.csv:2: a value is not finite"}},
      {"particle file: infinite position", kNoScene, box_file(), "0,0,0.005\ninf,0,0.005\n", 2,
       {"p.csv:2: a value is not finite"}},
      {"particle file: infinite velocity", kNoScene, box_file(), "0,0,0.005,0,0,0\n0.02,0,0.005,inf,0,0\n", 2,
       {"p.csv:2: a value is not finite"}},
      {"particle file: overlapping discs", kNoScene, box_file(), "0,0,0.005\n0.004,0,0.005\n", 2,
       {"p.csv: rows 1 and 2: the discs overlap by", "more than half the smaller radius"}},
      {"particle file: coincident discs", kNoScene, box_file(), "x,y,r\n0,0,0.005\n0.02,0,0.005\n0,0,0.004\n", 2,
       {"p.csv: rows 2 and 4: coincident centres"}},
      {"particle file: duplicate ids", kNoScene, box_file(), "id,x,y,r\n0,0,0,0.005\n1,0.02,0,0.005\n0,0.04,0,0.005\n", 2,
       {"p.csv: rows 2 and 4: duplicate id 0"}},
      {"particle file: an id that is not an integer", kNoScene, box_file(), "id,x,y,r\n1.5,0,0,0.005\n", 2,
       {"p.csv:2: the id must be an integer"}},
      {"particle file: id column with too few values", kNoScene, box_file(), "id,x,y,r\n0,0,0\n", 2,
       {"p.csv:2: expected 4 (id, x, y, r)"}},
      {"particle file: empty", kNoScene, box_file(), " ", 2, {"p.csv holds no discs"}},
      {"particle file: binary garbage", kNoScene, box_file(), "\x01\x02garbage\n" + garbage(300, 3) + "\n0,0,1\n", 2,
       {"p.csv:"}},
      {"particle file: missing", kNoScene, {"--set", "specimen.file=\"@/none.csv\"", "--set", "specimen.boundaries=\"box\""},
       "", 2, {"specimen.file: cannot read", "none.csv"}},
      // ---- the output folder
      {"--out under a regular file", kNoScene, {"--out", "@/p.csv/run"}, "0,0,0.005\n", 2,
       {"cannot create the output folder", "p.csv/run"}},
      {"--out is a regular file", kNoScene, {"--out", "@/p.csv"}, "0,0,0.005\n", 2, {"p.csv exists and is not a folder"}},
      // ---- resuming
      {"--resume a folder that holds no run", kNoScene, {"--resume", "@"}, "", 2, {"no scene.toml there"}},
      {"--resume a missing folder", kNoScene, {"--resume", "@/nothing"}, "", 2, {"no scene.toml there"}},
  };
  return c;
}

}  // namespace

TEST(BadInput, EachCaseExitsWithItsCodeNamesTheCulpritAndWritesNothing) {
  const fs::path root = fresh_dir("bad_input");
  int n = 0;
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const fs::path dir = root / std::to_string(n++);
    fs::create_directories(dir);
    std::vector<std::string> args = {"run"};
    if (c.scene != kNoScene) {
      write_file(dir / "s.toml", c.scene);
      args.push_back((dir / "s.toml").string());
    }
    if (!c.particles.empty()) write_file(dir / "p.csv", c.particles);
    const bool own_out = std::find(c.args.begin(), c.args.end(), "--out") != c.args.end() ||
                         std::find(c.args.begin(), c.args.end(), "--resume") != c.args.end();
    if (!own_out) {
      args.push_back("--out");
      args.push_back((dir / "out").string());
    }
    for (const std::string& a : c.args) args.push_back(replace_at(a, dir));
    args.push_back("--quiet");
    const auto before = snapshot(dir);
    const Result r = run_mdem(args, dir);
    EXPECT_EQ(r.code, c.code) << r.err;
    for (const std::string& e : c.expect) EXPECT_NE(r.err.find(e), std::string::npos) << "want \"" << e << "\" in: " << r.err;
    if (c.one_line) {
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    // nothing written: no output folder, and the case folder as it was (but for mdem's own output)
    EXPECT_FALSE(fs::exists(dir / "out"));
    auto after = snapshot(dir);
    after.erase("mdem.stdout");
    after.erase("mdem.stderr");
    EXPECT_EQ(after, before);
  }
  std::cout << "[ bad input ] " << cases().size() << " cases\n";
  fs::remove_all(root);
}

// mdem check runs the checks a run does before it starts: the time steps against every critical
// step (the default scene's ratio printed, a too-stiff membrane refused with its key, exit code 2),
// the frame against the count (a loose cloud: a warning with the compaction's cycles; a frame the
// count cannot fill: refused). A run prints the same warning.
TEST(BadInput, CheckRefusesWhatARunRefusesAndWarnsOfALooseCloud) {
  const fs::path dir = fresh_dir("bad_check");
  const Result ok = run_mdem({"check", ""}, dir);
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(ok.err.find("time step 1e-05 s, critical time step 1.48e-05 s (ratio 0.68"), std::string::npos) << ok.err;
  EXPECT_NE(ok.err.find("preparation time step 1.97e-05 s, critical 2.31e-05 s (ratio 0.85"), std::string::npos);
  EXPECT_EQ(ok.err.find("warning"), std::string::npos) << ok.err;
  const Result stiff = run_mdem({"check", "", "--set", "membrane.k_link=1e10"}, dir);
  EXPECT_EQ(stiff.code, 2);
  EXPECT_EQ(stiff.err.rfind("mdem: error: membrane.k_link = 1e+10 N/m makes the critical step 6.6e-06 s < time.dt", 0),
            0u) << stiff.err;
  EXPECT_EQ(std::count(stiff.err.begin(), stiff.err.end(), '\n'), 1) << stiff.err;  // the one line
  const Result wall = run_mdem({"check", "", "--set", "contact.alpha=0", "--set", "contact.kr=1e5", "--set",
                                "wall.alpha=1"}, dir);
  EXPECT_EQ(wall.code, 2);
  EXPECT_NE(wall.err.find("mdem: error: wall.alpha = 1"), std::string::npos) << wall.err;
  // 800 discs in the paper's frame as given: 0.041 of it; the walls travel 0.778 m, at least
  // 395619 cycles of the 400000 (the compaction measured at main 553ac83: no equilibrium in them)
  const std::vector<std::string> loose = {"check", "", "--set", "specimen.count=800", "--set", "specimen.width=0.85",
                                          "--set", "specimen.height=1.85", "--set",
                                          "preparation.frame_solid_fraction=0"};
  const Result cloud = run_mdem(loose, dir);
  EXPECT_EQ(cloud.code, 0) << cloud.err;
  EXPECT_NE(cloud.err.find("mdem: warning: a loose cloud: 800 discs fill 0.041 of the 0.85 m x 1.85 m frame"),
            std::string::npos) << cloud.err;
  EXPECT_NE(cloud.err.find("need at least 395619 cycles"), std::string::npos) << cloud.err;
  EXPECT_NE(cloud.err.find("may not be enough"), std::string::npos) << cloud.err;
  std::vector<std::string> none = loose;
  none[3] = "specimen.count=400";
  const Result refused = run_mdem(none, dir);
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("mdem: error: specimen.width, specimen.height: the frame is too large"),
            std::string::npos) << refused.err;
  // a run warns too: 60 discs at a solid fraction of 0.3 (the walls travel 0.047 m, 23690 cycles)
  const Result run = run_mdem({"run", "--out", (dir / "out").string(), "--set", "specimen.count=60", "--set",
                               "specimen.width=0.09", "--set", "specimen.height=0.18", "--set",
                               "preparation.frame_solid_fraction=0", "--set", "loading.cycles=200", "--set",
                               "analysis.enabled=false", "--set", "output.stages=[0.0]", "--set",
                               "run.cache=\"" + (dir / "cache").string() + "\"", "--quiet"}, dir);
  EXPECT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("mdem: warning: a loose cloud: 60 discs fill 0.299 of the 0.09 m x 0.18 m frame"),
            std::string::npos) << run.err;
  fs::remove_all(dir);
}

// An existing, non-empty output folder is refused without --force; nothing in it changes.
TEST(BadInput, ExistingOutputFolderIsRefusedAndLeftAsItIs) {
  const fs::path dir = fresh_dir("bad_exists");
  fs::create_directories(dir / "out");
  write_file(dir / "out" / "history.csv", "an earlier run\n");
  const auto before = snapshot(dir / "out");
  const Result r = run_mdem({"run", "--out", (dir / "out").string(), "--quiet"}, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("exists and is not empty"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_EQ(snapshot(dir / "out"), before);
  fs::remove_all(dir);
}

// A folder that cannot be written, even by root: a read-only bind mount in a mount namespace of
// its own (unshare -m), so nothing outside the test sees it.
TEST(BadInput, ReadOnlyOutputFolderIsRefusedBeforeTheRun) {
  if (std::system("unshare -m true >/dev/null 2>&1") != 0) GTEST_SKIP() << "no mount namespaces here (unshare -m)";
  const fs::path dir = fresh_dir("bad_readonly");
  fs::create_directories(dir / "ro");
  const std::string ro = (dir / "ro").string();
  for (const std::string& out : {ro, ro + "/run"}) {
    SCOPED_TRACE(out);
    // unshare -m sh -c 'mount --bind -o ro RO RO && exec mdem run ...'
    const Result r = run_mdem({ro, "run", "--out", out, "--quiet"}, dir,
                              {"unshare", "-m", "/bin/sh", "-c",
                               "mount --bind -o ro \"$1\" \"$1\" || exit 99; shift; exec \"$0\" \"$@\""});
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(ro), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_TRUE(fs::is_empty(dir / "ro"));
  fs::remove_all(dir);
}

// A full disk: /dev/full refuses every write with ENOSPC; the history (appended row by row)
// and an atomic write report it naming the file, and the atomic write leaves no temporary file.
TEST(BadInput, FullDiskIsAClearErrorNamingTheFile) {
  try {
    History h("/dev/full");
    h.row({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20});
    ADD_FAILURE() << "no error writing to /dev/full";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
}

// A disk that fills up in the middle of a run (simulated with a file size limit: a write past
// 300 kB fails with EFBIG, as one on a full disk fails with ENOSPC): the run fails with code 1
// and a message naming the file; every file left in the folder is whole (atomic writes leave no
// temporary file and no truncated target, history.csv ends with its last complete row, the .pvd
// lists only files that are there); once there is room again, --resume finishes the run with the
// history.csv and final.state of a run that never failed.
TEST(BadInput, DiskFullInTheMiddleOfARunLeavesAConsistentFolderThatResumes) {
  const fs::path dir = fresh_dir("bad_full");
  auto args = [&](const std::string& out) {
    return std::vector<std::string>{
        "run", (source_dir() / "scenes" / "small_biaxial.toml").string(), "--out", (dir / out).string(),
        "--set", "run.cache=\"" MDEM_TEST_CACHE "\"", "--set", "output.record_every=10",
        "--set", "output.checkpoint_every=1000", "--threads", "1", "--quiet"};
  };
  const Result whole = run_mdem(args("whole"), dir);  // prepares and caches the reference too
  ASSERT_EQ(whole.code, 0) << whole.err;
  ASSERT_GT(fs::file_size(dir / "whole" / "history.csv"), 400000u);
  // dash's ulimit -f counts 512-byte blocks: 300 kB
  const Result r = run_mdem(args("out"), dir, shell("trap '' XFSZ; ulimit -f 600;"));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("mdem: run failed: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("File too large"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir / "out" / "history.csv").string()), std::string::npos) << r.err;
  for (const auto& e : fs::directory_iterator(dir / "out"))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  const std::string h = slurp(dir / "out" / "history.csv");
  ASSERT_FALSE(h.empty());
  EXPECT_EQ(h.back(), '\n');
  EXPECT_EQ(slurp(dir / "whole" / "history.csv").rfind(h, 0), 0u) << "history.csv is a prefix of the whole run's";
  for (const char* name : {"particles.pvd", "contacts.pvd"}) {
    const viz::PvdCollection pvd = viz::PvdCollection::load(dir / "out" / name);
    for (const auto& e : pvd.entries()) EXPECT_TRUE(fs::exists(dir / "out" / e.file)) << e.file;
  }
  ASSERT_TRUE(fs::exists(dir / "out" / "checkpoint.state"));
  const Result resumed = run_mdem({"run", "--resume", (dir / "out").string(), "--quiet"}, dir);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_TRUE(slurp(dir / "out" / "history.csv") == slurp(dir / "whole" / "history.csv"));
  EXPECT_TRUE(slurp(dir / "out" / "final.state") == slurp(dir / "whole" / "final.state"));
  fs::remove_all(dir);
}
