// The main job end to end on a small specimen: generation is seeded, the reference assembly is
// consolidated to p0, the compression run finishes with sensible numbers, and the whole run is
// bit-identical on 1 and 2 threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <functional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "app_support.hpp"
#include "biaxial_run.hpp"
#include "checkpoint.hpp"
#include "mdem/biaxial/laws.hpp"
#include "mdem/biaxial/specimen.hpp"
#include "mdem/scene.hpp"
#include "particle_file.hpp"
#include "output.hpp"
#include "mdem/viz/pvd.hpp"
#include "mdem/viz/state_io.hpp"
#include "mdem/viz/vtu.hpp"
#include "mdem/biaxial/platens.hpp"
#include "mdem/format.hpp"

#include <toml++/toml.h>

namespace fs = std::filesystem;
using namespace mdem;

namespace {

using test::fresh_dir;
using test::slurp;
using test::source_dir;
using test::Result;
using test::run_mdem;

Scene small_scene(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"output.record_every=200"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return load_scene(source_dir() / "scenes" / "small_biaxial.toml", sets);
}

/// The numeric rows of a history.csv (comment lines dropped), read by column name.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  [[nodiscard]] std::size_t col(const std::string& name) const {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::runtime_error("history.csv has no column " + name);
    return static_cast<std::size_t>(it - names.begin());
  }
  [[nodiscard]] double at(std::size_t row, const std::string& name) const { return rows.at(row).at(col(name)); }
  [[nodiscard]] std::size_t size() const { return rows.size(); }
};

Table rows(const fs::path& f) {
  std::ifstream in(f);
  std::string line;
  Table out;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    if (out.names.empty()) {
      while (std::getline(ss, cell, ',')) out.names.push_back(cell);
      continue;
    }
    std::vector<double> r;
    while (std::getline(ss, cell, ',')) r.push_back(std::stod(cell));
    EXPECT_EQ(r.size(), out.names.size()) << line;
    out.rows.push_back(r);
  }
  return out;
}

}  // namespace

TEST(BiaxialRun, SmallSpecimenConsolidatesAndShearsWithSensibleNumbers) {
  const fs::path dir = fresh_dir("run");
  const Scene sc = small_scene({"run.cache=\"" + (dir / "cache").string() + "\""});
  RunOptions opt;
  opt.out = dir / "out";
  opt.progress = 0;
  opt.scene_text = to_toml(sc);
  ASSERT_EQ(run_scene(sc, opt), 0);
  for (const char* f : {"history.csv", "summary.json", "scene.toml", "particles.pvd", "contacts.pvd",
                        "particles_0000.vtu", "reference.state", "final.state", "FIELDS.md"})
    EXPECT_TRUE(fs::exists(opt.out / f)) << f;

  const auto h = rows(opt.out / "history.csv");
  ASSERT_GT(h.size(), 10u);
  const double p0 = sc.loading.confining_pressure;
  const std::size_t last = h.size() - 1;
  // the reference assembly: sigma11 at p0 (stress_tolerance), sigma22 within lateral_tolerance
  EXPECT_NEAR(h.at(0, "sigma11") / p0, 1.0, 2 * sc.preparation.stress_tolerance);
  EXPECT_NEAR(h.at(0, "sigma22") / p0, 1.0, sc.preparation.lateral_tolerance);
  // in equilibrium the boundary stress is the contact average (Bardet & Proubet) but for what the
  // membranes carry: the chain's tension and the inclined contacts in its grooves take part of the
  // axial load off the platens; on this specimen, 15 discs wide, up to 8 % (measured)
  EXPECT_NEAR(h.at(0, "boundary_ratio"), h.at(0, "sigma11") / p0, 0.1);
  for (std::size_t k = 0; k < h.size(); ++k)
    EXPECT_DOUBLE_EQ(h.at(k, "boundary_ratio"), h.at(k, "platen_stress") / p0) << k;
  // sigma11 rises well above p0: a frictional specimen (mu = 0.49, alpha = 5) reaches a stress
  // ratio above 2 (2D discs, [model-notes 7]: 2-2.6 without rolling resistance, more with it).
  // The contact-based sigma22 never drops below the membranes' p0 (the frictional platens add
  // confinement at the ends, so the volume average is at or above p0).
  double peak = 0, epsv_min = 1, epsv_max = -1;
  for (std::size_t k = 0; k < h.size(); ++k) {
    EXPECT_GT(h.at(k, "sigma22") / p0, 0.97) << "sigma22 at eps11 = " << h.at(k, "eps11");
    peak = std::max(peak, h.at(k, "stress_ratio"));
    epsv_min = std::min(epsv_min, h.at(k, "epsv"));
    epsv_max = std::max(epsv_max, h.at(k, "epsv"));
  }
  EXPECT_GT(peak, 2.0);
  // a dense specimen: compressive first, then dilatant (the paper's Fig. 6)
  EXPECT_GT(epsv_max, 5e-4);
  EXPECT_LT(h.at(last, "epsv"), 0.0);
  EXPECT_LT(h.at(last, "epsv"), epsv_max - 1e-3);
  // axial strain reaches the scene's target at the last row
  EXPECT_NEAR(h.at(last, "eps11"), sc.loading.axial_strain, 1e-9);
  // the membranes carry a small share of the axial load (about one disc width per end disc)
  for (std::size_t k = 0; k < h.size(); ++k) EXPECT_LT(h.at(k, "membrane_load_share"), 0.12);
  fs::remove_all(dir);
}

namespace {
// Runs the small scene with `set` (3000 compression cycles, its own reference cache) into
// dir/out<tag>; returns its history.csv and final.state.
std::pair<std::string, std::string> run_small(const fs::path& dir, int tag, const std::string& set) {
  const Scene sc = small_scene({set, "run.cache=\"" + (dir / ("cache" + std::to_string(tag))).string() + "\"",
                                "loading.cycles=3000"});
  RunOptions opt;
  opt.out = dir / ("out" + std::to_string(tag));
  opt.progress = 0;
  opt.scene_text = to_toml(sc);
  EXPECT_EQ(run_scene(sc, opt), 0);
  return {slurp(opt.out / "history.csv"), slurp(opt.out / "final.state")};
}
}  // namespace

TEST(BiaxialRun, OneAndTwoThreadsGiveBitIdenticalRuns) {
  // the mdem binary with every loop threaded, even for this small specimen
  // (MDEM_PARALLEL_THRESHOLD=0, mdem/threading.hpp), on 1 and 2 threads
  const fs::path dir = fresh_dir("threads");
  auto run = [&](int threads) {
    const fs::path out = dir / ("out" + std::to_string(threads));
    const Result r = run_mdem({"run", (source_dir() / "scenes" / "small_biaxial.toml").string(), "--out", out.string(),
                               "--quiet", "--threads", std::to_string(threads), "--set", "output.record_every=200",
                               "--set", "loading.cycles=3000", "--set", "run.cache=" + (dir / "cache").string()},
                              dir, test::shell("MDEM_PARALLEL_THRESHOLD=0"));
    EXPECT_EQ(r.code, 0) << r.err;
    // summary.json says how the threads were used: a fixed count, or the adapted one's cycles
    const toml::table summary = read_flat_json(out / "summary.json");
    const toml::node_view use = summary["thread_use"];
    EXPECT_EQ(use["adaptive"].value_or(true), threads == 0) << threads;
    if (threads == 0) {
      const auto on1 = use["cycles_on_1"].value_or(std::int64_t{-1}), on2 = use["cycles_on_all"].value_or(std::int64_t{-1});
      EXPECT_GE(use["all"].value_or(0), 1);
      if (use["all"].value_or(0) > 1) {
        EXPECT_GT(on1, 0) << "the governor tried one thread";
        EXPECT_GT(on2, 0) << "and all";
      }
      // the preparation's and the compression's cycles, not those that rebuilt
      EXPECT_LE(on1 + on2, summary["cycles"].value_or(std::int64_t{0}) + summary["preparation_cycles"].value_or(std::int64_t{0}));
      EXPECT_GT(use["seconds_per_cycle_1"].value_or(0.0), 0.0);
    }
    // where the compression's time went: parts of it, each no more than the whole
    const toml::node_view in = summary["compression_time_in"];
    const double whole = summary["compression_seconds"].value_or(-1.0);
    const double measured = in["measured_cycles_s"].value_or(-1.0), snaps = in["snapshots_s"].value_or(-1.0);
    EXPECT_GE(snaps, 0.0);
    EXPECT_GE(measured, snaps) << "the snapshots are taken in measured cycles";
    EXPECT_LE(measured + in["checkpoints_s"].value_or(-1.0), whole);
    EXPECT_GE(in["checkpoints_s"].value_or(-1.0), 0.0);
    EXPECT_GT(in["rebuilds_s"].value_or(-1.0), 0.0);
    EXPECT_LE(in["rebuilds_s"].value_or(-1.0), whole);
    EXPECT_GT(in["rebuilds"].value_or(std::int64_t{0}), 0);
    EXPECT_LE(in["rebuilds"].value_or(std::int64_t{0}), summary["rebuilds"].value_or(std::int64_t{0}));
    // the speed bound settled some of the compression's neighbour checks, but not those of its
    // rebuilds' cycles
    const auto by_speed = in["checked_by_speed"].value_or(std::int64_t{-1});
    EXPECT_GT(by_speed, 0);
    EXPECT_LE(by_speed + in["rebuilds"].value_or(std::int64_t{0}), summary["cycles"].value_or(std::int64_t{0}));
    return std::pair{slurp(out / "history.csv"), slurp(out / "final.state")};
  };
  const auto one = run(1);
  fs::remove_all(dir / "cache");  // the second prepares its own reference assembly too
  const auto two = run(2);
  const auto adapted = run(0);  // on the second's cached assembly
  EXPECT_FALSE(one.first.empty());
  EXPECT_EQ(one.first, two.first);    // history.csv
  EXPECT_EQ(one.second, two.second);  // final.state
  EXPECT_EQ(one.first, adapted.first);
  EXPECT_EQ(one.second, adapted.second);
  fs::remove_all(dir);
}

TEST(BiaxialRun, SkinDoesNotChangeTheRun) {
  // The candidate-pair skin decides when the lists are rebuilt and so the order of the particle
  // arrays (sorted at each rebuild); nothing that feeds back into the motion may depend on that
  // order: the preparation's servo and equilibrium checks read the stress, the unbalanced force
  // and the membrane offsets, which are summed in id and key order. The whole run, preparation
  // included (each skin prepares its own reference assembly), must give the same history.csv
  // (final.state keeps the arrays in their order, which differs).
  const fs::path dir = fresh_dir("skin");
  const auto narrow = run_small(dir, 0, "neighbour.skin=1.0e-3");
  const auto wide = run_small(dir, 1, "neighbour.skin=2.5e-3");
  EXPECT_FALSE(narrow.first.empty());
  EXPECT_EQ(narrow.first, wide.first);
  fs::remove_all(dir);
}

TEST(BiaxialRun, AnEscapedDiscStopsTheRunNamingTheCycleOfTheRunAndOfTheCompression) {
  // a strain of 0.3 in 3 cycles throws discs out of the small specimen: the run stops with an
  // error that names the disc, the system's cycle (preparation included) and the compression's
  // own cycle, the one history.csv counts
  const fs::path dir = fresh_dir("escape");
  const Result r = run_mdem({"run", (source_dir() / "scenes" / "small_biaxial.toml").string(), "--out",
                             (dir / "out").string(), "--quiet", "--set", "loading.cycles=3", "--set",
                             "loading.axial_strain=0.3", "--set", "run.cache=" + (dir / "cache").string()},
                            dir);
  EXPECT_NE(r.code, 0);
  const std::size_t at = r.err.find("escaped the specimen at cycle ");
  ASSERT_NE(at, std::string::npos) << r.err;
  unsigned long long cycle = 0, compression = 0;
  ASSERT_EQ(std::sscanf(r.err.c_str() + at, "escaped the specimen at cycle %llu (compression cycle %llu,", &cycle,
                        &compression),
            2)
      << r.err;
  EXPECT_GE(compression, 1u);
  EXPECT_LE(compression, 3u);
  EXPECT_GT(cycle, compression) << "the system's count includes the preparation's cycles";
  fs::remove_all(dir);
}

TEST(BiaxialRun, ExistingOutputFolderIsRefusedWithoutForce) {
  const fs::path dir = fresh_dir("exists");
  std::ofstream(dir / "keep.txt") << "x";
  const Scene sc = small_scene();
  RunOptions opt;
  opt.out = dir;
  opt.progress = 0;
  EXPECT_THROW(run_scene(sc, opt), std::runtime_error);
  EXPECT_TRUE(fs::exists(dir / "keep.txt"));
  fs::remove_all(dir);
}

// mdem check prints the effective scene (to_toml, every key of the parameter table with its unit,
// meaning and range; test_scene checks it against the table) and mdem params the table itself.
TEST(Check, PrintsTheEffectiveSceneAndParamsTheTable) {
  const fs::path dir = fresh_dir("check");
  const fs::path scene = source_dir() / "scenes" / "small_biaxial.toml";
  const Result c = run_mdem({"check", scene.string(), "--set", "contact.alpha=1"}, dir);
  EXPECT_EQ(c.code, 0) << c.err;
  // the first line names the reference assembly the scene's runs share; then the scene
  const Scene loaded = load_scene(scene, {"contact.alpha=1"});
  const std::string first = "# reference assembly: " + reference_cache_name(loaded, "");
  ASSERT_EQ(c.out.rfind(first, 0), 0u) << c.out.substr(0, 200);
  EXPECT_EQ(c.out.substr(c.out.find('\n') + 1), to_toml(loaded));
  EXPECT_NE(c.out.find("alpha = 1.0                             # -, rolling resistance coefficient"), std::string::npos)
      << c.out;
  const Result p = run_mdem({"params"}, dir);
  EXPECT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(p.out, scene_parameters_markdown());
  fs::remove_all(dir);
}

TEST(StateFile, RoundTripAndCorruptionIsRefused) {
  System sys = scene_system(Scene{});
  sys.params.specimen = table1_law(0.0);
  sys.particles.add(0.0, 0.0, 0.005, 2600);
  sys.particles.add(0.0099, 0.0, 0.005, 2600);
  sys.step();
  const fs::path dir = fresh_dir("state");
  save_state(dir / "s.state", sys, {{"answer", 42.0}});
  System back;
  const StateMeta meta = load_state(dir / "s.state", back);
  EXPECT_EQ(meta.at("answer"), 42.0);
  EXPECT_EQ(back.particles.x, sys.particles.x);
  EXPECT_EQ(back.contacts.u_s, sys.contacts.u_s);
  std::string bytes = slurp(dir / "s.state");
  bytes[bytes.size() / 2] ^= 0x40;
  std::ofstream(dir / "bad.state", std::ios::binary) << bytes;
  System bad;
  EXPECT_THROW(load_state(dir / "bad.state", bad), std::runtime_error);
  std::ofstream(dir / "foreign.state", std::ios::binary) << "not a state file at all";
  EXPECT_THROW(load_state(dir / "foreign.state", bad), std::runtime_error);
  fs::remove_all(dir);
}

namespace {
fs::path write_file(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}
}  // namespace

TEST(ParticleFile, ReadsRowsAndRefusesBadOnesNamingTheRow) {
  const fs::path dir = fresh_dir("pfile");
  const auto good = write_file(dir, "good.csv", "# a comment\nx,y,r\n0,0,0.005\n0.0099,0,0.005\n\n0.02,0,0.004\n");
  const ParticleFile pf = read_particle_file(good);
  ASSERT_EQ(pf.x.size(), 3u);
  EXPECT_EQ(pf.x[1], 0.0099);
  EXPECT_EQ(pf.r[2], 0.004);
  EXPECT_EQ(pf.vx[0], 0.0);
  const auto six = write_file(dir, "six.csv", "0,0,0.005,1,2,3\n");
  EXPECT_EQ(read_particle_file(six).omega[0], 3.0);

  auto message = [&](const std::string& text) {
    try {
      read_particle_file(write_file(dir, "bad.csv", text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("0,0,0.005\n1,1\n").find(":2: expected 3"), std::string::npos) << message("0,0,0.005\n1,1\n");
  EXPECT_NE(message("0,0,0.005\n1,abc,0.005\n").find(":2: not a row of numbers"), std::string::npos);
  EXPECT_NE(message("0,0,-0.005\n").find(":1: radius must be > 0"), std::string::npos);
  EXPECT_NE(message("0,0,nan\n").find(":1: a value is not finite"), std::string::npos);
  EXPECT_NE(message("0,0,0.005\n0,0,0.004\n").find("rows 1 and 2: coincident"), std::string::npos);
  EXPECT_NE(message("0,0,0.005\n0.002,0,0.005\n").find("rows 1 and 2: the discs overlap"), std::string::npos);
  EXPECT_NE(message("# only a comment\n").find("holds no discs"), std::string::npos);
  EXPECT_NE(message("0,0,0.005\n1,1,0.005,0,0,0\n").find(":2: this row has 6 columns"), std::string::npos);
  fs::remove_all(dir);
}

// The scene of a particle file in a rigid box, compressed by 1 % in 4000 cycles, run into dir/out.
RunOptions run_file_in_box(const fs::path& dir, const fs::path& file) {
  const Scene sc = load_scene("", {"specimen.file=\"" + file.string() + "\"", "specimen.boundaries=\"box\"",
                                   "loading.cycles=4000", "loading.axial_strain=0.01",
                                   "output.stages=[0.0, 0.01]", "output.record_every=500"});
  RunOptions opt;
  opt.out = dir / "out";
  opt.progress = 0;
  opt.scene_text = to_toml(sc);
  EXPECT_EQ(run_scene(sc, opt), 0);
  return opt;
}

TEST(BiaxialRun, ParticleFileInARigidBoxIsCompressed) {
  const fs::path dir = fresh_dir("box");
  std::string csv = "x,y,r\n";
  // a square lattice of 10 x 16 touching discs
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 10; ++i)
      csv += std::to_string(0.005 + 0.01 * i) + "," + std::to_string(0.005 + 0.01 * j) + ",0.005\n";
  const auto f = write_file(dir, "lattice.csv", csv);
  const RunOptions opt = run_file_in_box(dir, f);
  ASSERT_FALSE(HasFailure());
  const auto h = rows(opt.out / "history.csv");
  ASSERT_GT(h.size(), 0u);
  EXPECT_NEAR(h.at(h.size() - 1, "eps11"), 0.01, 1e-9);  // eps11 reached
  EXPECT_GT(h.at(h.size() - 1, "sigma11"), 1e4);         // the platens load the specimen: sigma11 > 0
  EXPECT_TRUE(fs::exists(opt.out / "particles_0001.vtu"));
  fs::remove_all(dir);
}

// A particle file's discs keep the file's coordinates (here far from the origin, below y = 0):
// reference.state and the first snapshot's VTU hold them bit for bit, the rigid box stands around
// their bounding box, and after the compression (1 % of 0.16 m) final.state has every disc within
// 2 mm of its place in the file and the side walls where the file's box put them.
TEST(BiaxialRun, ParticleFileDiscsKeepTheirCoordinates) {
  const fs::path dir = fresh_dir("file_coords");
  std::string csv = "x,y,r\n";
  std::vector<double> fx, fy;
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 10; ++i) {
      fx.push_back(10.0 + 0.005 + 0.01 * i + (j % 2) * 1e-4);
      fy.push_back(-3.0 + 0.005 + 0.01 * j);
      csv += shortest(fx.back()) + "," + shortest(fy.back()) + ",0.005\n";
    }
  const auto f = write_file(dir, "lattice.csv", csv);
  const ParticleFile pf = read_particle_file(f);
  ASSERT_EQ(pf.x.size(), fx.size());
  ASSERT_EQ(pf.x[17], fx[17]);  // the file's text reads back to the same doubles
  const RunOptions opt = run_file_in_box(dir, f);
  ASSERT_FALSE(HasFailure());

  System ref;
  load_state(opt.out / "reference.state", ref);
  ASSERT_EQ(ref.particles.size(), fx.size());
  for (std::uint32_t id = 0; id < fx.size(); ++id) {
    const std::uint32_t k = ref.particles.index_of[id];
    EXPECT_EQ(ref.particles.x[k], fx[id]) << id;
    EXPECT_EQ(ref.particles.y[k], fy[id]) << id;
  }
  const double x0 = 10.0, x1 = 10.1 + 1e-4, y0 = -3.0, y1 = -3.0 + 0.16;
  ASSERT_EQ(ref.walls.size(), 4u);
  EXPECT_NEAR(ref.walls[wall_left].wall.px, x0, 1e-12);
  EXPECT_NEAR(ref.walls[wall_right].wall.px, x1, 1e-12);
  EXPECT_NEAR(ref.walls[wall_bottom].wall.py, y0, 1e-12);
  EXPECT_NEAR(ref.walls[wall_top].wall.py, y1, 1e-12);

  const viz::VtuSummary vtu = viz::read_vtu_summary(opt.out / "particles_0000.vtu");
  const viz::ArraySummary* ids = viz::VtuSummary::find(vtu.point_data, "id");
  ASSERT_NE(ids, nullptr);
  ASSERT_EQ(vtu.points, fx.size());
  for (std::size_t q = 0; q < vtu.points; ++q) {
    const auto id = static_cast<std::size_t>(ids->ints.at(q));
    EXPECT_EQ(vtu.xyz[3 * q], fx.at(id)) << id;
    EXPECT_EQ(vtu.xyz[3 * q + 1], fy.at(id)) << id;
  }

  System fin;
  load_state(opt.out / "final.state", fin);
  for (std::uint32_t id = 0; id < fx.size(); ++id) {
    const std::uint32_t k = fin.particles.index_of[id];
    EXPECT_NEAR(fin.particles.x[k], fx[id], 2e-3) << id;
    EXPECT_NEAR(fin.particles.y[k], fy[id], 2e-3) << id;
  }
  EXPECT_EQ(fin.walls[wall_left].wall.px, ref.walls[wall_left].wall.px);
  EXPECT_EQ(fin.walls[wall_right].wall.px, ref.walls[wall_right].wall.px);
  EXPECT_NE(slurp(opt.out / "log.txt").find("at their coordinates"), std::string::npos);
  fs::remove_all(dir);
}

// loading.mode = "step_relax": the platens close by step_strain h0, then hold until the
// unbalanced-force ratio is below relax_tolerance; one history row per relaxed step, at exactly
// k step_strain; the stage snapshots at the ends of their steps; interrupted in the middle of a
// hold (SIGINT) and resumed, the run ends bit for bit as one never stopped.
TEST(BiaxialRun, StepRelaxHoldsEveryStepUntilRelaxedAndResumesInAHold) {
  const fs::path dir = fresh_dir("steps");
  const std::vector<std::string> sets = {"loading.mode=step_relax", "loading.step_strain=0.0055",
                                         "loading.cycles=4000", "loading.relax_max_cycles=3000",
                                         "loading.relax_tolerance=2e-4", "output.checkpoint_every=0",
                                         "run.cache=\"" + (dir / "cache").string() + "\""};
  const Scene sc = small_scene(sets);
  auto run = [&](const fs::path& out, std::function<void(System&, std::int64_t)> after) {
    RunOptions opt;
    opt.out = out;
    opt.progress = 0;
    opt.scene_text = to_toml(sc);
    opt.after_cycle = std::move(after);
    return run_scene(sc, opt);
  };
  ASSERT_EQ(run(dir / "whole", {}), 0);
  const auto h = rows(dir / "whole" / "history.csv");
  ASSERT_EQ(h.size(), 11u);  // the reference assembly and 10 steps
  const std::string summary = slurp(dir / "whole" / "summary.json");
  const auto at_max = summary.find("\"holds_at_max_cycles\" : ");
  ASSERT_NE(at_max, std::string::npos) << summary;
  const int holds_at_max = std::stoi(summary.substr(at_max + 24));
  int unrelaxed = 0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    EXPECT_NEAR(h.at(k, "eps11"), 0.0055 * static_cast<double>(k), 1e-12) << k;
    if (k == 0) continue;  // the reference assembly (within the preparation's tolerance)
    unrelaxed += h.at(k, "unbalanced_ratio") < sc.loading.relax_tolerance ? 0 : 1;
    EXPECT_GT(h.at(k, "cycle"), h.at(k - 1, "cycle") + 400) << "a step is at least its 400 cycles of motion";
  }
  EXPECT_EQ(unrelaxed, holds_at_max) << "a row above the tolerance only where a hold ended at relax_max_cycles";
  EXPECT_LT(holds_at_max, 10);
  EXPECT_GT(h.at(10, "cycle"), 4000.0);  // motion plus holds
  for (int s = 0; s < 6; ++s) {
    char name[32];
    std::snprintf(name, sizeof name, "particles_%04d.vtu", s);
    EXPECT_TRUE(fs::exists(dir / "whole" / name)) << name;
  }

  // interrupted in a hold: the cycle after the first step's motion ends and a few more
  int step_end = -1;
  {
    const auto c1 = static_cast<std::int64_t>(h.at(1, "cycle"));
    step_end = static_cast<int>(c1 - 200);  // inside step 1's hold (it lasts more than 200 cycles)
    ASSERT_GT(step_end, 400);
  }
  EXPECT_THROW(run(dir / "cut", [&](System&, std::int64_t c) {
                 if (c == step_end) request_interrupt(SIGINT);
               }),
               Interrupted);
  request_interrupt(0);
  RunOptions opt;
  opt.out = dir / "cut";
  opt.progress = 0;
  opt.scene_text = slurp(dir / "cut" / "scene.toml");
  opt.resume = true;
  ASSERT_EQ(run_scene(sc, opt), 0);
  EXPECT_TRUE(slurp(dir / "whole" / "history.csv") == slurp(dir / "cut" / "history.csv"));
  EXPECT_TRUE(slurp(dir / "whole" / "final.state") == slurp(dir / "cut" / "final.state"));
  fs::remove_all(dir);
}

// mdem prepare: the reference assembly alone (cached, reference.state, reference.json), which a
// later run then takes from the cache; reference.json's statistics are that run's first history
// row (the same force pass on the same state, measured by other code).
TEST(BiaxialRun, PrepareMakesTheReferenceAssemblyThatARunThenTakesFromTheCache) {
  const fs::path dir = fresh_dir("prepare");
  const std::string scene = (source_dir() / "scenes" / "small_biaxial.toml").string();
  const std::string cache = "run.cache=\"" + (dir / "cache").string() + "\"";
  const Result p = run_mdem({"prepare", scene, "--out", (dir / "ref").string(), "--set", cache, "--quiet"}, dir);
  ASSERT_EQ(p.code, 0) << p.err;
  for (const char* f : {"reference.state", "reference.json", "summary.json", "scene.toml", "log.txt"})
    EXPECT_TRUE(fs::exists(dir / "ref" / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "ref" / "history.csv"));
  const Result r = run_mdem({"run", scene, "--out", (dir / "run").string(), "--set", cache, "--set",
                             "loading.cycles=400", "--set", "output.stages=[0]", "--set", "analysis.enabled=false",
                             "--quiet"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(dir / "run" / "log.txt").find("reference assembly from the cache"), std::string::npos);
  EXPECT_EQ(slurp(dir / "ref" / "reference.state"), slurp(dir / "run" / "reference.state"));
  const toml::table ref = read_flat_json(dir / "ref" / "reference.json");
  const auto h = rows(dir / "run" / "history.csv");
  const double p0 = 1.32e5;
  // the same contacts and area as the run's first row (whose stresses also hold the platens' start:
  // the dashpots of the platen contacts, about 1 %)
  EXPECT_DOUBLE_EQ(ref["coordination"].value_or(0.0), h.at(0, "coordination"));
  EXPECT_DOUBLE_EQ(ref["area_m2"].value_or(0.0), h.at(0, "area"));
  EXPECT_NEAR(ref["sigma11_p0"].value_or(0.0), h.at(0, "sigma11") / p0, 0.03);
  // the stresses of the last equilibrium check of the preparation (its log, to its 5 digits)
  const std::string log = slurp(dir / "ref" / "log.txt");
  const auto relax = log.find("relax: equilibrium after");
  ASSERT_NE(relax, std::string::npos) << log;
  const auto s11 = log.find("sigma11/p0 = ", relax), s22 = log.find("sigma22/p0 = ", relax);
  EXPECT_NEAR(ref["sigma11_p0"].value_or(0.0), std::stod(log.substr(s11 + 13, 7)), 2e-5);
  EXPECT_NEAR(ref["sigma22_p0"].value_or(0.0), std::stod(log.substr(s22 + 13, 7)), 2e-5);
  EXPECT_GT(ref["solid_fraction"].value_or(0.0), 0.8);  // dense (frictionless compaction)
  EXPECT_LT(ref["fabric_anisotropy"].value_or(1.0), 0.2);  // consolidated isotropically
  // the platens' rolling resistance does not shape the assembly (it is not in its key): with
  // wall.alpha = 1 the preparation makes the same assembly bit for bit
  const Result w = run_mdem({"prepare", scene, "--out", (dir / "ref_wall").string(), "--set",
                             "run.cache=\"" + (dir / "cache_wall").string() + "\"", "--set", "wall.alpha=1", "--quiet"}, dir);
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_EQ(slurp(dir / "ref" / "reference.state"), slurp(dir / "ref_wall" / "reference.state"));
  // a box scene has no reference assembly: refused before anything is written
  const Result bad = run_mdem({"prepare", scene, "--out", (dir / "bad").string(), "--set",
                               "specimen.boundaries=\"none\"", "--set", "specimen.file=\"x.csv\""}, dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}

// ---- an open scene (specimen.boundaries = "none"): two discs of a particle file collide

namespace {

struct OpenRun {
  fs::path out;
  Table h;
  toml::table summary;
};

// Disc A (r 5 mm) at 1 m/s, 0.2 m/s towards disc B (r 7 mm, spinning at 3 rad/s) coming at
// 0.5 m/s: they meet after about 5.6 ms (off centre), touch for about 0.12 ms (120 cycles of 1 us)
// and part; 20 ms in all.
OpenRun collide(const fs::path& dir, const std::string& name, const std::vector<std::string>& law,
               std::int64_t stop_at = -1, bool resume = false) {
  const fs::path csv = dir / "two_discs.csv";
  // (where the discs were when a file's discs were shifted to start at the origin; they now keep
  // the file's coordinates)
  test::write_file(csv, "x,y,r,vx,vy,omega\n0.005,0.005,0.005,1.0,0.2,0.0\n0.025,0.009,0.007,-0.5,0.0,3.0\n");
  std::vector<std::string> sets = {"specimen.file=\"" + csv.string() + "\"", "specimen.boundaries=\"none\"",
                                   "time.dt=1e-6", "loading.cycles=20000", "output.record_every=100",
                                   "output.every=1000"};
  sets.insert(sets.end(), law.begin(), law.end());
  const Scene sc = load_scene("", sets);
  RunOptions opt;
  opt.out = dir / name;
  opt.progress = 0;
  opt.scene_text = to_toml(sc);
  opt.resume = resume;
  opt.after_cycle = [&](System&, std::int64_t c) {
    if (c == stop_at) request_interrupt(SIGINT);
  };
  if (stop_at >= 0) {
    EXPECT_THROW(run_scene(sc, opt), Interrupted);
    request_interrupt(0);
    return {opt.out, {}, {}};
  }
  EXPECT_EQ(run_scene(sc, opt), 0);
  return {opt.out, rows(opt.out / "history.csv"), read_flat_json(opt.out / "summary.json")};
}

}  // namespace

// What an open scene records: every snapshot, indexed by time; no biaxial measure anywhere; the
// kinetic energy of the initial velocities (1/2 m v^2 + 1/2 I omega^2, m = rho pi r^2, I = m r^2/2);
// linear and angular momentum conserved to round-off through a collision, with friction and
// damping too (the contact forces and moments are equal and opposite about one contact point);
// without friction and damping the kinetic energy comes back as it was (the leapfrog's error over
// the collision: below 1e-4) and B keeps its spin exactly.
TEST(OpenScene, TwoDiscsCollideConservingMomentumWithEverySnapshotInTime) {
  const fs::path dir = fresh_dir("open");
  const double rho = 2600.0, pi = 3.14159265358979323846;
  const double ma = rho * pi * 0.005 * 0.005, mb = rho * pi * 0.007 * 0.007, ib = 0.5 * mb * 0.007 * 0.007;
  const double ke0 = 0.5 * ma * (1.0 + 0.04) + 0.5 * mb * 0.25 + 0.5 * ib * 9.0;
  const double px0 = ma * 1.0 - mb * 0.5, py0 = ma * 0.2;
  const double p_scale = ma * 1.0 + mb * 0.5;  // the momenta's size, for round-off
  const OpenRun smooth = collide(dir, "smooth", {"contact.mu=0", "contact.damping_ratio=0", "contact.eta_r=0",
                                                  "contact.alpha=0"});
  const OpenRun rough = collide(dir, "rough", {"contact.mu=0.5", "contact.damping_ratio=0.3", "contact.alpha=1"});
  for (const OpenRun* r : {&smooth, &rough}) {
    SCOPED_TRACE(r->out.filename().string());
    const Table& h = r->h;
    ASSERT_EQ(h.size(), 201u);  // rows every 100 cycles, 0 to 20000
    EXPECT_THROW((void)h.col("stress_ratio"), std::runtime_error);
    EXPECT_THROW((void)h.col("eps11"), std::runtime_error);
    EXPECT_NEAR(h.at(0, "kinetic_energy"), ke0, 1e-14 * ke0);
    EXPECT_NEAR(h.at(0, "rotational_energy"), 0.5 * ib * 9.0, 1e-14 * ke0);
    EXPECT_NEAR(h.at(0, "momentum_x"), px0, 1e-15 * p_scale);
    EXPECT_NEAR(h.at(0, "momentum_y"), py0, 1e-15 * p_scale);
    double touching = 0;
    const double l0 = h.at(0, "angular_momentum");
    for (std::size_t k = 0; k < h.size(); ++k) {
      EXPECT_NEAR(h.at(k, "momentum_x"), px0, 1e-13 * p_scale) << k;
      EXPECT_NEAR(h.at(k, "momentum_y"), py0, 1e-13 * p_scale) << k;
      EXPECT_NEAR(h.at(k, "angular_momentum"), l0, 1e-13 * p_scale * 0.03) << k;  // lever arms below 3 cm
      EXPECT_NEAR(h.at(k, "time"), 1e-6 * h.at(k, "cycle"), 1e-18);
      touching += h.at(k, "contacts");
    }
    EXPECT_GE(touching, 1.0) << "the discs met";
    EXPECT_EQ(h.at(200, "contacts"), 0.0) << "and parted";
    EXPECT_EQ(h.at(200, "sliding_fraction"), 0.0);

    // every snapshot, at its own time
    const auto pvd = viz::PvdCollection::load(r->out / "particles.pvd");
    ASSERT_EQ(pvd.entries().size(), 21u);  // cycles 0, 1000, ..., 20000
    for (std::size_t k = 0; k < pvd.entries().size(); ++k) {
      EXPECT_NEAR(pvd.entries()[k].time, 1000e-6 * static_cast<double>(k), 1e-15) << k;
      EXPECT_EQ(pvd.entries()[k].file, format("particles_%04zu.vtu", k));
      EXPECT_TRUE(fs::exists(r->out / pvd.entries()[k].file));
    }
    EXPECT_EQ(viz::PvdCollection::load(r->out / "contacts.pvd").entries().size(), 21u);

    // summary.json and the log: the open scene's measures, no biaxial one
    const toml::table& s = r->summary;
    for (const char* key : {"peak_stress_ratio", "eps11_at_peak", "final_stress_ratio", "final_epsv",
                            "peak_boundary_ratio", "membrane_load_share_max", "initial_area_m2", "band"})
      EXPECT_FALSE(s.contains(key)) << key;
    EXPECT_EQ(s["cycles"].value_or(0), 20000);
    EXPECT_EQ(s["initial"]["kinetic_energy"].value_or(0.0), h.at(0, "kinetic_energy"));
    EXPECT_EQ(s["final"]["kinetic_energy"].value_or(0.0), h.at(200, "kinetic_energy"));
    EXPECT_EQ(s["final"]["momentum_x"].value_or(0.0), h.at(200, "momentum_x"));
    EXPECT_EQ(s["final"]["angular_momentum"].value_or(0.0), h.at(200, "angular_momentum"));
    EXPECT_EQ(s["final"]["contacts"].value_or(-1), 0);
    const std::string log = slurp(r->out / "log.txt");
    EXPECT_EQ(log.find("stress ratio"), std::string::npos) << log;
    EXPECT_NE(log.find("done: 20000 cycles"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(r->out / "stages")) << "no analysis frames: nothing to analyse";
    EXPECT_FALSE(fs::exists(r->out / "bands.csv"));
  }
  const double ke_smooth = smooth.h.at(200, "kinetic_energy"), ke_rough = rough.h.at(200, "kinetic_energy");
  std::cout << "[ open scene ] kinetic energy " << ke0 << " J/m -> " << ke_smooth << " (smooth), " << ke_rough
            << " (rough); momentum_x error " << smooth.h.at(200, "momentum_x") - px0 << ", "
            << rough.h.at(200, "momentum_x") - px0 << '\n';
  EXPECT_NEAR(ke_smooth, ke0, 1e-4 * ke0);  // measured 3e-5 (5.6e-3 at dt = 1e-5: the error goes as dt^2)
  EXPECT_EQ(smooth.h.at(200, "rotational_energy"), smooth.h.at(0, "rotational_energy"));  // no torque without friction
  EXPECT_LT(ke_rough, 0.99 * ke0);  // the dashpots and the slider took energy
  EXPECT_NE(rough.h.at(200, "rotational_energy"), rough.h.at(0, "rotational_energy"));  // friction spins them
  fs::remove_all(dir);
}

// An open scene stopped (SIGINT) after a cycle that is no multiple of anything and resumed ends
// with the files of one never stopped: history.csv, final.state, the .pvd series; summary.json's
// initial measures came through the checkpoint.
TEST(OpenScene, StoppedAndResumedItEndsBitIdentical) {
  const fs::path dir = fresh_dir("open_resume");
  const std::vector<std::string> law = {"contact.mu=0.5", "contact.damping_ratio=0.3", "contact.alpha=1"};
  const OpenRun whole = collide(dir, "whole", law);
  collide(dir, "stopped", law, 7777);
  EXPECT_TRUE(fs::exists(dir / "stopped" / "checkpoint.state"));
  const OpenRun resumed = collide(dir, "stopped", law, -1, true);
  for (const char* f : {"history.csv", "final.state", "particles.pvd", "contacts.pvd", "particles_0020.vtu"})
    EXPECT_TRUE(slurp(dir / "whole" / f) == slurp(dir / "stopped" / f)) << f << " differs";
  EXPECT_EQ(resumed.summary["initial"]["kinetic_energy"].value_or(0.0), whole.h.at(0, "kinetic_energy"));
  EXPECT_EQ(resumed.summary["resumed_after_cycle"].value_or(0), 7777);
  EXPECT_FALSE(fs::exists(dir / "stopped" / "checkpoint.state"));
  EXPECT_NE(slurp(dir / "stopped" / "log.txt").find("resume: from the checkpoint after cycle 7777 of 20000"),
            std::string::npos);
  fs::remove_all(dir);
}
