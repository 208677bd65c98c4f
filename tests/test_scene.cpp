// The scene file: parsing, type and range checks, --set overrides, the to_toml round trip, the
// scenes/ files, and a fuzz test (mutated scene texts give a Scene or a SceneError, nothing else).
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <limits>
#include <numbers>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <typeinfo>

#include "mdem/scene.hpp"

namespace mdem {
namespace {

// The SceneError parse_scene throws, or a test failure if it throws nothing or something else.
SceneError error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scene(text, "t.toml", overrides);
  } catch (const SceneError& e) {
    return e;
  }
  ADD_FAILURE() << "no SceneError for:\n" << text;
  return SceneError("", "");
}

std::string msg(const SceneError& e) { return e.what(); }

std::filesystem::path source_dir() {
  const char* dir = std::getenv("MDEM_SOURCE_DIR");
  // ctest sets MDEM_SOURCE_DIR; run by hand, the test finds the tree from its own source path.
  return dir ? std::filesystem::path(dir)
             : std::filesystem::path(__FILE__).parent_path().parent_path();
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------------------------

TEST(Scene, DefaultsAreTable1AndValid) {
  const Scene s;
  EXPECT_NO_THROW(validate(s));
  EXPECT_EQ(s.specimen.count, 15840);
  EXPECT_EQ(s.specimen.radii, (std::vector<double>{0.004, 0.005, 0.006}));
  EXPECT_EQ(s.time.dt, 1.0e-5);
  EXPECT_EQ(s.specimen.density, 2600.0);
  EXPECT_EQ(s.loading.confining_pressure, 1.32e5);
  EXPECT_EQ(s.contact.mu, 0.49);
  EXPECT_EQ(s.wall.mu, 0.36);
  EXPECT_EQ(s.contact.cohesion, 0.0);
  EXPECT_EQ(s.contact.kn, 1.0e8);
  EXPECT_EQ(s.contact.ks, 1.0e7);
  EXPECT_EQ(s.contact.damping_ratio, 0.05);
  EXPECT_EQ(s.contact.kr, 7.0e2);
  EXPECT_EQ(s.contact.eta_r, 1.0e-2);
  EXPECT_EQ(s.contact.moment_cohesion, 0.0);
  EXPECT_EQ(s.contact.alpha, 5.0);
  EXPECT_EQ(load_scene(""), s);
}

TEST(Scene, EmptyFileGivesTheDefaults) {
  EXPECT_EQ(parse_scene("", "e.toml"), Scene{});
  EXPECT_EQ(parse_scene("# only a comment\n\n   \n", "e.toml"), Scene{});
  EXPECT_EQ(parse_scene("[contact]\n[run]\n", "e.toml"), Scene{});
}

TEST(Scene, ValidFileSetsItsKeysAndKeepsTheOtherDefaults) {
  const std::string text = R"(
# a scene
[specimen]
count = 500
radii = [0.004, 0.005]
fractions = [2, 1.5]       # integers are accepted for floats
width = 0.2
height = 0.4
boundaries = "box"
[contact]
alpha = 1                  # an integer for a float
rolling_lever = "contact_width"
[time]
allow_unstable = true
critical_coordination = 6.0   # an integral float for an integer
[output]
stages = [0.0, 0.01, 0.02]
contacts = false
[run]
kernel = 'reference'
cache = "/tmp/cache"
)";
  const Scene s = parse_scene(text, "v.toml");
  Scene expected;
  expected.specimen.count = 500;
  expected.specimen.radii = {0.004, 0.005};
  expected.specimen.fractions = {2.0, 1.5};
  expected.specimen.width = 0.2;
  expected.specimen.height = 0.4;
  expected.specimen.boundaries = "box";
  expected.contact.alpha = 1.0;
  expected.contact.rolling_lever = "contact_width";
  expected.time.allow_unstable = true;
  expected.time.critical_coordination = 6;
  expected.output.stages = {0.0, 0.01, 0.02};
  expected.output.contacts = false;
  expected.run.kernel = "reference";
  expected.run.cache = "/tmp/cache";
  EXPECT_EQ(s, expected);
}

TEST(Scene, DottedKeysAndInlineTablesAreTheSameKeys) {
  Scene expected;
  expected.contact.alpha = 1.0;
  expected.wall.mu = 0.2;
  EXPECT_EQ(parse_scene("contact.alpha = 1\nwall.mu = 0.2\n", "d.toml"), expected);
  EXPECT_EQ(parse_scene("contact = { alpha = 1 }\nwall = { mu = 0.2 }\n", "d.toml"), expected);
}

TEST(Scene, IntegerKeysTakeIntegralFloatsOnly) {
  EXPECT_EQ(parse_scene("[loading]\ncycles = 1e3\n", "i.toml").loading.cycles, 1000);
  EXPECT_EQ(parse_scene("[loading]\ncycles = 2000.0\n", "i.toml").loading.cycles, 2000);
  const SceneError e = error_of("[loading]\ncycles = 1000.5\n");
  EXPECT_EQ(e.key(), "loading.cycles");
  EXPECT_NE(msg(e).find("expected an integer"), std::string::npos) << msg(e);
  EXPECT_NE(msg(e).find("1000.5"), std::string::npos) << msg(e);
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(error_of("[specimen]\nseed = 1e30\n").key(), "specimen.seed");  // beyond int64
}

TEST(Scene, UnknownKeyNamesTheClosestKey) {
  const SceneError e = error_of("[contact]\nalpha = 1\nalpah = 2\n");
  EXPECT_EQ(e.key(), "contact.alpah");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 1);
  EXPECT_NE(msg(e).find("t.toml:3:1: unknown key contact.alpah"), std::string::npos) << msg(e);
  EXPECT_NE(msg(e).find("did you mean contact.alpha?"), std::string::npos) << msg(e);

  const SceneError k = error_of("[contact]\nkm = 1e8\n");
  EXPECT_NE(msg(k).find("did you mean contact.kn?"), std::string::npos) << msg(k);
  const SceneError d = error_of("[time]\nd_t = 1e-5\n");
  EXPECT_NE(msg(d).find("did you mean time.dt?"), std::string::npos) << msg(d);
}

TEST(Scene, KeyInTheWrongTableNamesTheRightTable) {
  const SceneError e = error_of("[time]\nskin = 0.001\n");
  EXPECT_EQ(e.key(), "time.skin");
  EXPECT_NE(msg(e).find("did you mean neighbour.skin?"), std::string::npos) << msg(e);
  const SceneError a = error_of("alpha = 1\n");
  EXPECT_EQ(a.key(), "alpha");
  EXPECT_NE(msg(a).find("did you mean contact.alpha or wall.alpha?"), std::string::npos) << msg(a);
}

TEST(Scene, UnknownTableNamesTheClosestTable) {
  const SceneError e = error_of("[contact]\nmu = 0.4\n\n[contacts]\nalpha = 1\n");
  EXPECT_EQ(e.key(), "contacts");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(msg(e).find("unknown table [contacts]"), std::string::npos) << msg(e);
  EXPECT_NE(msg(e).find("did you mean [contact]?"), std::string::npos) << msg(e);
  EXPECT_NE(msg(error_of("[neighbor]\nskin = 0.001\n")).find("did you mean [neighbour]?"),
            std::string::npos);
  // A sub-table of a known table is an unknown key.
  EXPECT_EQ(error_of("[contact.rolling]\nalpha = 1\n").key(), "contact.rolling");
  // A known key given as a table is a type error.
  const SceneError t = error_of("[contact.alpha]\nx = 1\n");
  EXPECT_EQ(t.key(), "contact.alpha");
  EXPECT_NE(msg(t).find("expected a number, got a table"), std::string::npos) << msg(t);
}

TEST(Scene, TableGivenAsAValueIsATypeError) {
  const SceneError e = error_of("contact = 5\n");
  EXPECT_EQ(e.key(), "contact");
  EXPECT_NE(msg(e).find("expected a table [contact], got an integer"), std::string::npos) << msg(e);
  EXPECT_EQ(error_of("[[contact]]\nalpha = 1\n").key(), "contact");
}

TEST(Scene, WrongTypeNamesTheKeyAndTheExpectedType) {
  struct Case {
    std::string text, key, expected, got;
  };
  const std::vector<Case> cases = {
      {"[contact]\nmu = \"0.4\"\n", "contact.mu", "expected a number", "got a string"},
      {"[contact]\nmu = true\n", "contact.mu", "expected a number", "got a boolean"},
      {"[contact]\nmu = [0.4]\n", "contact.mu", "expected a number", "got an array"},
      {"[specimen]\ncount = true\n", "specimen.count", "expected an integer", "got a boolean"},
      {"[specimen]\ncount = \"500\"\n", "specimen.count", "expected an integer", "got a string"},
      {"[time]\nallow_unstable = 1\n", "time.allow_unstable", "expected a boolean",
       "got an integer"},
      {"[neighbour]\nreorder = \"yes\"\n", "neighbour.reorder", "expected a boolean",
       "got a string"},
      {"[run]\nkernel = 1\n", "run.kernel", "expected a string", "got an integer"},
      {"[specimen]\nfile = 1979-05-27\n", "specimen.file", "expected a string", "got a date"},
      {"[specimen]\nradii = 0.004\n", "specimen.radii", "expected an array of numbers",
       "got a float"},
      {"[specimen]\nradii = [0.004, \"a\"]\n", "specimen.radii", "expected an array of numbers",
       "got a string at [1]"},
      {"[output]\nstages = [[0.0]]\n", "output.stages", "expected an array of numbers",
       "got an array at [0]"},
  };
  for (const Case& c : cases) {
    const SceneError e = error_of(c.text);
    EXPECT_EQ(e.key(), c.key) << c.text;
    EXPECT_EQ(e.line(), 2) << c.text;
    EXPECT_NE(msg(e).find("t.toml:2:"), std::string::npos) << msg(e);
    EXPECT_NE(msg(e).find(c.key + ": " + c.expected), std::string::npos) << msg(e);
    EXPECT_NE(msg(e).find(c.got), std::string::npos) << msg(e);
  }
}

TEST(Scene, NanAndInfAreRejected) {
  for (const std::string v : {"nan", "+nan", "-nan", "inf", "+inf", "-inf"}) {
    const SceneError e = error_of("[contact]\nmu = " + v + "\n");
    EXPECT_EQ(e.key(), "contact.mu");
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(msg(e).find("must be finite"), std::string::npos) << msg(e);
  }
  const SceneError r = error_of("[specimen]\nradii = [\n  0.004,\n  nan,\n]\n");
  EXPECT_EQ(r.key(), "specimen.radii");
  EXPECT_EQ(msg(r),
            "t.toml:4:3: specimen.radii[1]: must be finite, got nan");  // the element's line
  EXPECT_EQ(error_of("[output]\nstages = [0.0, inf]\n").key(), "output.stages");
  EXPECT_EQ(error_of("[loading]\ncycles = inf\n").key(), "loading.cycles");
  EXPECT_EQ(error_of("", {"time.dt=nan"}).key(), "time.dt");
  // validate() checks a Scene built in code as well.
  Scene s;
  s.contact.kn = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(s), SceneError);
  s = Scene{};
  s.tracers.half_width = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validate(s), SceneError);
  s = Scene{};
  s.specimen.fractions[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(s), SceneError);
}

TEST(Scene, SyntaxErrorsGiveLineAndColumn) {
  const SceneError e = error_of("[contact]\nmu = 0.4\nalpha = = 1\n");
  EXPECT_EQ(e.key(), "");
  EXPECT_EQ(e.line(), 3);
  EXPECT_GT(e.column(), 0);
  EXPECT_NE(msg(e).find("t.toml:3:"), std::string::npos) << msg(e);
  EXPECT_NE(msg(e).find("syntax error"), std::string::npos) << msg(e);

  const SceneError dup = error_of("[contact]\nmu = 0.4\nmu = 0.5\n");  // a key given twice
  EXPECT_EQ(dup.line(), 3);
  const SceneError table = error_of("[run]\nthreads = 2\n[run]\nkernel = \"fast\"\n");
  EXPECT_EQ(table.line(), 3);
  const SceneError open = error_of("[specimen]\nradii = [0.004, 0.005\n");
  EXPECT_GE(open.line(), 2);
  EXPECT_EQ(error_of("[time]\ndt = 1e400\n").line(), 2);  // out of double range
  EXPECT_EQ(error_of("[loading]\ncycles = 99999999999999999999\n").line(), 2);  // of int64
}

// Range checks: (key, bad value) pairs; each must fail naming the key, at the value's line,
// from the file and from --set.
TEST(Scene, OutOfRangeValuesNameTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"specimen.count", "0"},
      {"specimen.count", "-5"},
      {"specimen.count", "3000000000"},
      {"specimen.radii", "[0.004, -0.005, 0.006]"},
      {"specimen.radii", "[0.004, 0.0, 0.006]"},
      {"specimen.radii", "[]"},
      {"specimen.fractions", "[1.0, 1.0]"},
      {"specimen.fractions", "[1.0, -1.0, 1.0]"},
      {"specimen.fractions", "[0, 0, 0]"},
      {"specimen.density", "0"},
      {"specimen.width", "-0.85"},
      {"specimen.height", "0"},
      {"specimen.boundaries", "\"periodic\""},
      {"contact.kn", "0"},
      {"contact.ks", "-1e7"},
      {"contact.kr", "-1"},
      {"contact.damping_ratio", "1.0"},
      {"contact.damping_ratio", "-0.01"},
      {"contact.eta_r", "-0.01"},
      {"contact.mu", "-0.1"},
      {"contact.cohesion", "-1"},
      {"contact.alpha", "-1"},
      {"contact.moment_cohesion", "-1e-3"},
      {"contact.rolling_lever", "\"max_radius\""},
      {"wall.mu", "-0.36"},
      {"wall.alpha", "-1"},
      {"membrane.radius", "0"},
      {"membrane.density", "-2600"},
      {"membrane.k_link", "0"},
      {"membrane.damping_ratio", "1.5"},
      {"loading.confining_pressure", "0"},
      {"loading.cycles", "0"},
      {"loading.axial_strain", "0"},
      {"loading.axial_strain", "0.5"},
      {"loading.mode", "\"step_and_relax\""},
      {"loading.step_strain", "0"},
      {"loading.relax_tolerance", "0"},
      {"loading.relax_check", "0"},
      {"loading.relax_max_cycles", "0"},
      {"contact.rolling_length", "-1e-4"},
      {"analysis.band_length", "-1"},
      {"preparation.friction", "-0.1"},
      {"preparation.local_damping", "1"},
      {"preparation.initial_scale", "0"},
      {"preparation.initial_scale", "1.01"},
      {"preparation.growth_cycles", "-1"},
      {"preparation.max_cycles", "0"},
      {"preparation.max_cycles", "2000"},  // 5 checks every 500 cycles cannot fit
      {"preparation.check_every", "0"},
      {"preparation.stress_tolerance", "0"},
      {"preparation.unbalanced_tolerance", "-1e-3"},
      {"preparation.stable_checks", "0"},
      {"preparation.servo_gain", "0"},
      {"preparation.servo_gain", "1.5"},
      {"preparation.max_wall_speed", "0"},
      {"time.dt", "0"},
      {"time.dt", "-1e-5"},
      {"time.critical_coordination", "0"},
      {"neighbour.skin", "0"},
      {"tracers.spacing", "0"},
      {"tracers.half_width", "-0.001"},
      {"output.record_every", "0"},
      {"output.every", "-1"},
      {"output.stages", "[0.0, 0.022, 0.011]"},
      {"output.stages", "[0.0, 0.011, 0.011]"},
      {"output.stages", "[-0.01, 0.011]"},
      {"output.stages", "[0.0, 0.06]"},
      {"run.threads", "-1"},
      {"run.threads", "100000"},
      {"run.kernel", "\"gpu\""},
  };
  for (const auto& [key, value] : cases) {
    const auto dot = key.find('.');
    const std::string text =
        "[" + key.substr(0, dot) + "]\n" + key.substr(dot + 1) + " = " + value + "\n";
    const SceneError e = error_of(text);
    EXPECT_EQ(e.key(), key) << text << msg(e);
    EXPECT_EQ(e.line(), 2) << text << msg(e);
    EXPECT_EQ(msg(e).rfind("t.toml:2:", 0), 0u) << msg(e);
    EXPECT_NE(msg(e).find(key + ": "), std::string::npos) << msg(e);

    const SceneError o = error_of("", {key + "=" + value});
    EXPECT_EQ(o.key(), key) << msg(o);
    EXPECT_EQ(msg(o).rfind("--set " + key + "=" + value + ": ", 0), 0u) << msg(o);
  }
}

TEST(Scene, InconsistentLoadingStepsAndLeversNameTheKey) {
  // step_relax takes its snapshots and its end at the ends of steps: the step must divide them
  const SceneError a = error_of("", {"loading.mode=step_relax", "loading.step_strain=0.004"});
  EXPECT_EQ(a.key(), "loading.step_strain");
  EXPECT_NE(msg(a).find("must divide loading.axial_strain = 0.055"), std::string::npos) << msg(a);
  const SceneError b = error_of("", {"loading.mode=step_relax", "loading.step_strain=0.0022", "output.stages=[0, 0.0165, 0.055]"});
  EXPECT_EQ(b.key(), "loading.step_strain");
  EXPECT_NE(msg(b).find("0.0165 is 7.5 steps"), std::string::npos) << msg(b);
  EXPECT_NO_THROW(parse_scene("", "ok.toml", {"loading.mode=step_relax", "loading.step_strain=0.0011"}));
  EXPECT_NO_THROW(parse_scene("", "ok.toml", {"loading.step_strain=0.004"}));  // constant_rate: unused
  EXPECT_NO_THROW(parse_scene("", "ok.toml", {"loading.axial_strain=1e-4", "output.stages=[0]"}));
  EXPECT_EQ(error_of("", {"loading.mode=step_relax", "loading.step_strain=0.1"}).key(), "loading.step_strain");
  // the fixed lever needs its length
  const SceneError c = error_of("", {"contact.rolling_lever=fixed"});
  EXPECT_EQ(c.key(), "contact.rolling_length");
  EXPECT_NO_THROW(parse_scene("", "ok.toml", {"contact.rolling_lever=fixed", "contact.rolling_length=5e-4"}));
}

TEST(Scene, ValuesAtTheEdgesOfTheRangesAreAccepted) {
  const std::vector<std::string> ok = {
      "contact.kr=0",
      "contact.damping_ratio=0",
      "contact.eta_r=0",
      "contact.mu=0",
      "contact.alpha=0",
      "wall.mu=0",
      "membrane.damping_ratio=0.999",
      "preparation.initial_scale=1",
      "preparation.growth_cycles=0",
      "preparation.friction=0",
      "preparation.local_damping=0",
      "preparation.stable_checks=1",
      "preparation.servo_gain=1",
      "time.critical_coordination=1",
      "tracers.half_width=0",
      "output.every=0",
      "output.stages=[]",
      "run.threads=0",
      "specimen.boundaries=box",
      "specimen.boundaries=none",
      "run.kernel=reference",
      "contact.rolling_lever=min_radius",
      "contact.rolling_lever=contact_width",
      "specimen.fractions=[0, 1, 0]",
      "loading.axial_strain=0.499",
  };
  for (const std::string& o : ok) EXPECT_NO_THROW(parse_scene("", "ok.toml", {o})) << o;
  // The last stage may equal the final strain exactly.
  EXPECT_NO_THROW(
      parse_scene("", "ok.toml", {"loading.axial_strain=0.03", "output.stages=[0, 0.03]"}));
}

TEST(Scene, RadiiWithoutFractionsMeanEqualNumbers) {
  const Scene s = parse_scene("[specimen]\nradii = [0.004, 0.005]\n", "r.toml");
  EXPECT_EQ(s.specimen.fractions, (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(parse_scene("", "r.toml", {"specimen.radii=[0.005]"}).specimen.fractions,
            std::vector<double>{1.0});
  // Given together, they must agree.
  const SceneError e = error_of("[specimen]\nradii = [0.004, 0.005]\nfractions = [1, 2, 3]\n");
  EXPECT_EQ(e.key(), "specimen.fractions");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(msg(e).find("one entry per radius"), std::string::npos) << msg(e);
}

TEST(Scene, SolidFractionMustFitTheFrame) {
  const double mean_r2 = (0.004 * 0.004 + 0.005 * 0.005 + 0.006 * 0.006) / 3.0;
  const double expected = 15840 * std::numbers::pi * mean_r2 / (0.85 * 1.85);
  EXPECT_NEAR(solid_fraction(Scene{}), expected, 1e-12);
  EXPECT_NEAR(solid_fraction(Scene{}), 0.8122, 1e-4);

  // (the frame given: without it, it would scale with the count)
  const SceneError e = error_of("[specimen]\ncount = 17600\nwidth = 0.85\nheight = 1.85\n");  // phi = 0.9025
  EXPECT_EQ(e.key(), "specimen.count");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(msg(e).find("solid fraction of 0.9025"), std::string::npos) << msg(e);
  EXPECT_NE(msg(e).find("0.85 m x 1.85 m"), std::string::npos) << msg(e);
  EXPECT_NE(msg(e).find("< 0.9"), std::string::npos) << msg(e);
  EXPECT_NO_THROW(parse_scene("[specimen]\ncount = 17500\nwidth = 0.85\nheight = 1.85\n", "ok.toml"));  // 0.8974
  // A frame too small for the discs, unequal numbers counted by their fractions.
  EXPECT_EQ(error_of("", {"specimen.width=0.75"}).key(), "specimen.count");  // phi = 0.9206
  EXPECT_NO_THROW(parse_scene("", "ok.toml", {"specimen.width=0.78"}));      // phi = 0.885
  EXPECT_EQ(error_of("", {"specimen.fractions=[0, 0, 1]"}).key(), "specimen.count");
  EXPECT_NO_THROW(parse_scene("", "ok.toml", {"specimen.fractions=[1, 0, 0]"}));
  // A specimen read from a file brings its own discs: count and frame are not checked against it.
  EXPECT_NO_THROW(parse_scene("", "ok.toml", {"specimen.count=100000", "specimen.file=discs.csv"}));
  EXPECT_NO_THROW(
      parse_scene("", "ok.toml", {"specimen.file=discs.csv", "specimen.boundaries=none"}));
}

// specimen.count without the frame: the paper's frame scaled by sqrt(count / 15840) (equal numbers
// of the same radii: the discs' area is proportional to the count), so 800 discs have the paper's
// aspect ratio 1.85/0.85 and its solid fraction 0.8122; a frame given (either side), or a particle
// file, is kept; 15840 discs get the paper's frame exactly (the default scene is unchanged).
TEST(Scene, TheFrameScalesWithTheCountWhenNotGiven) {
  const Scene s = parse_scene("", "t", {"specimen.count=800"});
  EXPECT_NEAR(s.specimen.width, 0.85 * std::sqrt(800.0 / 15840.0), 1e-15);
  EXPECT_NEAR(s.specimen.height, 1.85 * std::sqrt(800.0 / 15840.0), 1e-15);
  EXPECT_NEAR(s.specimen.height / s.specimen.width, 1.85 / 0.85, 1e-14);
  const double mean_r2 = (0.004 * 0.004 + 0.005 * 0.005 + 0.006 * 0.006) / 3.0;
  EXPECT_NEAR(solid_fraction(s), 15840 * std::numbers::pi * mean_r2 / (0.85 * 1.85), 1e-12);
  // the same from a file, and with other radii: the area, not the count, scales the frame
  EXPECT_EQ(parse_scene("[specimen]\ncount = 800\n", "t.toml").specimen, s.specimen);
  const Scene big = parse_scene("", "t", {"specimen.count=800", "specimen.radii=[0.008, 0.010, 0.012]"});
  EXPECT_NEAR(big.specimen.width, 2.0 * s.specimen.width, 1e-15);
  EXPECT_NEAR(solid_fraction(big), solid_fraction(Scene{}), 1e-12);
  // 63360 discs, refused in the paper's frame (solid fraction 3.25), fit their own
  EXPECT_NEAR(parse_scene("", "t", {"specimen.count=63360"}).specimen.width, 1.7, 1e-14);
  // the paper's count: the paper's frame, bit for bit
  EXPECT_EQ(parse_scene("", "t", {"specimen.count=15840"}), Scene{});
  // a frame given is kept, one side is enough
  EXPECT_EQ(parse_scene("", "t", {"specimen.count=800", "specimen.width=0.3"}).specimen.height, 1.85);
  EXPECT_EQ(parse_scene("[specimen]\nheight = 0.5\n", "t.toml", {"specimen.count=800"}).specimen.width, 0.85);
  // a particle file brings its own discs: nothing to scale
  EXPECT_EQ(parse_scene("", "t", {"specimen.count=800", "specimen.file=d.csv"}).specimen.width, 0.85);
  // the effective scene holds the scaled frame, so that it reads back the same (scene.toml, --resume)
  EXPECT_EQ(parse_scene(to_toml(s), "scene.toml"), s);
}

TEST(Scene, OverridesApplyAfterTheFileInOrder) {
  const std::string text = "[contact]\nalpha = 1\nmu = 0.3\n";
  const Scene s =
      parse_scene(text, "o.toml",
                  {"contact.alpha=0", "specimen.radii=[0.004,0.005]", "specimen.fractions = [1, 1]",
                   "run.kernel=\"reference\"", "specimen.boundaries=box", "run.cache='/tmp/a b'",
                   " time.dt = 2e-6 ", "loading.cycles=1000", "loading.cycles=2000",
                   "time.allow_unstable=true", "specimen.file=data/ref assembly.csv"});
  EXPECT_EQ(s.contact.alpha, 0.0);
  EXPECT_EQ(s.contact.mu, 0.3);
  EXPECT_EQ(s.specimen.radii, (std::vector<double>{0.004, 0.005}));
  EXPECT_EQ(s.specimen.fractions, (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(s.run.kernel, "reference");
  EXPECT_EQ(s.specimen.boundaries, "box");
  EXPECT_EQ(s.run.cache, "/tmp/a b");
  EXPECT_EQ(s.time.dt, 2e-6);
  EXPECT_EQ(s.loading.cycles, 2000);
  EXPECT_TRUE(s.time.allow_unstable);
  EXPECT_EQ(s.specimen.file, "data/ref assembly.csv");
  // An override fixes a bad value of the file: the checks run after all the overrides.
  EXPECT_EQ(parse_scene("[contact]\nkn = -1\n", "o.toml", {"contact.kn=2e8"}).contact.kn, 2e8);
  EXPECT_EQ(load_scene("", {"contact.alpha=1"}).contact.alpha, 1.0);
}

TEST(Scene, OverrideErrorsSayTheyCameFromSet) {
  const SceneError unknown = error_of("", {"contact.alpah=1"});
  EXPECT_EQ(unknown.key(), "contact.alpah");
  EXPECT_EQ(msg(unknown),
            "--set contact.alpah=1: unknown key contact.alpah (did you mean contact.alpha?)");

  const SceneError no_eq = error_of("", {"contact.alpha"});
  EXPECT_NE(msg(no_eq).find("--set contact.alpha: expected key=value"), std::string::npos)
      << msg(no_eq);

  const SceneError table = error_of("", {"contact=1"});
  EXPECT_EQ(table.key(), "contact");
  EXPECT_NE(msg(table).find("--set contact=1: contact is a table"), std::string::npos)
      << msg(table);

  const SceneError type = error_of("", {"specimen.count=many"});
  EXPECT_EQ(type.key(), "specimen.count");
  EXPECT_NE(msg(type).find("--set specimen.count=many:"), std::string::npos) << msg(type);

  const SceneError str = error_of("", {"contact.mu=\"0.4\""});
  EXPECT_NE(msg(str).find("--set contact.mu=\"0.4\": contact.mu: expected a number, got a string"),
            std::string::npos)
      << msg(str);

  const SceneError range = error_of("[contact]\nkn = 1e8\n", {"contact.kn=-1"});
  EXPECT_EQ(range.key(), "contact.kn");
  EXPECT_EQ(range.line(), 0);
  EXPECT_EQ(msg(range), "--set contact.kn=-1: contact.kn: must be > 0, got -1");

  // Exactly one value: no extra keys smuggled in after it.
  EXPECT_EQ(error_of("", {"contact.alpha=1\nmu = 2"}).key(), "contact.alpha");
  EXPECT_EQ(error_of("", {"contact.alpha="}).key(), "contact.alpha");
  EXPECT_EQ(error_of("", {"run.kernel=\"fast"}).key(), "run.kernel");
  EXPECT_EQ(error_of("", {"=1"}).key(), "");
  EXPECT_EQ(error_of("", {"loading.cycles=2.5"}).key(), "loading.cycles");
  EXPECT_EQ(error_of("", {"run.kernel=\xff"}).key(), "run.kernel");  // not UTF-8
}

TEST(Scene, RangeErrorsFromTheFileGiveTheValuesPosition) {
  const SceneError e = error_of("[contact]\nmu = 0.4\n  kn =   -3\n");
  EXPECT_EQ(e.key(), "contact.kn");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.column(), 10);
  EXPECT_EQ(msg(e), "t.toml:3:10: contact.kn: must be > 0, got -3");
}

TEST(Scene, SceneKeysAreUniqueAndDotted) {
  const std::vector<std::string> keys = scene_keys();
  EXPECT_EQ(keys.size(), 71u);  // the fields of scene.hpp
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()).size(), keys.size());
  for (const std::string& k : keys) {
    EXPECT_EQ(std::count(k.begin(), k.end(), '.'), 1) << k;
  }
  for (const char* k : {"contact.alpha", "time.dt", "specimen.count", "specimen.seed",
                        "loading.cycles", "membrane.damping_ratio", "run.cache", "output.stages"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
}

// mdem check prints to_toml: every key of the parameter table with its default, its unit and its
// range. The defaults here are the table's own text (ParameterInfo::literal, the C++ literal of
// mdem/scene_table.hpp read as TOML), not a Scene's values.
TEST(Scene, CheckOutputHasEveryKeyOfTheTableWithItsDefaultUnitAndRange) {
  const std::string text = to_toml(Scene{});
  const toml::table printed = toml::parse(text);
  std::map<std::string, std::string> comment;  // key -> its line's comment
  std::istringstream lines(text);
  std::string section;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto hash = line.find(" # ");
    ASSERT_NE(hash, std::string::npos) << line;
    comment[section + "." + line.substr(0, line.find(' '))] = line.substr(hash + 3);
  }
  const std::vector<ParameterInfo> params = scene_parameters();
  EXPECT_EQ(params.size(), comment.size());
  EXPECT_EQ(params.size(), scene_keys().size());
  const std::regex list(R"(\(std::vector<double>\{(.*)\}\))");
  auto shown = [](const toml::node& n) {
    std::ostringstream o;
    n.visit([&](const auto& v) { o << v; });
    return o.str();
  };
  for (const ParameterInfo& p : params) {
    SCOPED_TRACE(p.key);
    std::string literal = p.literal;
    std::smatch m;
    if (std::regex_match(literal, m, list)) literal = "[" + m[1].str() + "]";
    const toml::table want = toml::parse("v = " + literal);
    const toml::node* got = printed.at_path(p.key).node();
    ASSERT_NE(got, nullptr);
    EXPECT_EQ(got->type(), want.get("v")->type()) << literal;
    EXPECT_EQ(shown(*got), shown(*want.get("v"))) << literal;
    ASSERT_TRUE(comment.contains(p.key));
    const std::string& c = comment[p.key];
    if (!p.unit.empty()) {
      EXPECT_EQ(c.rfind(p.unit + ", ", 0), 0u) << c;
    }
    EXPECT_NE(c.find(p.doc), std::string::npos) << c;
    if (!p.range.empty()) {
      EXPECT_TRUE(c.ends_with("; " + p.range)) << c;
    }
    EXPECT_NE(p.doc, "");
  }
  // a few by hand: the Table 1 values and their units
  const auto by_key = [&](const std::string& k) {
    for (const ParameterInfo& p : params)
      if (p.key == k) return p;
    ADD_FAILURE() << k;
    return ParameterInfo{};
  };
  EXPECT_EQ(by_key("contact.kn").literal, "1.0e8");
  EXPECT_EQ(by_key("contact.kn").unit, "N/m");
  EXPECT_EQ(by_key("contact.kn").range, "> 0");
  EXPECT_EQ(by_key("contact.damping_ratio").range, "[0, 1)");
  EXPECT_EQ(by_key("loading.confining_pressure").literal, "1.32e5");
  EXPECT_EQ(by_key("loading.confining_pressure").unit, "Pa");
  EXPECT_EQ(by_key("run.kernel").range, "\"fast\" | \"reference\"");
  EXPECT_EQ(by_key("specimen.count").range, "[1, 2147483648)");
}

// The README's table of the choices the paper leaves open quotes six defaults: they are the table's.
TEST(Scene, ReadmeQuotesTheTableDefaults) {
  const std::string readme = read(source_dir() / "README.md");
  const std::regex row(R"(\| `([a-z_]+\.[a-z_]+)` \| ([^|]+) \|)");
  int rows = 0;
  for (auto it = std::sregex_iterator(readme.begin(), readme.end(), row); it != std::sregex_iterator(); ++it) {
    const std::string key = (*it)[1];
    std::string quoted = (*it)[2];
    quoted.erase(std::remove(quoted.begin(), quoted.end(), '`'), quoted.end());
    quoted = quoted.substr(0, quoted.find(' '));  // "1e7 N/m" -> "1e7"
    for (const ParameterInfo& p : scene_parameters()) {
      if (p.key != key) continue;
      ++rows;
      if (p.value.front() == '"')
        EXPECT_EQ("\"" + quoted + "\"", p.value) << key;
      else
        EXPECT_EQ(std::stod(quoted), std::stod(p.value)) << key;
    }
  }
  EXPECT_GE(rows, 6);
}

// docs/scene.md is `mdem params`'s output: it cannot drift from the table.
TEST(Scene, DocsSceneMdIsTheTable) {
  EXPECT_EQ(read(source_dir() / "docs" / "scene.md"), scene_parameters_markdown())
      << "regenerate it: build/app/mdem params > docs/scene.md";
  const std::string md = scene_parameters_markdown();
  for (const std::string& k : scene_keys()) EXPECT_NE(md.find("| `" + k + "` |"), std::string::npos) << k;
}

TEST(Scene, ToTomlWritesEveryKeyWithAComment) {
  const std::string text = to_toml(Scene{});
  const toml::table t = toml::parse(text);
  for (const std::string& k : scene_keys()) EXPECT_TRUE(t.at_path(k)) << k;
  std::istringstream lines(text);
  std::string line;
  int key_lines = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#' || line[0] == '[') continue;
    ++key_lines;
    EXPECT_NE(line.find(" # "), std::string::npos) << line;
  }
  EXPECT_EQ(key_lines, static_cast<int>(scene_keys().size()));
}

TEST(Scene, ToTomlRoundTripsExactly) {
  EXPECT_EQ(parse_scene(to_toml(Scene{}), "rt.toml"), Scene{});

  Scene s;
  s.specimen.count = 1234;
  s.specimen.radii = {0.1 + 0.2, 1.0 / 3.0, 5e-3};
  s.specimen.fractions = {1.0, 2.0, 1e-300};
  s.specimen.seed = -9223372036854775807 - 1;
  s.specimen.width = 12.345678901234567;
  s.specimen.height = 98.76543210987654;
  s.specimen.file = "dir with space/\"quoted\" \\ back\tslash\nnewline \u00e9 \x01.csv";
  s.specimen.boundaries = "none";
  s.contact.kn = 1.7976931348623157e308;
  s.contact.ks = 4.9406564584124654e-324;  // the smallest denormal
  s.contact.kr = 0.0;
  s.contact.mu = 2.2250738585072014e-308;
  s.contact.cohesion = 123456789012345678.0;
  s.contact.alpha = 0.1;
  s.contact.rolling_lever = "contact_width";
  s.time.allow_unstable = true;
  s.neighbour.reorder = false;
  s.output.stages = {};
  s.output.contacts = false;
  s.run.cache = "";
  s.run.threads = 3;
  EXPECT_NO_THROW(validate(s));
  const Scene back = parse_scene(to_toml(s), "rt.toml");
  EXPECT_EQ(back, s);
  EXPECT_EQ(to_toml(back), to_toml(s));

  // Random doubles in every float key survive the trip bit for bit.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(1e-3, 1.0);
  for (int i = 0; i < 50; ++i) {
    Scene r;
    r.contact.kn = u(rng) * 1e9;
    r.contact.mu = u(rng);
    r.contact.damping_ratio = u(rng) * 0.999;
    r.time.dt = u(rng) * 1e-5;
    r.membrane.k_link = std::ldexp(u(rng), 40);
    r.specimen.radii = {u(rng) * 0.002 + 0.001, u(rng) * 0.002 + 0.003};
    r.specimen.fractions = {u(rng), u(rng)};
    r.output.stages = {0.0, u(rng) * 0.05};
    ASSERT_NO_THROW(validate(r));
    EXPECT_EQ(parse_scene(to_toml(r), "rt.toml"), r);
  }
}

TEST(Scene, LoadSceneReadsAFile) {
  const auto path = std::filesystem::temp_directory_path() / "mdem_test_scene_load.toml";
  {
    std::ofstream out(path);
    out << "[contact]\nalpha = 0\n";
  }
  EXPECT_EQ(load_scene(path).contact.alpha, 0.0);
  EXPECT_EQ(load_scene(path, {"contact.alpha=1"}).contact.alpha, 1.0);
  {
    std::ofstream out(path);
    out << "[contact]\nalpha = -1\n";
  }
  try {
    load_scene(path);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(msg(e), path.string() + ":2:9: contact.alpha: must be >= 0, got -1");
  }
  std::filesystem::remove(path);
  EXPECT_THROW(load_scene(path), SceneError);
  EXPECT_THROW(load_scene(std::filesystem::temp_directory_path()), SceneError);  // a directory
}

// ---------------------------------------------------------------------------------------------
// scenes/

std::vector<std::filesystem::path> scene_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(source_dir() / "scenes"))
    if (e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Scene, EveryFileInScenesParsesAndNamesEveryKeyWithAComment) {
  const auto files = scene_files();
  EXPECT_GE(files.size(), 4u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    Scene s;
    ASSERT_NO_THROW(s = load_scene(f));
    EXPECT_NO_THROW(validate(s));
    EXPECT_EQ(parse_scene(to_toml(s), "rt.toml"), s);
    const std::string text = read(f);
    EXPECT_EQ(text.rfind("# ", 0), 0u) << "a header comment";
    const toml::table t = toml::parse(text);
    for (const std::string& k : scene_keys()) EXPECT_TRUE(t.at_path(k)) << k << " is not given";
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
      if (!line.empty() && line[0] != '#' && line[0] != '[') {
        EXPECT_NE(line.find('#'), std::string::npos) << "no unit comment: " << line;
      }
    }
  }
}

TEST(Scene, PaperScenesAreTable1AndDifferOnlyInAlpha) {
  for (const double alpha : {0.0, 1.0, 5.0}) {
    const auto f =
        source_dir() / "scenes" / ("biaxial_alpha" + std::to_string(int(alpha)) + ".toml");
    Scene expected;  // the defaults are Table 1 with alpha = 5
    expected.contact.alpha = alpha;
    EXPECT_EQ(load_scene(f), expected) << f;
  }
}

TEST(Scene, SmallBiaxialKeepsTheSolidFraction) {
  const Scene s = load_scene(source_dir() / "scenes" / "small_biaxial.toml");
  EXPECT_EQ(s.specimen.count, 500);
  EXPECT_EQ(s.loading.cycles, 20000);
  EXPECT_EQ(s.specimen.boundaries, "biaxial");
  EXPECT_NEAR(solid_fraction(s) / solid_fraction(Scene{}), 1.0, 1e-3);
  EXPECT_NEAR(s.specimen.height / s.specimen.width, 1.85 / 0.85, 0.01);
  EXPECT_EQ(s.contact, Scene{}.contact);
}

// ---------------------------------------------------------------------------------------------
// Fuzz: random mutations of a valid scene text and random overrides give a valid Scene or a
// SceneError, never a crash or another exception.

std::string random_token(std::mt19937_64& rng) {
  static const std::vector<std::string> tokens = {"0",
                                                  "1",
                                                  "-1",
                                                  "0.5",
                                                  "1e400",
                                                  "-0.0",
                                                  "nan",
                                                  "inf",
                                                  "-inf",
                                                  "1e-320",
                                                  "\"\"",
                                                  "\"fast\"",
                                                  "\"reference\"",
                                                  "'box'",
                                                  "\"none\"",
                                                  "true",
                                                  "false",
                                                  "[]",
                                                  "[0.004]",
                                                  "[1, 2, 3]",
                                                  "[0.0, 0.011]",
                                                  "[\"a\"]",
                                                  "[[1]]",
                                                  "{}",
                                                  "{ a = 1 }",
                                                  "1979-05-27",
                                                  "07:32:00",
                                                  "1979-05-27T07:32:00Z",
                                                  "9223372036854775807",
                                                  "-9223372036854775808",
                                                  "99999999999999999999",
                                                  "0x1F",
                                                  "0o17",
                                                  "0b101",
                                                  "1_000",
                                                  "3.0",
                                                  "2.5e3",
                                                  "\"\\u00e9\"",
                                                  "\"unterminated",
                                                  "[1,",
                                                  "= =",
                                                  "",
                                                  "contact_width",
                                                  "#",
                                                  "\"\\x\"",
                                                  "1e",
                                                  ".5",
                                                  "+",
                                                  "'''multi\nline'''",
                                                  "\"\"\"a\nb\"\"\"",
                                                  "0.055",
                                                  "15840",
                                                  "17600",
                                                  "1e-5"};
  return tokens[std::uniform_int_distribution<std::size_t>(0, tokens.size() - 1)(rng)];
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

std::string mutate(std::string text, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  switch (pick(7)) {
    case 0:  // flip a bit
      if (!text.empty()) text[pick(text.size())] ^= static_cast<char>(1u << pick(8));
      break;
    case 1:  // a random byte
      if (!text.empty()) text[pick(text.size())] = static_cast<char>(pick(256));
      break;
    case 2:  // truncate
      text.resize(pick(text.size() + 1));
      break;
    case 3: {  // delete a line (a key or a table header)
      auto lines = split_lines(text);
      if (!lines.empty()) lines.erase(lines.begin() + static_cast<long>(pick(lines.size())));
      text = join_lines(lines);
      break;
    }
    case 4: {  // duplicate a line somewhere
      auto lines = split_lines(text);
      if (!lines.empty()) {
        const std::string l = lines[pick(lines.size())];
        lines.insert(lines.begin() + static_cast<long>(pick(lines.size() + 1)), l);
      }
      text = join_lines(lines);
      break;
    }
    case 5: {  // a random value for a key
      auto lines = split_lines(text);
      if (!lines.empty()) {
        std::string& l = lines[pick(lines.size())];
        const auto eq = l.find(" = ");
        if (eq != std::string::npos) {
          const auto hash = l.find(" #", eq);
          l = l.substr(0, eq + 3) + random_token(rng) +
              (hash == std::string::npos ? "" : l.substr(hash));
        }
      }
      text = join_lines(lines);
      break;
    }
    default: {  // insert a random token or a random key
      const auto keys = scene_keys();
      const std::string ins =
          pick(2) ? random_token(rng)
                  : "\n" + keys[pick(keys.size())] + " = " + random_token(rng) + "\n";
      text.insert(pick(text.size() + 1), ins);
      break;
    }
  }
  return text;
}

TEST(Scene, FuzzedScenesGiveASceneOrASceneError) {
  // Two valid bases: the generated dump of the defaults and a hand-written scene file.
  const std::string bases[2] = {to_toml(Scene{}),
                                read(source_dir() / "scenes" / "small_biaxial.toml")};
  ASSERT_NO_THROW(parse_scene(bases[1], "small_biaxial.toml"));
  std::mt19937_64 rng(20240531);
  const auto keys = scene_keys();
  int valid = 0, errors = 0;
  for (int it = 0; it < 2000; ++it) {
    std::string text = bases[it % 2];
    const int n = 1 + static_cast<int>(rng() % 4);
    for (int m = 0; m < n; ++m) text = mutate(text, rng);
    std::vector<std::string> overrides;
    if (rng() % 4 == 0) {
      std::string key = keys[rng() % keys.size()];
      if (rng() % 3 == 0) key = mutate(key, rng);
      overrides.push_back(key + (rng() % 8 ? "=" : "") + random_token(rng));
    }
    try {
      const Scene s = parse_scene(text, "fuzz.toml", overrides);
      validate(s);
      ASSERT_EQ(parse_scene(to_toml(s), "rt.toml"), s) << text;
      ++valid;
    } catch (const SceneError& e) {
      ASSERT_NE(std::string(e.what()), "") << text;
      ++errors;
    } catch (const std::exception& e) {
      FAIL() << "iteration " << it << ": " << typeid(e).name() << ": " << e.what() << "\n" << text;
    } catch (...) {
      FAIL() << "iteration " << it << ": a non-std exception\n" << text;
    }
  }
  EXPECT_EQ(valid + errors, 2000);
  EXPECT_GT(valid, 100);   // the mutations leave many scenes valid...
  EXPECT_GT(errors, 500);  // ...and break many
  std::cout << "fuzz: " << valid << " valid scenes, " << errors << " SceneErrors\n";
}

TEST(ScenePreset, FastSetsTheCompressionCyclesAndUnknownPresetsAreNamed) {
  const Scene fast = parse_scene("", "defaults", preset_overrides("fast"));
  EXPECT_EQ(fast.loading.cycles, 100000);
  Scene expected;
  expected.loading.cycles = 100000;
  EXPECT_EQ(fast, expected);  // nothing else changes
  EXPECT_TRUE(preset_overrides("paper").empty());
  try {
    preset_overrides("quick");
    FAIL() << "an unknown preset must throw";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("\"fast\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mdem
