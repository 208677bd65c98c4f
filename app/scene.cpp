// The scene file: TOML (toml++) onto the defaults of Scene, --set overrides, range checks and
// the effective-scene dump. One table of fields (kFields) drives parsing, the key list, the
// suggestions and to_toml, so a new parameter is one line here plus its member in scene.hpp.
#include "scene.hpp"

#include <toml++/toml.h>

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
// The fields

using Getter = std::variant<double& (*)(Scene&), std::int64_t& (*)(Scene&), bool& (*)(Scene&),
                            std::string& (*)(Scene&), std::vector<double>& (*)(Scene&)>;

struct Field {
  std::string_view key;   // dotted, "section.name"
  std::string_view unit;  // "-" for dimensionless, "" for flags and strings
  std::string_view doc;
  Getter get;
};

// clang-format off
#define MDEM_FIELD(sec, name, unit, doc) \
  Field { #sec "." #name, unit, doc, Getter{+[](Scene& s) -> auto& { return s.sec.name; }} }
// clang-format on

const std::array kFields = {
    MDEM_FIELD(specimen, count, "-", "inner discs"),
    MDEM_FIELD(specimen, radii, "m", "disc radii"),
    MDEM_FIELD(specimen, fractions, "-", "relative numbers of each radius (same length as radii)"),
    MDEM_FIELD(specimen, density, "kg/m^3", "disc density"),
    MDEM_FIELD(specimen, seed, "-", "generation seed (same seed, same specimen)"),
    MDEM_FIELD(specimen, width, "m", "loading frame width"),
    MDEM_FIELD(specimen, height, "m", "loading frame height"),
    MDEM_FIELD(specimen, file, "", "CSV x,y,r[,vx,vy,omega] in SI units; \"\": generate"),
    MDEM_FIELD(specimen, boundaries, "", "\"biaxial\" | \"box\" | \"none\""),

    MDEM_FIELD(contact, kn, "N/m", "normal stiffness"),
    MDEM_FIELD(contact, ks, "N/m", "shear stiffness"),
    MDEM_FIELD(contact, kr, "N m/rad", "rolling stiffness"),
    MDEM_FIELD(contact, damping_ratio, "-", "fraction of critical, normal and shear dashpots"),
    MDEM_FIELD(contact, eta_r, "N m s/rad", "rolling dashpot"),
    MDEM_FIELD(contact, mu, "-", "inter-particle friction"),
    MDEM_FIELD(contact, cohesion, "N", "shear cohesion c"),
    MDEM_FIELD(contact, alpha, "-", "rolling resistance coefficient (0: free rolling)"),
    MDEM_FIELD(contact, moment_cohesion, "N m", "rolling cohesive moment M_c"),
    MDEM_FIELD(contact, rolling_lever, "",
               "B: \"mean_radius\" | \"min_radius\" | \"effective_radius\" (R*) | \"contact_width\" "
               "(2 sqrt(R* delta)) | \"contact_chord\" (2 sqrt(2 R* delta)) | \"fixed\" (rolling_length)"),
    MDEM_FIELD(contact, rolling_length, "m", "B of every contact when rolling_lever = \"fixed\""),

    MDEM_FIELD(wall, mu, "-", "platen friction"),
    MDEM_FIELD(wall, alpha, "-", "rolling resistance at the platens (B = r)"),

    MDEM_FIELD(membrane, radius, "m", "chain disc radius"),
    MDEM_FIELD(membrane, density, "kg/m^3", "chain disc density"),
    MDEM_FIELD(membrane, k_link, "N/m", "link stiffness"),
    MDEM_FIELD(membrane, damping_ratio, "-", "link dashpot, fraction of critical"),
    MDEM_FIELD(membrane, local_damping, "-", "Cundall local damping of the chain discs"),

    MDEM_FIELD(loading, confining_pressure, "Pa", "p0"),
    MDEM_FIELD(loading, cycles, "-", "compression cycles to the final axial strain"),
    MDEM_FIELD(loading, axial_strain, "-", "final eps11 (compression positive)"),
    MDEM_FIELD(loading, mode, "",
               "\"constant_rate\" (constant platen speed) | \"step_relax\" (steps of step_strain at that "
               "speed, each held until the unbalanced-force ratio is below relax_tolerance)"),
    MDEM_FIELD(loading, step_strain, "-", "step_relax: axial strain per step (divides every stage)"),
    MDEM_FIELD(loading, relax_tolerance, "-",
               "step_relax: a hold ends when the unbalanced-force ratio is below this"),
    MDEM_FIELD(loading, relax_check, "-", "step_relax: cycles between the checks of a hold"),
    MDEM_FIELD(loading, relax_max_cycles, "-", "step_relax: a hold ends after this many cycles"),

    MDEM_FIELD(preparation, friction, "-", "inter-particle friction while compacting"),
    MDEM_FIELD(preparation, local_damping, "-", "Cundall local damping while preparing"),
    MDEM_FIELD(preparation, initial_scale, "-", "radii start at this fraction of their size"),
    MDEM_FIELD(preparation, frame_solid_fraction, "-",
               "generate in the frame shrunk so that the full-size discs fill this fraction of it (0: "
               "the frame as given)"),
    MDEM_FIELD(preparation, dt, "s",
               "time step while preparing (0: 2 time.dt, or 0.85 of the preparation's critical step "
               "if smaller); the compression keeps time.dt"),
    MDEM_FIELD(preparation, growth_cycles, "-", "cycles of radius growth"),
    MDEM_FIELD(preparation, max_cycles, "-", "consolidation gives up after this many cycles"),
    MDEM_FIELD(preparation, check_every, "-", "cycles between equilibrium checks"),
    MDEM_FIELD(preparation, stress_tolerance, "-", "|sigma - p0|/p0 for sigma11, sigma22, platens"),
    MDEM_FIELD(preparation, compact_tolerance, "-",
               "the same for the compaction in the rigid frame, and its unbalanced-force ratio (0: "
               "stress_tolerance and unbalanced_tolerance)"),
    MDEM_FIELD(preparation, lateral_tolerance, "-", "|sigma22 - p0|/p0 once the membranes confine"),
    MDEM_FIELD(preparation, unbalanced_tolerance, "-",
               "mean unbalanced force / mean contact force"),
    MDEM_FIELD(preparation, stable_checks, "-", "consecutive checks that must pass"),
    MDEM_FIELD(preparation, servo_gain, "-",
               "wall servo: fraction of the stress error removed per cycle"),
    MDEM_FIELD(preparation, max_wall_speed, "m/s", "wall servo speed limit"),

    MDEM_FIELD(time, dt, "s", "time step"),
    MDEM_FIELD(time, allow_unstable, "", "run even when dt exceeds the critical step"),
    MDEM_FIELD(time, critical_coordination, "-", "contacts per disc assumed in the critical step"),

    MDEM_FIELD(neighbour, skin, "m", "candidate-pair skin"),
    MDEM_FIELD(neighbour, reorder, "", "sort the particle arrays into cell order at each rebuild"),

    MDEM_FIELD(tracers, spacing, "m", "grid line spacing in the reference assembly"),
    MDEM_FIELD(tracers, half_width, "m",
               "a disc is a tracer when its centre is this close to a line"),

    MDEM_FIELD(output, record_every, "-", "cycles between history rows"),
    MDEM_FIELD(output, every, "-", "cycles between extra snapshots (0: stages only)"),
    MDEM_FIELD(output, stages, "-", "eps11 of the snapshots, ascending"),
    MDEM_FIELD(output, contacts, "", "write the contacts VTU with every snapshot"),
    MDEM_FIELD(output, checkpoint_every, "-",
               "compression cycles between checkpoints (0: only on SIGINT/SIGTERM)"),

    MDEM_FIELD(analysis, enabled, "", "analyse the stages when the run ends (also: mdem analyse DIR)"),
    MDEM_FIELD(analysis, neighbours, "-", "mean disc centres in the local-strain circle"),
    MDEM_FIELD(analysis, bands, "-", "observation bands across the main shear band (even)"),
    MDEM_FIELD(analysis, band_width, "d50", "width of each observation band (0: half the band thickness)"),
    MDEM_FIELD(analysis, band_length, "d50",
               "length of each band along the main band, centred on the specimen (0: the whole "
               "specimen; = band_width: square cells; = bands x band_width: one square)"),
    MDEM_FIELD(analysis, search_window, "d50", "width of the trial strips of the band search"),

    MDEM_FIELD(run, threads, "-", "OpenMP threads (0: up to all cores, fewer while that runs the cycles faster)"),
    MDEM_FIELD(run, kernel, "", "\"fast\" | \"reference\""),
    MDEM_FIELD(run, cache, "",
               "folder of cached reference assemblies (\"\": <out>/../.mdem-cache)"),
};

#undef MDEM_FIELD

struct Section {
  std::string_view name;
  std::string_view doc;
};

const std::array kSections = {
    Section{"specimen", "the inner discs and the loading frame"},
    Section{"contact", "the MDEM contact law between discs (Table 1)"},
    Section{"wall", "the contact law at the platens"},
    Section{"membrane", "the flexible lateral membranes (chains of discs)"},
    Section{"loading", "consolidation pressure and strain-controlled compression"},
    Section{"preparation", "generation, radius growth and consolidation to p0"},
    Section{"time", "time step"},
    Section{"neighbour", "contact detection"},
    Section{"tracers", "the grid of flagged discs (the paper's black discs)"},
    Section{"output", "history rows and VTU snapshots"},
    Section{"analysis", "rotation, local strain, shear band and band stresses (paper section 4)"},
    Section{"run", "execution"},
};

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

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return std::string(buf.data(), end);
}

// A derived quantity for a message, to 4 significant digits.
std::string fmt4(double v) {
  std::array<char, 64> buf{};
  auto [end, ec] =
      std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general, 4);
  return std::string(buf.data(), end);
}

// A TOML float literal that reads back to exactly v (the shortest round-trip digits, with
// ".0" appended where they would otherwise read as an integer).
std::string toml_float(double v) {
  std::string s = fmt(v);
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
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt(v[i]);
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
                     o.prefix + std::string(f.key) + where + ": must be finite, got " + fmt(v),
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
    fail_type(f, o, "the non-integral float " + fmt(v));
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

void positive(std::string_view key, double v) {
  if (!(v > 0.0)) fail(key, "must be > 0, got " + fmt(v));
}
void non_negative(std::string_view key, double v) {
  if (!(v >= 0.0)) fail(key, "must be >= 0, got " + fmt(v));
}
void unit_interval(std::string_view key, double v) {  // [0, 1)
  if (!(v >= 0.0 && v < 1.0)) fail(key, "must be in [0, 1), got " + fmt(v));
}
void at_least(std::string_view key, std::int64_t v, std::int64_t lo) {
  if (v < lo) fail(key, "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
}
void one_of(std::string_view key, const std::string& v,
            std::initializer_list<std::string_view> names) {
  for (std::string_view n : names)
    if (v == n) return;
  std::string list;
  for (std::string_view n : names) list += (list.empty() ? "\"" : ", \"") + std::string(n) + "\"";
  fail(key, "must be one of " + list + ", got " + toml_string(v));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public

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
  // three specimen seeds (peak 0.4 %, residual 0.8 %, epsv 0.06 pp, band 1.7 deg), 0.53x the cycles
  if (name == "fast") return {"loading.cycles=100000"};
  throw SceneError("--preset", "--preset " + name + ": unknown preset; the presets are \"paper\" (the default) and "
                                                    "\"fast\" (loading.cycles = 1e5, see docs/accuracy.md)");
}

void validate(const Scene& s) {
  // Every float finite (a Scene built in code may hold NaN; the parser rejects it earlier).
  Scene copy = s;
  for (const Field& f : kFields) {
    if (const auto* g = std::get_if<double& (*)(Scene&)>(&f.get)) {
      if (!std::isfinite((*g)(copy))) fail(f.key, "must be finite, got " + fmt((*g)(copy)));
    } else if (const auto* ga = std::get_if<std::vector<double>& (*)(Scene&)>(&f.get)) {
      for (double v : (*ga)(copy))
        if (!std::isfinite(v))
          fail(f.key, "every value must be finite, got " + fmt_list((*ga)(copy)));
    }
  }

  const auto& sp = s.specimen;
  at_least("specimen.count", sp.count, 1);
  // Ids are 32-bit (kernels/particles.hpp); keep room for the membrane discs.
  if (sp.count > std::numeric_limits<std::int32_t>::max())
    fail("specimen.count", "must be < 2^31 (disc ids are 32-bit), got " + std::to_string(sp.count));
  if (sp.radii.empty()) fail("specimen.radii", "must list at least one radius");
  for (double r : sp.radii)
    if (!(r > 0.0)) fail("specimen.radii", "every radius must be > 0, got " + fmt_list(sp.radii));
  if (sp.fractions.size() != sp.radii.size())
    fail("specimen.fractions",
         "must have one entry per radius (" + std::to_string(sp.radii.size()) + " radii " +
             fmt_list(sp.radii) + "), got " + std::to_string(sp.fractions.size()) + " " +
             fmt_list(sp.fractions));
  double sum_f = 0.0;
  for (double f : sp.fractions) {
    if (!(f >= 0.0))
      fail("specimen.fractions", "every fraction must be >= 0, got " + fmt_list(sp.fractions));
    sum_f += f;
  }
  if (!(sum_f > 0.0))
    fail("specimen.fractions", "must have a positive sum, got " + fmt_list(sp.fractions));
  positive("specimen.density", sp.density);
  positive("specimen.width", sp.width);
  positive("specimen.height", sp.height);
  one_of("specimen.boundaries", sp.boundaries, {"biaxial", "box", "none"});
  // A specimen read from specimen.file brings its own discs, with any boundaries; the generator
  // must fit specimen.count discs into the frame.
  if (sp.file.empty()) {
    const double phi = solid_fraction(s);
    if (!(phi < 0.9)) {
      const double area = phi * sp.width * sp.height;
      fail("specimen.count",
           std::to_string(sp.count) + " discs of radii " + fmt_list(sp.radii) + " m cover " +
               fmt4(area) + " m^2, a solid fraction of " + fmt4(phi) + " in the " + fmt(sp.width) +
               " m x " + fmt(sp.height) + " m frame (" + fmt4(sp.width * sp.height) +
               " m^2); it must be < 0.9: fewer discs or a larger specimen.width/specimen.height");
    }
  }

  const auto& c = s.contact;
  positive("contact.kn", c.kn);
  positive("contact.ks", c.ks);
  non_negative("contact.kr", c.kr);
  unit_interval("contact.damping_ratio", c.damping_ratio);
  non_negative("contact.eta_r", c.eta_r);
  non_negative("contact.mu", c.mu);
  non_negative("contact.cohesion", c.cohesion);
  non_negative("contact.alpha", c.alpha);
  non_negative("contact.moment_cohesion", c.moment_cohesion);
  one_of("contact.rolling_lever", c.rolling_lever,
         {"mean_radius", "min_radius", "effective_radius", "contact_width", "contact_chord", "fixed"});
  non_negative("contact.rolling_length", c.rolling_length);
  if (c.rolling_lever == "fixed" && !(c.rolling_length > 0.0))
    fail("contact.rolling_length", "must be positive when contact.rolling_lever = \"fixed\", got " +
                                       fmt(c.rolling_length));

  non_negative("wall.mu", s.wall.mu);
  non_negative("wall.alpha", s.wall.alpha);

  const auto& m = s.membrane;
  positive("membrane.radius", m.radius);
  positive("membrane.density", m.density);
  positive("membrane.k_link", m.k_link);
  unit_interval("membrane.damping_ratio", m.damping_ratio);
  unit_interval("membrane.local_damping", m.local_damping);

  const auto& l = s.loading;
  positive("loading.confining_pressure", l.confining_pressure);
  at_least("loading.cycles", l.cycles, 1);
  if (!(l.axial_strain > 0.0 && l.axial_strain < 0.5))
    fail("loading.axial_strain", "must be in (0, 0.5), got " + fmt(l.axial_strain));
  one_of("loading.mode", l.mode, {"constant_rate", "step_relax"});
  positive("loading.step_strain", l.step_strain);
  if (l.mode == "step_relax" && !(l.step_strain <= l.axial_strain))
    fail("loading.step_strain", "must be at most loading.axial_strain = " + fmt(l.axial_strain) +
                                    " with loading.mode = \"step_relax\", got " + fmt(l.step_strain));
  positive("loading.relax_tolerance", l.relax_tolerance);
  at_least("loading.relax_check", l.relax_check, 1);
  at_least("loading.relax_max_cycles", l.relax_max_cycles, 1);
  if (l.mode == "step_relax") {
    // every stage snapshot and the end are taken at the end of a step
    auto steps = [&](double strain) { return strain / l.step_strain; };
    auto whole = [](double n) { return std::abs(n - std::round(n)) <= 1e-6 * std::max(1.0, n); };
    if (!whole(steps(l.axial_strain)))
      fail("loading.step_strain", "must divide loading.axial_strain = " + fmt(l.axial_strain) + " (" +
                                      fmt(steps(l.axial_strain)) + " steps) with loading.mode = \"step_relax\"");
    for (const double st : s.output.stages)
      if (st <= l.axial_strain && !whole(steps(st)))
        fail("loading.step_strain", "must divide every output.stages value with loading.mode = \"step_relax\"; " +
                                        fmt(st) + " is " + fmt(steps(st)) + " steps");
  }

  const auto& p = s.preparation;
  non_negative("preparation.friction", p.friction);
  unit_interval("preparation.local_damping", p.local_damping);
  if (!(p.initial_scale > 0.0 && p.initial_scale <= 1.0))
    fail("preparation.initial_scale", "must be in (0, 1], got " + fmt(p.initial_scale));
  at_least("preparation.growth_cycles", p.growth_cycles, 0);
  if (!(p.frame_solid_fraction >= 0.0 && p.frame_solid_fraction < 0.9))
    fail("preparation.frame_solid_fraction", "must be in [0, 0.9), got " + fmt(p.frame_solid_fraction));
  non_negative("preparation.dt", p.dt);
  at_least("preparation.max_cycles", p.max_cycles, 1);
  at_least("preparation.check_every", p.check_every, 1);
  positive("preparation.stress_tolerance", p.stress_tolerance);
  non_negative("preparation.compact_tolerance", p.compact_tolerance);
  positive("preparation.lateral_tolerance", p.lateral_tolerance);
  positive("preparation.unbalanced_tolerance", p.unbalanced_tolerance);
  at_least("preparation.stable_checks", p.stable_checks, 1);
  if (!(p.servo_gain > 0.0 && p.servo_gain <= 1.0))
    fail("preparation.servo_gain", "must be in (0, 1], got " + fmt(p.servo_gain));
  positive("preparation.max_wall_speed", p.max_wall_speed);
  // Consolidation passes after stable_checks consecutive checks, check_every cycles apart.
  if (p.stable_checks > p.max_cycles / p.check_every)
    fail("preparation.max_cycles",
         "consolidation can never pass: " + std::to_string(p.stable_checks) +
             " stable checks every " + std::to_string(p.check_every) + " cycles need at least " +
             fmt(static_cast<double>(p.stable_checks) * static_cast<double>(p.check_every)) +
             " cycles, got max_cycles " + std::to_string(p.max_cycles));

  positive("time.dt", s.time.dt);
  at_least("time.critical_coordination", s.time.critical_coordination, 1);

  positive("neighbour.skin", s.neighbour.skin);

  positive("tracers.spacing", s.tracers.spacing);
  non_negative("tracers.half_width", s.tracers.half_width);

  const auto& o = s.output;
  at_least("output.record_every", o.record_every, 1);
  at_least("output.every", o.every, 0);
  at_least("output.checkpoint_every", o.checkpoint_every, 0);
  for (std::size_t i = 0; i < o.stages.size(); ++i) {
    if (!(o.stages[i] >= 0.0 && o.stages[i] <= l.axial_strain))
      fail("output.stages",
           "every stage must be in [0, loading.axial_strain = " + fmt(l.axial_strain) + "], got " +
               fmt_list(o.stages) + " (a new loading.axial_strain needs its output.stages)");
    if (i > 0 && !(o.stages[i] > o.stages[i - 1]))
      fail("output.stages", "must be strictly ascending, got " + fmt_list(o.stages));
  }

  const auto& an = s.analysis;
  if (!(an.neighbours >= 3.0 && an.neighbours <= 1000.0))
    fail("analysis.neighbours", "must be in [3, 1000] (a strain fit needs 3 centres), got " + fmt(an.neighbours));
  at_least("analysis.bands", an.bands, 2);
  if (an.bands % 2 != 0 || an.bands > 64)
    fail("analysis.bands", "must be even (the centre line splits them in halves) and <= 64, got " +
                               std::to_string(an.bands));
  non_negative("analysis.band_width", an.band_width);
  non_negative("analysis.band_length", an.band_length);
  positive("analysis.search_window", an.search_window);

  at_least("run.threads", s.run.threads, 0);
  if (s.run.threads > 1024)
    fail("run.threads", "must be <= 1024, got " + std::to_string(s.run.threads));
  one_of("run.kernel", s.run.kernel, {"fast", "reference"});
}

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

std::string to_toml(const Scene& scene) {
  Scene s = scene;  // the getters take a mutable Scene
  std::string out =
      "# mdem scene: every key, SI units in the comments (\"-\" = dimensionless).\n"
      "# Axes: y vertical (the paper's x1, loading direction), x lateral (x2); compression "
      "positive.\n";
  std::string_view section;
  for (const Field& f : kFields) {
    const std::string_view sec = f.key.substr(0, f.key.find('.'));
    if (sec != section) {
      section = sec;
      for (const Section& x : kSections)
        if (x.name == sec) out += "\n[" + std::string(sec) + "]  # " + std::string(x.doc) + "\n";
    }
    std::string line = std::string(f.key.substr(f.key.find('.') + 1)) + " = ";
    std::visit(
        [&](auto get) {
          using T = std::remove_reference_t<decltype(get(s))>;
          const T& v = get(s);
          if constexpr (std::is_same_v<T, double>) {
            line += toml_float(v);
          } else if constexpr (std::is_same_v<T, std::int64_t>) {
            line += std::to_string(v);
          } else if constexpr (std::is_same_v<T, bool>) {
            line += v ? "true" : "false";
          } else if constexpr (std::is_same_v<T, std::string>) {
            line += toml_string(v);
          } else {
            line += "[";
            for (std::size_t i = 0; i < v.size(); ++i) line += (i ? ", " : "") + toml_float(v[i]);
            line += "]";
          }
        },
        f.get);
    if (line.size() < 40)
      line.resize(40, ' ');
    else
      line += ' ';
    line += "# ";
    if (!f.unit.empty()) line += std::string(f.unit) + (f.doc.empty() ? "" : ", ");
    line += std::string(f.doc) + "\n";
    out += line;
  }
  return out;
}

}  // namespace mdem
