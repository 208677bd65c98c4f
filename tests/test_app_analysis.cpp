// The analysis of a whole small run: the frames saved at every snapshot, the rewritten VTU files
// read back with every analysis array present and values that agree with each other and with
// bands.csv / band.json, and `mdem analyse` run again with other settings.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "analysis_run.hpp"
#include "app_support.hpp"
#include "biaxial_run.hpp"
#include "mdem/viz/csv.hpp"
#include "mdem/viz/vtu.hpp"
#include "mdem/scene.hpp"

namespace fs = std::filesystem;
using namespace mdem;

namespace {

using test::source_dir;

const viz::ArraySummary& array(const viz::VtuSummary& v, const std::string& name) {
  const viz::ArraySummary* a = viz::VtuSummary::find(v.point_data, name);
  if (!a) throw std::runtime_error("no point array " + name);
  return *a;
}
double field(const viz::VtuSummary& v, const std::string& name) {
  const viz::ArraySummary* a = viz::VtuSummary::find(v.field_data, name);
  if (!a) throw std::runtime_error("no field data " + name);
  return a->values.at(0);
}

class AnalysedRun : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("mdem_test_analysis_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    const Scene sc = load_scene(source_dir() / "scenes" / "small_biaxial.toml",
                                {"output.record_every=500", "output.every=7000",
                                 "run.cache=\"" + (dir_ / "cache").string() + "\""});
    RunOptions opt;
    opt.out = dir_ / "out";
    opt.progress = 0;
    opt.scene_text = to_toml(sc);
    ASSERT_EQ(run_scene(sc, opt), 0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path out() { return dir_ / "out"; }
  static fs::path vtu(int k) {
    char name[32];
    std::snprintf(name, sizeof name, "particles_%04d.vtu", k);
    return out() / name;
  }
  static inline fs::path dir_;
};

TEST_F(AnalysedRun, EverySnapshotHasItsFrameAndAllAnalysisArrays) {
  // 6 stages + extra snapshots at 7000 and 14000 cycles (20000 cycles in all)
  int snapshots = 0;
  while (fs::exists(out() / frame_file_name(snapshots))) ++snapshots;
  EXPECT_EQ(snapshots, 8);
  for (int k = 0; k < snapshots; ++k) {
    const viz::VtuSummary v = viz::read_vtu_summary(vtu(k));
    for (const char* name :
         {"id", "radius", "velocity", "rotation", "rotation_deg", "rotation_increment", "volumetric_strain_increment",
          "strain_increment", "shear_strain_increment", "volumetric_strain", "shear_strain", "cell_area",
          "disc_stress", "coordination", "band", "distance_from_band", "band_stress", "band_couple_stress", "tracer"}) {
      const viz::ArraySummary& a = array(v, name);
      EXPECT_EQ(a.tuples, v.points) << name << " in snapshot " << k;
    }
    EXPECT_EQ(array(v, "strain_increment").components, 9);
    EXPECT_EQ(array(v, "disc_stress").components, 9);
    for (const char* name : {"cycle", "eps11", "epsv", "stress_ratio", "stage", "d50", "strain_radius"})
      EXPECT_NO_THROW(field(v, name)) << name;
  }
}

TEST_F(AnalysedRun, IncrementsBandsAndStressesAgreeWithTheirDefinitions) {
  std::vector<viz::VtuSummary> v;
  for (int k = 0; k < 8; ++k) v.push_back(viz::read_vtu_summary(vtu(k)));
  const std::size_t n = v[0].points;
  // points in id order
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(array(v[0], "id").ints[i], static_cast<std::int64_t>(i));
  // the first stage is its own previous stage: zero increments, exactly
  const auto& ev0 = array(v[0], "volumetric_strain_increment").values;
  const auto& grp = array(v[0], "membrane").ints;
  for (std::size_t i = 0; i < n; ++i) {
    if (grp[i]) {
      EXPECT_TRUE(std::isnan(ev0[i]));
      continue;
    }
    EXPECT_EQ(ev0[i], 0.0);
    EXPECT_EQ(array(v[0], "rotation_increment").values[i], 0.0);
  }
  // each snapshot's increments start at the previous stage (field data stage >= 0)
  int prev = 0;
  for (int k = 1; k < 8; ++k) {
    EXPECT_DOUBLE_EQ(field(v[k], "previous_stage_eps11"), field(v[prev], "eps11"));
    const auto& r = array(v[k], "rotation").values;
    const auto& r0 = array(v[prev], "rotation").values;
    const auto& dr = array(v[k], "rotation_increment").values;
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(dr[i], r[i] - r0[i]);
    if (field(v[k], "stage") >= 0) prev = k;
  }
  // band membership from the signed distance at the final stage (fixed for all snapshots)
  std::ifstream bj(out() / "band.json");
  std::stringstream ss;
  ss << bj.rdbuf();
  const std::string json = ss.str();
  auto number = [&](const std::string& key) {
    const auto at = json.find("\"" + key + "\": ");
    EXPECT_NE(at, std::string::npos) << key;
    return std::stod(json.substr(at + key.size() + 4));
  };
  const double d50 = number("d50_m"), width = number("band_width_m") / d50;
  EXPECT_GT(number("thickness_d50"), 1.0);
  EXPECT_GT(number("inclination_deg"), 15.0);
  const auto& band = array(v[7], "band").ints;
  const auto& dist = array(v[7], "distance_from_band").values;
  std::vector<std::size_t> count(9, 0);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(array(v[3], "band").ints[i], band[i]);
    ++count[static_cast<std::size_t>(band[i])];
    if (band[i] > 0) {
      EXPECT_GE(dist[i], (band[i] - 5) * width - 1e-9);
      EXPECT_LT(dist[i], (band[i] - 4) * width + 1e-9);
    }
  }
  // bands.csv: 8 rows per snapshot; each band's stress is the sum of its discs' stress x cell area
  // over the sum of their cell areas (recomputed here from the VTU arrays)
  const viz::CsvTable t = viz::read_csv(out() / "bands.csv");
  ASSERT_EQ(t.rows.size(), 8u * 8u);
  auto col = [&](const std::string& name) {
    for (std::size_t c = 0; c < t.header.size(); ++c)
      if (t.header[c] == name) return c;
    throw std::runtime_error("no column " + name);
  };
  for (std::size_t row = 0; row < t.rows.size(); ++row) {
    const auto k = static_cast<std::size_t>(t.integer(row, col("snapshot")));
    const std::int64_t b = t.integer(row, col("band"));
    EXPECT_EQ(static_cast<std::size_t>(t.integer(row, col("discs"))), count[static_cast<std::size_t>(b)]);
    const auto& s = array(v[k], "disc_stress").values;
    const auto& a = array(v[k], "cell_area").values;
    double syy = 0, sxy = 0, vol = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (band[i] != b) continue;
      syy += s[9 * i + 4] * a[i];
      sxy += s[9 * i + 1] * a[i];
      vol += a[i];
    }
    EXPECT_NEAR(t.number(row, col("volume")), vol, 1e-12 * vol);
    EXPECT_NEAR(t.number(row, col("syy")), syy / vol, 1e-9 * std::abs(syy / vol));
    EXPECT_NEAR(t.number(row, col("sxy")), sxy / vol, 1e-9 * std::abs(syy / vol));
    // alpha = 5 in this scene: the band carries a couple stress, normalised as in the paper
    const double m13 = t.number(row, col("m13b")), tr = t.number(row, col("s11b")) + t.number(row, col("s22b"));
    EXPECT_NEAR(t.number(row, col("m13_norm")), m13 / (tr * d50), 1e-12);
  }
  // all inner discs' stress over all cells: the global vertical stress within a few per cent
  // (the global one divides by the membrane-bounded area, the cells end at the chain discs' cells)
  const auto& s = array(v[5], "disc_stress").values;
  const auto& a = array(v[5], "cell_area").values;
  double syy = 0, area = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!grp[i]) syy += s[9 * i + 4] * a[i], area += a[i];
  EXPECT_NEAR(syy / area / field(v[5], "sigma11"), 1.0, 0.05);
}

TEST_F(AnalysedRun, AnalyseAgainWithOtherSettingsAndRefuseAFolderWithoutFrames) {
  Scene::Analysis opt;
  opt.band_width = 3.0;
  opt.bands = 6;
  const AnalysisResult r = analyse_run(out(), opt, [](const std::string&) {});
  EXPECT_NEAR(r.band_width / r.d50, 3.0, 1e-12);
  EXPECT_EQ(r.band_discs.size(), 6u);
  EXPECT_EQ(viz::read_csv(out() / "bands.csv").rows.size(), 8u * 6u);
  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  try {
    analyse_run(empty, opt, [](const std::string&) {});
    FAIL() << "no frames: must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("stages"), std::string::npos) << e.what();
  }
  // a corrupt frame is refused, naming the file
  fs::create_directories(empty / "stages");
  fs::copy_file(out() / frame_file_name(0), empty / frame_file_name(0));
  fs::copy_file(out() / frame_file_name(1), empty / frame_file_name(1));
  {
    std::fstream f(empty / frame_file_name(1), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x5a');
  }
  try {
    analyse_run(empty, opt, [](const std::string&) {});
    FAIL() << "corrupt frame: must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_0001.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
}

}  // namespace
