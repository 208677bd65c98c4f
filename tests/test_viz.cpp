// The output writers (viz/): fields, VTU files read back through VTK, the .pvd series, atomic
// writes and their failures, CSV tables. Expectations are the values written: binary VTU and the
// shortest round-trip CSV format must give every double back bit for bit.
#include <gtest/gtest.h>

#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "mdem/viz/atomic_file.hpp"
#include "mdem/viz/csv.hpp"
#include "mdem/viz/fields.hpp"
#include "mdem/viz/particles_vtu.hpp"
#include "mdem/viz/pvd.hpp"
#include "mdem/viz/vtu.hpp"

namespace fs = std::filesystem;
using namespace mdem::viz;

namespace {

// A fresh folder per test, removed afterwards.
class VizDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("mdem_test_viz_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  [[nodiscard]] std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;
};
class VizVtu : public VizDir {};
class VizAtomic : public VizDir {};
class VizPvd : public VizDir {};
class VizCsv : public VizDir {};
class VizParticles : public VizDir {};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Doubles that a decimal or float32 path would not give back exactly.
const std::vector<double> tricky = {0.1, 1.0 / 3.0, -0.0, 5e-324, 1.7976931348623157e308, -2.5e-17, 123456.789};

void expect_values(const ArraySummary* a, const std::vector<double>& want, int comps) {
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->components, comps) << a->name;
  EXPECT_EQ(a->tuples, want.size() / comps) << a->name;
  ASSERT_EQ(a->values.size(), want.size()) << a->name;
  for (std::size_t k = 0; k < want.size(); ++k)
    EXPECT_TRUE(same_bits(a->values[k], want[k])) << a->name << "[" << k << "] = " << a->values[k] << ", want " << want[k];
}

void expect_ints(const ArraySummary* a, const std::vector<std::int64_t>& want) {
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(a->integer) << a->name;
  EXPECT_EQ(a->components, 1) << a->name;
  EXPECT_EQ(a->ints, want) << a->name;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

// ---- fields ---------------------------------------------------------------------------------

TEST(VizFields, Vector2AndTensor2Layout) {
  FieldSet s(2);
  const std::vector<double> x = {1, 2}, y = {3, 4};
  s.add_vector2("v", x, y, "m/s");
  EXPECT_EQ(s.find("v")->values, (std::vector<double>{1, 3, 0, 2, 4, 0}));
  const std::vector<double> xx = {1, 5}, xy = {2, 6}, yx = {3, 7}, yy = {4, 8};
  s.add_tensor2("t", xx, xy, yx, yy, "Pa");
  EXPECT_EQ(s.find("t")->values, (std::vector<double>{1, 2, 0, 3, 4, 0, 0, 0, 0, 5, 6, 0, 7, 8, 0, 0, 0, 0}));
  EXPECT_EQ(s.find("t")->components, 9);
  EXPECT_EQ(s.find("t")->tuples(), 2u);
}

TEST(VizFields, ChecksNameTheField) {
  FieldSet s(3);
  const std::vector<double> two = {1, 2}, three = {1, 2, 3};
  EXPECT_NE(error_of([&] { s.add_scalar("short_one", two, "m"); }).find("short_one"), std::string::npos);
  EXPECT_NE(error_of([&] { s.add_vector2("uneven", three, two, "m"); }).find("uneven"), std::string::npos);
  EXPECT_NE(error_of([&] { s.add_tensor2("bad_tensor", three, three, two, three, "Pa"); }).find("bad_tensor"),
            std::string::npos);
  s.add_scalar("ok", three, "m");
  EXPECT_NE(error_of([&] { s.add_scalar("ok", three, "m"); }).find("'ok'"), std::string::npos);  // duplicate
  EXPECT_THROW(s.add_scalar("has space", three, "m"), std::invalid_argument);
  EXPECT_THROW(s.add_scalar("1st", three, "m"), std::invalid_argument);
  EXPECT_THROW(s.add_scalar("multi_line_doc", three, "a\nb"), std::invalid_argument);
  const std::vector<std::int32_t> big = {0, 256, 1};
  EXPECT_NE(error_of([&] { s.add_int("flag", std::span<const std::int32_t>(big), "-", IntWidth::u8); }).find("flag"),
            std::string::npos);
  const std::vector<std::int64_t> huge = {0, std::int64_t{1} << 40, 1};
  EXPECT_THROW(s.add_int("idx", std::span<const std::int64_t>(huge), "-", IntWidth::i32), std::invalid_argument);
  EXPECT_EQ(s.size(), 1u);  // failed adds leave the set unchanged

  FieldSet free;  // field data: any length
  free.add_scalar("time", 1.5, "s");
  free.add_scalar("series", three, "-");
  EXPECT_NE(error_of([&] { free.check_tuples(1, "point data of x.vtu"); }).find("series"), std::string::npos);
}

TEST(VizFields, MarkdownDoc) {
  FieldSet s;
  s.add_scalar("sigma_yy", 1.0, "Pa, compression positive | = paper's sigma_11");
  s.add_int("cycle", std::int64_t{3}, "-", IntWidth::i64);
  const std::string md = fields_doc_markdown(s);
  EXPECT_NE(md.find("| `sigma_yy` | Float64 | 1 | Pa, compression positive \\| = paper's sigma_11 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `cycle` | Int64 | 1 | - |"), std::string::npos) << md;
}

// ---- VTU ------------------------------------------------------------------------------------

TEST_F(VizVtu, PointsVtuRoundTrip) {
  const std::size_t n = tricky.size();
  std::vector<double> x = tricky, y(n), s(n), vx(n), vy(n), txx(n), txy(n), tyx(n), tyy(n);
  std::vector<std::int64_t> big(n);
  std::vector<std::uint8_t> flag(n);
  std::vector<std::int32_t> idx(n);
  for (std::size_t k = 0; k < n; ++k) {
    y[k] = -tricky[n - 1 - k];
    s[k] = tricky[k] * 3.0;
    vx[k] = std::sqrt(2.0) * static_cast<double>(k);
    vy[k] = -1.0 / (k + 7.0);
    txx[k] = 1.0 / (k + 1.0);
    txy[k] = 2.0 / (k + 3.0);
    tyx[k] = -3.0 / (k + 5.0);
    tyy[k] = std::exp(static_cast<double>(k));
    big[k] = (std::int64_t{1} << 40) + static_cast<std::int64_t>(k);
    flag[k] = static_cast<std::uint8_t>(k % 2 == 0 ? 255 : 0);
    idx[k] = -static_cast<std::int32_t>(k) * 1000003;
  }
  FieldSet pd(n);
  pd.add_scalar("s", s, "m");
  pd.add_vector2("v", vx, vy, "m/s");
  pd.add_tensor2("sigma", txx, txy, tyx, tyy, "Pa, compression positive");
  pd.add_int("big", std::span<const std::int64_t>(big), "-");
  pd.add_int("flag", std::span<const std::uint8_t>(flag), "-");
  pd.add_int("idx", std::span<const std::int32_t>(idx), "-");
  FieldSet fd;
  fd.add_int("cycle", std::int64_t{123456789012}, "cycle number");
  fd.add_scalar("time", 0.1 + 0.2, "s");
  fd.add_scalar("eps11", 0.011, "axial strain, compression positive");

  const fs::path file = dir_ / "points.vtu";
  write_points_vtu(file, x, y, pd, fd);
  EXPECT_EQ(listing(), std::vector<std::string>{"points.vtu"});  // no temporary left
  const std::string head = slurp(file).substr(0, 400);
  EXPECT_NE(head.find("header_type=\"UInt64\""), std::string::npos) << head;
  EXPECT_NE(head.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos) << head;

  const VtuSummary r = read_vtu_summary(file);
  ASSERT_EQ(r.points, n);
  ASSERT_EQ(r.cells, n);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_TRUE(same_bits(r.xyz[3 * k], x[k])) << k;
    EXPECT_TRUE(same_bits(r.xyz[3 * k + 1], y[k])) << k;
    EXPECT_EQ(r.xyz[3 * k + 2], 0.0);
    EXPECT_EQ(r.cell_types[k], 1);  // VTK_VERTEX
    EXPECT_EQ(r.connectivity[k], static_cast<std::int64_t>(k));
    EXPECT_EQ(r.offsets[k + 1], static_cast<std::int64_t>(k + 1));
  }
  ASSERT_EQ(r.point_data.size(), pd.size());
  for (const Field& f : pd.fields()) {
    const ArraySummary* a = VtuSummary::find(r.point_data, f.name);
    if (f.integer) expect_ints(a, f.ints);
    else expect_values(a, f.values, f.components);
  }
  EXPECT_EQ(VtuSummary::find(r.point_data, "flag")->type, "unsigned char");
  EXPECT_EQ(VtuSummary::find(r.point_data, "idx")->type, "int");
  EXPECT_EQ(VtuSummary::find(r.point_data, "sigma")->type, "double");

  expect_ints(VtuSummary::find(r.field_data, "cycle"), {123456789012});
  expect_values(VtuSummary::find(r.field_data, "time"), {0.1 + 0.2}, 1);
  expect_values(VtuSummary::find(r.field_data, "eps11"), {0.011}, 1);
  const ArraySummary* docs = VtuSummary::find(r.field_data, field_docs_name);
  ASSERT_NE(docs, nullptr);
  ASSERT_EQ(docs->strings.size(), pd.size() + fd.size());
  EXPECT_EQ(docs->strings[2], "sigma (point): Pa, compression positive");
  EXPECT_EQ(docs->strings[8], "eps11 (field): axial strain, compression positive");
}

TEST_F(VizVtu, LinesVtuRoundTrip) {
  const std::vector<double> x = {0.0, 1.0, 0.5, 0.1}, y = {0.0, 0.0, 0.75, 1.0 / 3.0};
  const std::vector<std::uint32_t> a = {0, 1, 3}, b = {1, 2, 0};
  const std::vector<double> force = {1.5e3, 1.0 / 7.0, 0.0};
  const std::vector<std::uint8_t> sliding = {0, 1, 0};
  FieldSet cd(3);
  cd.add_scalar("normal_force", force, "N");
  cd.add_int("sliding", std::span<const std::uint8_t>(sliding), "-");
  FieldSet pd(4);
  pd.add_scalar("radius", std::vector<double>{0.1, 0.2, 0.3, 0.4}, "m");
  FieldSet fd;
  fd.add_scalar("time", 2.5, "s");

  const fs::path file = dir_ / "lines.vtu";
  write_lines_vtu(file, x, y, a, b, cd, fd, pd);
  const VtuSummary r = read_vtu_summary(file);
  EXPECT_EQ(r.points, 4u);
  ASSERT_EQ(r.cells, 3u);
  EXPECT_EQ(r.cell_types, (std::vector<int>{3, 3, 3}));  // VTK_LINE
  EXPECT_EQ(r.offsets, (std::vector<std::int64_t>{0, 2, 4, 6}));
  EXPECT_EQ(r.connectivity, (std::vector<std::int64_t>{0, 1, 1, 2, 3, 0}));
  expect_values(VtuSummary::find(r.cell_data, "normal_force"), force, 1);
  expect_ints(VtuSummary::find(r.cell_data, "sliding"), {0, 1, 0});
  expect_values(VtuSummary::find(r.point_data, "radius"), {0.1, 0.2, 0.3, 0.4}, 1);
  expect_values(VtuSummary::find(r.field_data, "time"), {2.5}, 1);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_TRUE(same_bits(r.xyz[3 * k + 1], y[k]));
}

TEST_F(VizVtu, UncompressedAndEmptyVtu) {
  const std::vector<double> x = {1.0 / 3.0}, y = {2.0 / 3.0};
  FieldSet pd(1);
  pd.add_scalar("s", std::vector<double>{0.1}, "-");
  VtuOptions o;
  o.compress = false;
  o.embed_docs = false;
  write_points_vtu(dir_ / "u.vtu", x, y, pd, {}, o);
  const VtuSummary r = read_vtu_summary(dir_ / "u.vtu");
  expect_values(VtuSummary::find(r.point_data, "s"), {0.1}, 1);
  EXPECT_EQ(VtuSummary::find(r.field_data, field_docs_name), nullptr);
  EXPECT_EQ(slurp(dir_ / "u.vtu").find("compressor="), std::string::npos);

  // no contacts at all: a valid file with zero cells
  write_lines_vtu(dir_ / "none.vtu", x, y, {}, {}, FieldSet(0));
  const VtuSummary e = read_vtu_summary(dir_ / "none.vtu");
  EXPECT_EQ(e.points, 1u);
  EXPECT_EQ(e.cells, 0u);
}

TEST_F(VizVtu, VtuArgumentErrors) {
  const std::vector<double> x = {0, 1}, y = {0, 1};
  FieldSet wrong(3);
  wrong.add_scalar("three_values", std::vector<double>{1, 2, 3}, "-");
  const std::string msg = error_of([&] { write_points_vtu(dir_ / "p.vtu", x, y, wrong); });
  EXPECT_NE(msg.find("three_values"), std::string::npos) << msg;
  const std::vector<std::uint32_t> a = {0}, b = {2};
  EXPECT_THROW(write_lines_vtu(dir_ / "l.vtu", x, y, a, b, FieldSet(1)), std::invalid_argument);
  FieldSet reserved;
  reserved.add_scalar(field_docs_name, 1.0, "-");
  EXPECT_THROW(write_points_vtu(dir_ / "p.vtu", x, y, FieldSet(2), reserved), std::invalid_argument);
  EXPECT_TRUE(listing().empty());
  EXPECT_THROW(read_vtu_summary(dir_ / "missing.vtu"), std::runtime_error);
  write_text_atomic(dir_ / "garbage.vtu", "<VTKFile type=\"UnstructuredGrid\"><nonsense");
  EXPECT_THROW(read_vtu_summary(dir_ / "garbage.vtu"), std::runtime_error);
}

// ---- atomic files ---------------------------------------------------------------------------

TEST_F(VizAtomic, AtomicWriteReplacesWholeFile) {
  const fs::path file = dir_ / "a.txt";
  write_text_atomic(file, "first version, rather long\n");
  write_text_atomic(file, "second\n");
  EXPECT_EQ(slurp(file), "second\n");
  EXPECT_EQ(listing(), std::vector<std::string>{"a.txt"});
  EXPECT_EQ(temp_path_for(file).filename().string(), "a.txt.tmp." + std::to_string(::getpid()));

  // a producer that fails: the old file stays, the temporary is removed
  EXPECT_THROW(write_atomic_with(file,
                                 [](const fs::path& tmp) {
                                   std::ofstream(tmp) << "partial";
                                   throw std::runtime_error("producer failed");
                                 }),
               std::runtime_error);
  EXPECT_EQ(slurp(file), "second\n");
  EXPECT_EQ(listing(), std::vector<std::string>{"a.txt"});
}

TEST_F(VizAtomic, WriteFailuresNameThePath) {
  const fs::path regular = dir_ / "regular_file";
  write_text_atomic(regular, "x");
  const fs::path under_file = regular / "sub.vtu";       // ENOTDIR, even as root
  const fs::path missing = dir_ / "no_such_dir" / "p.vtu";  // ENOENT
  const std::vector<double> x = {0}, y = {0};
  for (const fs::path& p : {under_file, missing}) {
    const std::string quoted = "'" + p.string() + "'";  // the target itself, not only its temporary
    const std::string m1 = error_of([&] { write_text_atomic(p, "data"); });
    EXPECT_NE(m1.find(quoted), std::string::npos) << m1;
    const std::string m2 = error_of([&] { write_points_vtu(p, x, y, FieldSet(1)); });
    EXPECT_NE(m2.find(quoted), std::string::npos) << m2;
    const std::string m3 = error_of([&] { AppendFile f(p, AppendFile::Mode::append); });
    EXPECT_NE(m3.find(quoted), std::string::npos) << m3;
    PvdCollection c(p);
    const std::string m4 = error_of([&] { c.add(0.0, "a.vtu"); });
    EXPECT_NE(m4.find(quoted), std::string::npos) << m4;
    EXPECT_TRUE(c.entries().empty());  // an entry that could not be written is not kept
    const std::string m5 = error_of([&] { CsvWriter w(p, {{"a", "-"}}, {}); });
    EXPECT_NE(m5.find(quoted), std::string::npos) << m5;
  }
  EXPECT_NE(error_of([&] { write_text_atomic(under_file, "d"); }).find("Not a directory"), std::string::npos);
  EXPECT_NE(error_of([&] { write_text_atomic(missing, "d"); }).find("No such file or directory"), std::string::npos);
  EXPECT_EQ(listing(), std::vector<std::string>{"regular_file"});
}

TEST_F(VizAtomic, AppendFileFlushesEachLine) {
  const fs::path file = dir_ / "log.txt";
  AppendFile f(file, AppendFile::Mode::truncate, true);
  f.write_line("one");
  EXPECT_EQ(slurp(file), "one\n");  // visible before close
  f.write_line("two");
  EXPECT_EQ(slurp(file), "one\ntwo\n");
  EXPECT_THROW(f.write_line("a\nb"), std::runtime_error);
  f.close();
  EXPECT_THROW(f.write_line("closed"), std::runtime_error);
  AppendFile g(file, AppendFile::Mode::append);
  g.write_line("three");
  EXPECT_EQ(slurp(file), "one\ntwo\nthree\n");
  AppendFile h(file, AppendFile::Mode::truncate);
  EXPECT_EQ(slurp(file), "");
}

// ---- PVD ------------------------------------------------------------------------------------

TEST_F(VizPvd, PvdValidAfterEveryAddAndReloads) {
  const fs::path file = dir_ / "particles.pvd";
  PvdCollection c(file);
  EXPECT_FALSE(fs::exists(file));
  const std::vector<PvdEntry> want = {{0.0, "particles_000000.vtu", 0},
                                      {0.011, "particles_000001.vtu", 0},
                                      {0.1 + 0.2, "snap & <more>.vtu", 0},
                                      {0.1 + 0.2, "contacts_000002.vtu", 1}};
  for (std::size_t k = 0; k < want.size(); ++k) {
    c.add(want[k].time, want[k].file, want[k].part);
    const std::string xml = slurp(file);
    EXPECT_EQ(xml.rfind("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\"", 0), 0u) << xml;
    EXPECT_NE(xml.find("</Collection>\n</VTKFile>\n"), std::string::npos) << xml;
    std::size_t datasets = 0;
    for (std::size_t pos = 0; (pos = xml.find("<DataSet ", pos)) != std::string::npos; ++pos) ++datasets;
    EXPECT_EQ(datasets, k + 1);
    const PvdCollection back = PvdCollection::load(file);
    ASSERT_EQ(back.entries().size(), k + 1);
    for (std::size_t e = 0; e <= k; ++e) {
      EXPECT_EQ(back.entries()[e], want[e]);
      EXPECT_TRUE(same_bits(back.entries()[e].time, want[e].time));
    }
  }
  const std::string xml = slurp(file);
  EXPECT_NE(xml.find("timestep=\"0.011\" group=\"\" part=\"0\" file=\"particles_000001.vtu\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("file=\"snap &amp; &lt;more&gt;.vtu\""), std::string::npos) << xml;
  EXPECT_EQ(listing(), std::vector<std::string>{"particles.pvd"});

  // resume: reopen, replace an entry at the same time and part, drop the later ones
  PvdCollection r = PvdCollection::open(file);
  EXPECT_EQ(r.entries().size(), 4u);
  r.add(0.011, "particles_000001b.vtu");
  EXPECT_EQ(PvdCollection::load(file).entries()[1].file, "particles_000001b.vtu");
  r.erase_after(0.011);
  const PvdCollection after = PvdCollection::load(file);
  ASSERT_EQ(after.entries().size(), 2u);
  EXPECT_EQ(after.entries()[1].file, "particles_000001b.vtu");

  EXPECT_TRUE(PvdCollection::open(dir_ / "new.pvd").entries().empty());
  EXPECT_THROW(r.add(std::nan(""), "x.vtu"), std::invalid_argument);
  EXPECT_THROW(r.add(1.0, ""), std::invalid_argument);
}

TEST_F(VizPvd, PvdLoadRejectsBadFiles) {
  const fs::path file = dir_ / "bad.pvd";
  write_text_atomic(file, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\">\n  <Collection>\n"
                          "    <DataSet timestep=\"0\" file=\"a.vtu\"/>\n");  // truncated
  EXPECT_NE(error_of([&] { PvdCollection::load(file); }).find(file.string()), std::string::npos);
  write_text_atomic(file, "<VTKFile type=\"Collection\"><Collection>"
                          "<DataSet timestep=\"zero\" file=\"a.vtu\"/></Collection></VTKFile>");
  EXPECT_THROW(PvdCollection::load(file), std::runtime_error);
  // attributes in any order, single quotes, no part: accepted
  write_text_atomic(file, "<VTKFile type='Collection'><Collection>\n"
                          "<DataSet file='b.vtu'   timestep = '1e-05' /></Collection></VTKFile>");
  const PvdCollection c = PvdCollection::load(file);
  ASSERT_EQ(c.entries().size(), 1u);
  EXPECT_EQ(c.entries()[0], (PvdEntry{1e-05, "b.vtu", 0}));
  EXPECT_THROW(PvdCollection::load(dir_ / "missing.pvd"), std::runtime_error);
}

// ---- CSV ------------------------------------------------------------------------------------

TEST_F(VizCsv, CsvRowsRoundTripExactly) {
  const fs::path file = dir_ / "history.csv";
  const std::vector<CsvColumn> cols = {{"cycle", "cycle number (-)"},
                                       {"eps11", "axial strain (-), compression positive"},
                                       {"sigma_yy", "Pa, compression positive, = paper's sigma_11"}};
  const double inf = std::numeric_limits<double>::infinity();
  {
    CsvWriter w(file, cols, {"mdem history", "axes: x lateral, y vertical"});
    w.write_row({std::int64_t{0}, 0.0, 1.0 / 3.0});
    w.write_row({std::numeric_limits<std::int64_t>::max(), 5e-324, -1.7976931348623157e308});
    const std::vector<double> plain = {2.0, 0.1 + 0.2, inf};
    w.write_row(plain);
    EXPECT_THROW(w.write_row({1.0, 2.0}), std::invalid_argument);
    const CsvTable mid = read_csv(file);  // each row on disk at once
    EXPECT_EQ(mid.rows.size(), 3u);
  }
  const CsvTable t = read_csv(file);
  EXPECT_EQ(t.header, (std::vector<std::string>{"cycle", "eps11", "sigma_yy"}));
  ASSERT_GE(t.comments.size(), 6u);
  EXPECT_EQ(t.comments[0], " mdem history");
  EXPECT_EQ(t.comments[1], " axes: x lateral, y vertical");
  EXPECT_EQ(t.comments.back(), "   sigma_yy: Pa, compression positive, = paper's sigma_11");
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.integer(0, 0), 0);
  EXPECT_TRUE(same_bits(t.number(0, 2), 1.0 / 3.0));
  EXPECT_EQ(t.integer(1, 0), std::numeric_limits<std::int64_t>::max());
  EXPECT_TRUE(same_bits(t.number(1, 1), 5e-324));
  EXPECT_TRUE(same_bits(t.number(1, 2), -1.7976931348623157e308));
  EXPECT_TRUE(same_bits(t.number(2, 1), 0.1 + 0.2));
  EXPECT_EQ(t.number(2, 2), inf);
  EXPECT_EQ(t.rows[2][0], "2");

  // resume keeps the rows; other columns or a torn last line are refused
  {
    CsvWriter w(file, cols, {}, CsvWriter::Mode::resume);
    w.write_row({std::int64_t{3}, 0.5, 0.25});
  }
  EXPECT_EQ(read_csv(file).rows.size(), 4u);
  EXPECT_EQ(read_csv(file).comments.size(), t.comments.size());
  std::vector<CsvColumn> other = cols;
  other[2].name = "sigma_xx";
  EXPECT_NE(error_of([&] { CsvWriter w(file, other, {}, CsvWriter::Mode::resume); }).find("sigma_xx"),
            std::string::npos);
  { std::ofstream(file, std::ios::app) << "4,0.5"; }
  EXPECT_THROW(CsvWriter(file, cols, {}, CsvWriter::Mode::resume), std::runtime_error);
  // create replaces
  CsvWriter fresh(file, cols, {});
  EXPECT_EQ(read_csv(file).rows.size(), 0u);
  EXPECT_THROW(CsvWriter(dir_ / "x.csv", {{"a,b", "-"}}, {}), std::invalid_argument);
  EXPECT_THROW(CsvWriter(dir_ / "x.csv", {{"a", "-"}, {"a", "-"}}, {}), std::invalid_argument);
}

// ---- particles and contacts -----------------------------------------------------------------

TEST_F(VizParticles, ParticlesAndContactsVtu) {
  mdem::Particles p;
  p.add(0.0, 0.0, 0.01, 2650.0);
  p.add(0.019, 0.001, 0.01, 2650.0);
  p.add(0.03, 0.05, 0.004, 2650.0, mdem::Group::membrane_right, 0);
  p.vx = {0.1, -0.2, 0.3};
  p.vy = {1.0 / 3.0, 0.0, -0.5};
  p.omega = {1.5, -2.5, 0.0};
  p.theta = {0.2, -0.175, 0.0};
  p.tracer = {1, 0, 0};

  mdem::ContactList cl;
  cl.i = {0, 0, 1};
  cl.j = {1, 2, 2};
  cl.n_specimen = 1;
  cl.fn = {120.0, 0.0, 7.5};
  cl.ft = {-3.25, 0.0, 0.0};
  cl.moment = {0.0125, 0.0, 0.0};
  cl.fx = {118.0, 0.0, 1.0};
  cl.fy = {-4.0, 0.0, 7.0};
  cl.state = {mdem::touching | mdem::sliding | mdem::rolling_slip, 0, mdem::touching};

  FieldSet extra(3);
  extra.add_scalar("coordination", std::vector<double>{1, 1, 1}, "-");
  FieldSet fd;
  fd.add_scalar("eps11", 0.022, "axial strain (-), compression positive");
  write_particles_vtu(dir_ / "particles.vtu", p, fd, extra);
  write_contacts_vtu(dir_ / "contacts.vtu", p, cl, fd);

  const VtuSummary r = read_vtu_summary(dir_ / "particles.vtu");
  ASSERT_EQ(r.points, 3u);
  expect_ints(VtuSummary::find(r.point_data, "id"), {0, 1, 2});
  expect_values(VtuSummary::find(r.point_data, "radius"), {0.01, 0.01, 0.004}, 1);
  expect_values(VtuSummary::find(r.point_data, "velocity"), {0.1, 1.0 / 3.0, 0, -0.2, 0, 0, 0.3, -0.5, 0}, 3);
  expect_values(VtuSummary::find(r.point_data, "angular_velocity"), {1.5, -2.5, 0.0}, 1);
  expect_values(VtuSummary::find(r.point_data, "rotation"), {0.2, -0.175, 0.0}, 1);
  expect_ints(VtuSummary::find(r.point_data, "tracer"), {1, 0, 0});
  expect_ints(VtuSummary::find(r.point_data, "membrane"), {0, 0, 1});
  expect_ints(VtuSummary::find(r.point_data, "group"), {0, 0, 2});
  expect_values(VtuSummary::find(r.point_data, "coordination"), {1, 1, 1}, 1);
  expect_values(VtuSummary::find(r.field_data, "eps11"), {0.022}, 1);
  EXPECT_TRUE(same_bits(r.xyz[3], 0.019));

  const VtuSummary c = read_vtu_summary(dir_ / "contacts.vtu");
  EXPECT_EQ(c.points, 3u);
  ASSERT_EQ(c.cells, 2u);  // the open contact is not drawn
  EXPECT_EQ(c.connectivity, (std::vector<std::int64_t>{0, 1, 1, 2}));
  expect_values(VtuSummary::find(c.cell_data, "normal_force"), {120.0, 7.5}, 1);
  expect_values(VtuSummary::find(c.cell_data, "shear_force"), {-3.25, 0.0}, 1);
  expect_values(VtuSummary::find(c.cell_data, "rolling_moment"), {0.0125, 0.0}, 1);
  expect_values(VtuSummary::find(c.cell_data, "force"), {118.0, -4.0, 0, 1.0, 7.0, 0}, 3);
  expect_ints(VtuSummary::find(c.cell_data, "sliding"), {1, 0});
  expect_ints(VtuSummary::find(c.cell_data, "rolling_slip"), {1, 0});
  expect_ints(VtuSummary::find(c.cell_data, "boundary"), {0, 1});
  expect_values(VtuSummary::find(c.cell_data, "branch_length"),
                {std::hypot(0.019, 0.001), std::hypot(0.03 - 0.019, 0.05 - 0.001)}, 1);
  const ArraySummary* docs = VtuSummary::find(c.field_data, field_docs_name);
  ASSERT_NE(docs, nullptr);
  EXPECT_NE(docs->strings[0].find("compression positive"), std::string::npos);

  // an extra field that clashes with a standard one is refused, naming it
  FieldSet clash(3);
  clash.add_scalar("radius", std::vector<double>{1, 2, 3}, "m");
  EXPECT_NE(error_of([&] { write_particles_vtu(dir_ / "x.vtu", p, {}, clash); }).find("radius"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "x.vtu"));

  // a contact list without results for every pair is refused
  cl.state.pop_back();
  EXPECT_THROW(write_contacts_vtu(dir_ / "x.vtu", p, cl), std::invalid_argument);
}
