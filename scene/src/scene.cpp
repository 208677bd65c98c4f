// The scene file: TOML (toml++) onto the defaults of Scene, --set overrides, range checks and
// the effective-scene dump. The parameter table (mdem/scene_table.hpp, kFields here) drives
// parsing, the key list, the suggestions, the range checks, to_toml and the docs.
#include "mdem/scene.hpp"
#include "mdem/scene_table.hpp"

#include <toml++/toml.h>

#include "mdem/format.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <string_view>
#include <system_error>
#include <variant>

namespace mdem {
namespace {

// ---------------------------------------------------------------------------------------------
// The fields: the parameter table (mdem/scene_table.hpp) with a getter for each

constexpr double inf = std::numeric_limits<double>::infinity();

/// The values a key takes alone: an interval of numbers (each end open or closed, or absent) or a
/// list of names; a list key's every value.
struct Range {
  double lo = -inf, hi = inf;
  bool lo_open = false, hi_open = false;
  std::string_view names;  // "a|b|c": the values of a string key ("": any)
  std::string_view why;    // the reason, for the message
  std::string_view item = "value";  // what a list key holds, for the message ("every radius ...")
  [[nodiscard]] constexpr Range because(std::string_view reason) const {
    Range r = *this;
    r.why = reason;
    return r;
  }
  [[nodiscard]] constexpr Range every(std::string_view noun) const {
    Range r = *this;
    r.item = noun;
    return r;
  }
  [[nodiscard]] bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  [[nodiscard]] bool allows(std::string_view v) const {
    if (names.empty()) return true;
    for (std::string_view rest = names;;) {
      const auto bar = rest.find('|');
      if (rest.substr(0, bar) == v) return true;
      if (bar == std::string_view::npos) return false;
      rest.remove_prefix(bar + 1);
    }
  }
  [[nodiscard]] std::vector<std::string_view> name_list() const {
    std::vector<std::string_view> out;
    for (std::string_view rest = names; !rest.empty();) {
      const auto bar = rest.find('|');
      out.push_back(rest.substr(0, bar));
      rest = bar == std::string_view::npos ? std::string_view{} : rest.substr(bar + 1);
    }
    return out;
  }
  /// "> 0", ">= 1", "[0, 1)", "\"a\" | \"b\"", "" (any).
  [[nodiscard]] std::string text() const;
};

constexpr Range any() { return {}; }
constexpr Range positive() { return {0.0, inf, true, false, {}, {}, "value"}; }
constexpr Range non_negative() { return {0.0, inf, false, false, {}, {}, "value"}; }
constexpr Range at_least(double lo) { return {lo, inf, false, false, {}, {}, "value"}; }
constexpr Range closed(double lo, double hi) { return {lo, hi, false, false, {}, {}, "value"}; }
constexpr Range closed_open(double lo, double hi) { return {lo, hi, false, true, {}, {}, "value"}; }
constexpr Range open_closed(double lo, double hi) { return {lo, hi, true, false, {}, {}, "value"}; }
constexpr Range open_open(double lo, double hi) { return {lo, hi, true, true, {}, {}, "value"}; }
constexpr Range one_of(std::string_view names) { return {-inf, inf, false, false, names, {}, "value"}; }

using Getter = std::variant<double& (*)(Scene&), std::int64_t& (*)(Scene&), bool& (*)(Scene&),
                            std::string& (*)(Scene&), std::vector<double>& (*)(Scene&)>;

struct Field {
  std::string_view key;      // dotted, "section.name"
  std::string_view unit;     // "-" for dimensionless, "" for flags and strings
  Range range;
  std::string_view doc;
  std::string_view literal;  // the default as the table writes it
  Getter get;
};

// clang-format off
#define MDEM_FIELD(sec, name, type, value, unit, range, doc) \
  Field{#sec "." #name, unit, range, doc, #value, Getter{+[](Scene& s) -> auto& { return s.sec.name; }}},
// clang-format on

const std::array kFields = {MDEM_SCENE_PARAMETERS(MDEM_FIELD)};

#undef MDEM_FIELD

struct Section {
  std::string_view name;
  std::string_view doc;
};

#define MDEM_SECTION(section, Type, doc) Section{#section, doc},
const std::array kSections = {MDEM_SCENE_SECTIONS(MDEM_SECTION)};
#undef MDEM_SECTION

const Field* find_field(std::string_view key) {
  for (const Field& f : kFields)
    if (f.key == key) return &f;
  return nullptr;
}

// The first key of a table, for messages.
std::string_view first_leaf(std::string_view section) {
  for (const Field& f : kFields)
    if (f.key.substr(0, f.key.find('.')) == section) return f.key;
  return kFields[0].key;
}

bool is_section(std::string_view name) {
  return std::any_of(kSections.begin(), kSections.end(),
                     [&](const Section& s) { return s.name == name; });
}

// ---------------------------------------------------------------------------------------------
// Formatting

// A TOML float literal that reads back to exactly v (the shortest round-trip digits, with
// ".0" appended where they would otherwise read as an integer).
std::string toml_float(double v) {
  std::string s = shortest(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string toml_string(std::string_view v) {
  std::string out = "\"";
  for (char ch : v) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"') {
      out += "\\\"";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (c < 0x20 || c == 0x7f) {
      static constexpr char hex[] = "0123456789ABCDEF";
      out += "\\u00";
      out += hex[c >> 4];
      out += hex[c & 0xf];
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string fmt_list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + shortest(v[i]);
  return s + "]";
}

std::string type_name(toml::node_type t) {
  switch (t) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

// ---------------------------------------------------------------------------------------------
// Suggestions

std::size_t levenshtein(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "did you mean X?" for an unknown dotted key: the keys with the same last component in other
// tables if there are any (e.g. "time.skin" -> "neighbour.skin"), else the closest key by
// Levenshtein distance over scene_keys().
std::string suggestion(std::string_view key) {
  const std::string_view leaf = key.substr(key.rfind('.') + 1);
  std::vector<std::string_view> same_leaf;
  for (const Field& f : kFields)
    if (f.key.substr(f.key.rfind('.') + 1) == leaf) same_leaf.push_back(f.key);
  std::string s = " (did you mean ";
  if (!same_leaf.empty()) {
    for (std::size_t i = 0; i < same_leaf.size(); ++i) {
      if (i > 0) s += i + 1 == same_leaf.size() ? " or " : ", ";
      s += same_leaf[i];
    }
    return s + "?)";
  }
  const Field* best = &kFields[0];
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const Field& f : kFields) {
    const std::size_t d = levenshtein(key, f.key);
    if (d < best_d) best_d = d, best = &f;
  }
  return s + std::string(best->key) + "?)";
}

// "did you mean [X]?" for an unknown table name.
std::string table_suggestion(std::string_view name) {
  const Section* best = &kSections[0];
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const Section& s : kSections) {
    const std::size_t d = levenshtein(name, s.name);
    if (d < best_d) best_d = d, best = &s;
  }
  return " (did you mean [" + std::string(best->name) + "]?)";
}

// ---------------------------------------------------------------------------------------------
// Reading values

// Where a key's value came from, for messages: "file.toml:3:9: " or "--set k=v: ".
struct Origin {
  std::string prefix;
  int line = 0, column = 0;
  std::string source;  // the file's name, "" for --set
};

Origin origin_of(const std::string& source, const toml::source_region& r) {
  Origin o;
  o.line = static_cast<int>(r.begin.line);
  o.column = static_cast<int>(r.begin.column);
  o.prefix = source + ":" + std::to_string(o.line) + ":" + std::to_string(o.column) + ": ";
  o.source = source;
  return o;
}

std::string expected_name(const Getter& g) {
  switch (g.index()) {
    case 0: return "a number";
    case 1: return "an integer";
    case 2: return "a boolean (true or false)";
    case 3: return "a string";
    default: return "an array of numbers";
  }
}

[[noreturn]] void fail_type(const Field& f, const Origin& o, const std::string& got) {
  throw SceneError(
      std::string(f.key),
      o.prefix + std::string(f.key) + ": expected " + expected_name(f.get) + ", got " + got, o.line,
      o.column);
}

// Scene values carry no units: every number is in the SI unit of its key (the comments of
// to_toml name it). A value written with a unit, "5 mm", is a string: the error says what to write.
std::string unit_hint(const Field& f, const toml::node& n) {
  const auto* str = n.as_string();
  if (!str) return {};
  const std::string& text = str->get();
  const std::string unit(f.unit == "-" ? "" : f.unit);
  std::string hint = " (" + toml_string(text) + "): scene values are plain numbers in SI units";
  if (!unit.empty()) hint += " (here " + unit + ")";
  const char* b = text.data();
  const char* e = b + text.size();
  while (b < e && *b == ' ') ++b;
  double v = 0.0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || !std::isfinite(v)) return hint;
  std::string given(r.ptr, e);
  given.erase(0, given.find_first_not_of(' '));
  while (!given.empty() && given.back() == ' ') given.pop_back();
  // given unit -> SI unit of the key: times `factor`, or divided by `divisor` (exact for 4 mm)
  double factor = 0.0, divisor = 1.0;
  if (given == unit) {
    factor = 1.0;
  } else if (given == "%" && unit.empty()) {
    factor = 1.0;
    divisor = 100.0;
  } else if (!unit.empty() && given.size() > unit.size() &&
             given.compare(given.size() - unit.size(), unit.size(), unit) == 0) {
    const std::string prefix = given.substr(0, given.size() - unit.size());
    const std::pair<const char*, double> prefixes[] = {{"n", -1e9}, {"u", -1e6}, {"\u00b5", -1e6},
                                                      {"\u03bc", -1e6}, {"m", -1e3}, {"c", -1e2},
                                                      {"k", 1e3}, {"M", 1e6}, {"G", 1e9}};
    for (const auto& [p, x] : prefixes)
      if (prefix == p && (prefix != "c" || unit == "m")) {
        factor = x > 0 ? x : 1.0;
        divisor = x > 0 ? 1.0 : -x;
      }
  }
  if (factor == 0.0) return hint;
  const double si = v * factor / divisor;
  const bool integer = std::holds_alternative<std::int64_t& (*)(Scene&)>(f.get) && si == std::floor(si) &&
                       std::abs(si) < 9.0e15;
  const std::string value = integer ? std::to_string(static_cast<long long>(si)) : toml_float(si);
  return hint + "; " + toml_string(text) + " is " + value + (unit.empty() ? "" : " " + unit) + ": write " +
         value;
}

double read_number(const Field& f, const Origin& o, const toml::node& n, const char* where = "") {
  double v = 0.0;
  if (const auto* d = n.as_floating_point()) {
    v = d->get();
  } else if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    fail_type(f, o, type_name(n.type()) + where + unit_hint(f, n));
  }
  if (!std::isfinite(v))
    throw SceneError(std::string(f.key),
                     o.prefix + std::string(f.key) + where + ": must be finite, got " + shortest(v),
                     o.line, o.column);
  return v;
}

std::int64_t read_integer(const Field& f, const Origin& o, const toml::node& n) {
  if (const auto* i = n.as_integer()) return i->get();
  if (const auto* d = n.as_floating_point()) {
    const double v = d->get();
    // [-2^63, 2^63): the doubles that convert to int64 without overflow.
    if (std::isfinite(v) && v == std::floor(v) && v >= -9223372036854775808.0 &&
        v < 9223372036854775808.0)
      return static_cast<std::int64_t>(v);
    fail_type(f, o, "the non-integral float " + shortest(v));
  }
  fail_type(f, o, type_name(n.type()) + unit_hint(f, n));
}

void assign(Scene& s, const Field& f, const Origin& o, const toml::node& n) {
  std::visit(
      [&](auto get) {
        using T = std::remove_reference_t<decltype(get(s))>;
        if constexpr (std::is_same_v<T, double>) {
          get(s) = read_number(f, o, n);
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          get(s) = read_integer(f, o, n);
        } else if constexpr (std::is_same_v<T, bool>) {
          const auto* b = n.as_boolean();
          if (!b) fail_type(f, o, type_name(n.type()));
          get(s) = b->get();
        } else if constexpr (std::is_same_v<T, std::string>) {
          const auto* str = n.as_string();
          if (!str) fail_type(f, o, type_name(n.type()));
          get(s) = str->get();
        } else {
          const auto* arr = n.as_array();
          if (!arr) fail_type(f, o, type_name(n.type()));
          std::vector<double> v;
          v.reserve(arr->size());
          for (std::size_t i = 0; i < arr->size(); ++i) {
            std::string where(1, '[');  // (not "[" + ...: GCC 12 warns a false -Wrestrict)
            where += std::to_string(i);
            where += ']';
            const toml::node& e = *arr->get(i);
            const Origin eo = o.source.empty() ? o : origin_of(o.source, e.source());
            if (!e.is_number()) fail_type(f, eo, type_name(e.type()) + " at " + where + unit_hint(f, e));
            v.push_back(read_number(f, eo, e, where.c_str()));
          }
          get(s) = std::move(v);
        }
      },
      f.get);
}

void apply_table(Scene& s, const toml::table& root, const std::string& source,
                 std::map<std::string, Origin>& origins) {
  for (auto&& [section_key, node] : root) {
    const std::string name(section_key.str());
    const Origin ko = origin_of(source, section_key.source());
    if (!is_section(name)) {
      if (node.is_table())
        throw SceneError(name, ko.prefix + "unknown table [" + name + "]" + table_suggestion(name),
                         ko.line, ko.column);
      throw SceneError(name, ko.prefix + "unknown key " + name + suggestion(name), ko.line,
                       ko.column);
    }
    const toml::table* table = node.as_table();
    if (!table)
      throw SceneError(
          name,
          ko.prefix + name + ": expected a table [" + name + "], got " + type_name(node.type()),
          ko.line, ko.column);
    for (auto&& [k, v] : *table) {
      const std::string key = name + "." + std::string(k.str());
      const Field* f = find_field(key);
      const Origin o = origin_of(source, k.source());
      if (!f)
        throw SceneError(key, o.prefix + "unknown key " + key + suggestion(key), o.line, o.column);
      const Origin vo = origin_of(source, v.source());
      assign(s, *f, vo, v);
      origins[key] = vo;
    }
  }
}

std::string_view trim(std::string_view v) {
  const auto b = v.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = v.find_last_not_of(" \t\r\n");
  return v.substr(b, e - b + 1);
}

void apply_override(Scene& s, const std::string& text, std::map<std::string, Origin>& origins) {
  Origin o;
  o.prefix = "--set " + text + ": ";
  const auto eq = text.find('=');
  const std::string key(trim(std::string_view(text).substr(0, eq == std::string::npos ? 0 : eq)));
  if (eq == std::string::npos || key.empty())
    throw SceneError("", o.prefix + "expected key=value (e.g. contact.alpha=1)");
  const std::string_view value = trim(std::string_view(text).substr(eq + 1));
  const Field* f = find_field(key);
  if (!f) {
    if (is_section(key))
      throw SceneError(key, o.prefix + key + " is a table; set one of its keys, e.g. " +
                                std::string(first_leaf(key)) + "=...");
    throw SceneError(key, o.prefix + "unknown key " + key + suggestion(key));
  }
  // A string key takes an unquoted value literally (run.kernel=reference); it still goes
  // through the TOML parser, as a quoted string, so the text must be valid UTF-8.
  const bool literal = std::holds_alternative<std::string& (*)(Scene&)>(f->get) &&
                       (value.empty() || (value.front() != '"' && value.front() != '\''));
  const std::string doc = "v = " + (literal ? toml_string(value) : std::string(value));
  toml::table t;
  try {
    t = toml::parse(std::string_view(doc), std::string_view("--set"));
  } catch (const toml::parse_error& e) {
    throw SceneError(key, o.prefix + key + ": the value is not " +
                              (literal ? std::string("a valid string") : "a TOML value") + " (" +
                              std::string(e.description()) + ")");
  }
  const toml::node* n = t.get("v");
  if (t.size() != 1 || !n)
    throw SceneError(key, o.prefix + key + ": the value must be a single TOML value");
  assign(s, *f, o, *n);
  origins[key] = o;
}

// ---------------------------------------------------------------------------------------------
// Checks

[[noreturn]] void fail(std::string_view key, const std::string& msg) {
  throw SceneError(std::string(key), std::string(key) + ": " + msg);
}

std::string Range::text() const {
  if (!names.empty()) {
    std::string t;
    for (std::string_view n : name_list()) t += (t.empty() ? "" : " | ") + toml_string(n);
    return t;
  }
  if (lo == -inf && hi == inf) return "";
  if (hi == inf) return (lo_open ? "> " : ">= ") + shortest(lo);
  return (lo_open ? "(" : "[") + shortest(lo) + ", " + shortest(hi) + (hi_open ? ")" : "]");
}

// "must be > 0", "must be in [0, 1) (why)", "must be one of "a", "b""
std::string must_be(const Range& r) {
  std::string m;
  if (!r.names.empty()) {
    for (std::string_view n : r.name_list()) m += (m.empty() ? "" : ", ") + toml_string(n);
    m = "must be one of " + m;
  } else {
    m = (r.hi == inf ? "must be " : "must be in ") + r.text();
  }
  return r.why.empty() ? m : m + " (" + std::string(r.why) + ")";
}

// The key's value against its range in the table.
void check_range(const Field& f, Scene& s) {
  const Range& r = f.range;
  std::visit(
      [&](auto get) {
        using T = std::remove_reference_t<decltype(get(s))>;
        const T& v = get(s);
        if constexpr (std::is_same_v<T, double>) {
          if (!r.contains(v)) fail(f.key, must_be(r) + ", got " + shortest(v));
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          if (!r.contains(static_cast<double>(v))) fail(f.key, must_be(r) + ", got " + std::to_string(v));
        } else if constexpr (std::is_same_v<T, std::string>) {
          if (!r.allows(v)) fail(f.key, must_be(r) + ", got " + toml_string(v));
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          for (double x : v)
            if (!r.contains(x)) fail(f.key, "every " + std::string(r.item) + " " + must_be(r) + ", got " + fmt_list(v));
        }
      },
      f.get);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public

std::string scene_values(const Scene& s) { return scene_values(s, {}); }

std::string scene_values(const Scene& s, const std::vector<std::string>& drop) {
  toml::table t = toml::parse(to_toml(s));
  for (const std::string& d : drop) {
    const auto dot = d.find('.');
    if (dot == std::string::npos) {
      t.erase(d);
    } else if (toml::table* sec = t[d.substr(0, dot)].as_table()) {
      sec->erase(d.substr(dot + 1));
    }
  }
  std::ostringstream values;
  values << t;
  return values.str();
}

std::vector<std::string> scene_keys() {
  std::vector<std::string> keys;
  keys.reserve(kFields.size());
  for (const Field& f : kFields) keys.emplace_back(f.key);
  return keys;
}

double solid_fraction(const Scene& s) {
  const auto& sp = s.specimen;
  double sum_f = 0.0, sum_fr2 = 0.0;
  for (std::size_t i = 0; i < sp.radii.size() && i < sp.fractions.size(); ++i) {
    sum_f += sp.fractions[i];
    sum_fr2 += sp.fractions[i] * sp.radii[i] * sp.radii[i];
  }
  const double disc_area = static_cast<double>(sp.count) * std::numbers::pi * sum_fr2 / sum_f;
  return disc_area / (sp.width * sp.height);
}

std::vector<std::string> preset_overrides(const std::string& name) {
  if (name == "paper") return {};
  // 1e5 compression cycles instead of 3e5: every measure of docs/accuracy.md within the spread of
  // three specimen seeds (peak 1.3 %, residual 0.8 %, epsv 0.03 pp, band 0.6 deg), 0.40x the cycles
  if (name == "fast") return {"loading.cycles=100000"};
  throw SceneError("--preset", "--preset " + name + ": unknown preset; the presets are \"paper\" (the default) and "
                                                    "\"fast\" (loading.cycles = 1e5, see docs/accuracy.md)");
}

void validate(const Scene& s) {
  // Every float finite (a Scene built in code may hold NaN; the parser rejects it earlier), then
  // every key in its range (the table), then the rules that tie keys together.
  Scene copy = s;
  for (const Field& f : kFields) {
    if (const auto* g = std::get_if<double& (*)(Scene&)>(&f.get)) {
      if (!std::isfinite((*g)(copy))) fail(f.key, "must be finite, got " + shortest((*g)(copy)));
    } else if (const auto* ga = std::get_if<std::vector<double>& (*)(Scene&)>(&f.get)) {
      for (double v : (*ga)(copy))
        if (!std::isfinite(v))
          fail(f.key, "every value must be finite, got " + fmt_list((*ga)(copy)));
    }
  }
  for (const Field& f : kFields) check_range(f, copy);

  const auto& sp = s.specimen;
  if (sp.radii.empty()) fail("specimen.radii", "must list at least one radius");
  if (sp.fractions.size() != sp.radii.size())
    fail("specimen.fractions",
         "must have one entry per radius (" + std::to_string(sp.radii.size()) + " radii " +
             fmt_list(sp.radii) + "), got " + std::to_string(sp.fractions.size()) + " " +
             fmt_list(sp.fractions));
  double sum_f = 0.0;
  for (double f : sp.fractions) sum_f += f;
  if (!(sum_f > 0.0))
    fail("specimen.fractions", "must have a positive sum, got " + fmt_list(sp.fractions));
  // A specimen read from specimen.file brings its own discs, with any boundaries; the generator
  // must fit specimen.count discs into the frame.
  if (sp.file.empty()) {
    const double phi = solid_fraction(s);
    if (!(phi < 0.9)) {
      const double area = phi * sp.width * sp.height;
      fail("specimen.count",
           std::to_string(sp.count) + " discs of radii " + fmt_list(sp.radii) + " m cover " +
               format("%.4g", area) + " m^2, a solid fraction of " + format("%.4g", phi) + " in the " +
               shortest(sp.width) + " m x " + shortest(sp.height) + " m frame (" +
               format("%.4g", sp.width * sp.height) +
               " m^2); it must be < 0.9: fewer discs or a larger specimen.width/specimen.height");
    }
  }

  const auto& c = s.contact;
  if (c.rolling_lever == "fixed" && !(c.rolling_length > 0.0))
    fail("contact.rolling_length", "must be positive when contact.rolling_lever = \"fixed\", got " +
                                       shortest(c.rolling_length));

  const auto& l = s.loading;
  if (l.mode == "step_relax" && !(l.step_strain <= l.axial_strain))
    fail("loading.step_strain", "must be at most loading.axial_strain = " + shortest(l.axial_strain) +
                                    " with loading.mode = \"step_relax\", got " + shortest(l.step_strain));
  if (l.mode == "step_relax") {
    // every stage snapshot and the end are taken at the end of a step
    auto steps = [&](double strain) { return strain / l.step_strain; };
    auto whole = [](double n) { return std::abs(n - std::round(n)) <= 1e-6 * std::max(1.0, n); };
    if (!whole(steps(l.axial_strain)))
      fail("loading.step_strain", "must divide loading.axial_strain = " + shortest(l.axial_strain) + " (" +
                                      shortest(steps(l.axial_strain)) + " steps) with loading.mode = \"step_relax\"");
    for (const double st : s.output.stages)
      if (st <= l.axial_strain && !whole(steps(st)))
        fail("loading.step_strain", "must divide every output.stages value with loading.mode = \"step_relax\"; " +
                                        shortest(st) + " is " + shortest(steps(st)) + " steps");
  }

  const auto& p = s.preparation;
  // Consolidation passes after stable_checks consecutive checks, check_every cycles apart.
  if (p.stable_checks > p.max_cycles / p.check_every)
    fail("preparation.max_cycles",
         "consolidation can never pass: " + std::to_string(p.stable_checks) +
             " stable checks every " + std::to_string(p.check_every) + " cycles need at least " +
             shortest(static_cast<double>(p.stable_checks) * static_cast<double>(p.check_every)) +
             " cycles, got max_cycles " + std::to_string(p.max_cycles));

  const auto& o = s.output;
  for (std::size_t i = 0; i < o.stages.size(); ++i) {
    if (!(o.stages[i] >= 0.0 && o.stages[i] <= l.axial_strain))
      fail("output.stages",
           "every stage must be in [0, loading.axial_strain = " + shortest(l.axial_strain) + "], got " +
               fmt_list(o.stages) + " (a new loading.axial_strain needs its output.stages)");
    if (i > 0 && !(o.stages[i] > o.stages[i - 1]))
      fail("output.stages", "must be strictly ascending, got " + fmt_list(o.stages));
  }

  if (s.analysis.bands % 2 != 0)
    fail("analysis.bands", "must be even (the centre line splits them in halves), got " +
                               std::to_string(s.analysis.bands));
}

namespace {
// The paper's frame (the table's default width and height) scaled by sqrt(A/A0), A the expected
// area of the scene's discs and A0 that of the default scene's: the same solid fraction and aspect
// ratio. Radii and fractions that validate() will refuse leave the frame alone.
void scale_frame_to_count(Scene& s) {
  const auto& sp = s.specimen;
  if (sp.radii.empty() || sp.fractions.size() != sp.radii.size()) return;
  const Scene paper;
  const double ratio = solid_fraction(s) / solid_fraction(paper);  // both in the paper's frame here
  if (!(ratio > 0.0) || !std::isfinite(ratio)) return;
  const double k = std::sqrt(ratio);
  s.specimen.width = paper.specimen.width * k;
  s.specimen.height = paper.specimen.height * k;
}
}  // namespace

Scene parse_scene(const std::string& toml_text, const std::string& source_name,
                  const std::vector<std::string>& overrides) {
  Scene s;
  std::map<std::string, Origin> origins;  // key -> where its value came from, for range errors
  toml::table root;
  try {
    root = toml::parse(std::string_view(toml_text), std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    const auto line = static_cast<int>(e.source().begin.line);
    const auto column = static_cast<int>(e.source().begin.column);
    throw SceneError("",
                     source_name + ":" + std::to_string(line) + ":" + std::to_string(column) +
                         ": TOML syntax error: " + std::string(e.description()),
                     line, column);
  }
  apply_table(s, root, source_name, origins);
  for (const std::string& o : overrides) apply_override(s, o, origins);
  // Radii given without fractions: equal numbers of each (spec, Table 1).
  if (origins.contains("specimen.radii") && !origins.contains("specimen.fractions"))
    s.specimen.fractions.assign(s.specimen.radii.size(), 1.0);
  // specimen.count given without the frame: the frame is the paper's scaled with the discs' area,
  // so that they fill it as the paper's 15840 discs fill 0.85 m x 1.85 m (the same solid fraction,
  // the same aspect ratio); a frame given, or a particle file, keeps it as it is
  if (origins.contains("specimen.count") && !origins.contains("specimen.width") &&
      !origins.contains("specimen.height") && s.specimen.file.empty())
    scale_frame_to_count(s);
  try {
    validate(s);
  } catch (const SceneError& e) {
    const auto it = origins.find(e.key());
    if (it == origins.end()) throw;
    throw SceneError(e.key(), it->second.prefix + e.what(), it->second.line, it->second.column);
  }
  return s;
}

Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  if (file.empty()) return parse_scene("", "(defaults)", overrides);
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw SceneError("", "cannot read the scene file " + file.string() + ": it is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError("", "cannot read the scene file " + file.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError("", "cannot read the scene file " + file.string());
  // a named but empty file is a mistake (a truncated copy?), not a wish for the defaults
  if (text.str().find_first_not_of(" \t\r\n") == std::string::npos)
    throw SceneError("", file.string() + ": the scene file is empty; give its keys, or name no scene "
                                         "file for the built-in default (the paper's alpha = 5 test)");
  return parse_scene(text.str(), file.string(), overrides);
}

namespace {
// A value as to_toml writes it.
std::string toml_value(const Field& f, Scene& s) {
  return std::visit(
      [&](auto get) {
        using T = std::remove_reference_t<decltype(get(s))>;
        const T& v = get(s);
        if constexpr (std::is_same_v<T, double>) {
          return toml_float(v);
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          return std::to_string(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          return std::string(v ? "true" : "false");
        } else if constexpr (std::is_same_v<T, std::string>) {
          return toml_string(v);
        } else {
          std::string l = "[";
          for (std::size_t i = 0; i < v.size(); ++i) l += (i ? ", " : "") + toml_float(v[i]);
          return l + "]";
        }
      },
      f.get);
}

// Every field in the table's order, with the section it opens (nullptr inside a section).
template <class Visit>
void each_field(Visit&& visit) {
  std::string_view section;
  for (const Field& f : kFields) {
    const std::string_view sec = f.key.substr(0, f.key.find('.'));
    const Section* opens = nullptr;
    if (sec != section) {
      section = sec;
      for (const Section& x : kSections)
        if (x.name == sec) opens = &x;
    }
    visit(f, opens);
  }
}
}  // namespace

std::string to_toml(const Scene& scene) {
  Scene s = scene;  // the getters take a mutable Scene
  std::string out =
      "# mdem scene: every key, SI units in the comments (\"-\" = dimensionless), then what it is and\n"
      "# the values it takes. Axes: y vertical (the paper's x1, loading direction), x lateral (x2);\n"
      "# compression positive.\n";
  each_field([&](const Field& f, const Section* opens) {
    if (opens) out += "\n[" + std::string(opens->name) + "]  # " + std::string(opens->doc) + "\n";
    std::string line = std::string(f.key.substr(f.key.find('.') + 1)) + " = " + toml_value(f, s);
    if (line.size() < 40)
      line.resize(40, ' ');
    else
      line += ' ';
    line += "# ";
    if (!f.unit.empty()) line += std::string(f.unit) + ", ";
    line += std::string(f.doc);
    if (const std::string r = f.range.text(); !r.empty()) line += "; " + r;
    out += line + "\n";
  });
  return out;
}

std::vector<ParameterInfo> scene_parameters() {
  Scene d;
  std::vector<ParameterInfo> out;
  for (const Field& f : kFields)
    out.push_back({std::string(f.key), std::string(f.unit), std::string(f.literal), toml_value(f, d),
                   f.range.text(), std::string(f.doc)});
  return out;
}

std::string scene_parameters_markdown() {
  std::string out =
      "# Scene parameters\n\n"
      "Every key of a scene file, with its unit, its default (the paper's alpha = 5 biaxial test, Table 1), the\n"
      "values it takes and what it is. Generated from the parameter table (`scene/include/mdem/scene_table.hpp`)\n"
      "by `mdem params`; a test checks that this file is its output. Units: SI, `-` dimensionless, d50 the mean\n"
      "disc diameter. Rules that tie keys together (fractions one per radius, the stages within the final\n"
      "strain, step_relax's step dividing them, ...) are checked too and their errors name the key.\n";
  Scene d;
  auto cell = [](std::string t) {
    std::string c;
    for (char ch : t) c += ch == '|' ? std::string("\\|") : std::string(1, ch);
    return c;
  };
  each_field([&](const Field& f, const Section* opens) {
    if (opens)
      out += "\n## [" + std::string(opens->name) + "]: " + std::string(opens->doc) + "\n\n" +
             "| key | default | unit | range | what |\n|---|---|---|---|---|\n";
    const std::string r = f.range.text();
    out += "| `" + std::string(f.key) + "` | `" + cell(toml_value(f, d)) + "` | " + std::string(f.unit) + " | " +
           (r.empty() ? "" : "`" + cell(r) + "`") + " | " + cell(std::string(f.doc)) + " |\n";
  });
  return out;
}

}  // namespace mdem
