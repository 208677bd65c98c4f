// The scene: every parameter of a run, from the parameter table (mdem/scene_table.hpp: key, unit,
// default, range, doc), read from a TOML file with --set overrides, checked, and written back with
// every default filled in. The defaults are the paper's alpha = 5 biaxial test (Iwashita & Oda
// 1998, Table 1); scenes/ holds the three paper scenes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "mdem/scene_table.hpp"

namespace mdem {

/// Every parameter of a run, section by section ([specimen], [contact], ...), each member with its
/// default: generated from the parameter table, mdem/scene_table.hpp, which gives each one's unit,
/// range and meaning (or see docs/scene.md, or `mdem params`).
struct Scene {
#define MDEM_SCENE_MEMBER(section, name, type, value, unit, range, doc) type name = value;
#define MDEM_SCENE_STRUCT(section, Type, doc)                  \
  struct Type {                                                \
    MDEM_SCENE_##section(MDEM_SCENE_MEMBER)                    \
    friend bool operator==(const Type&, const Type&) = default; \
  } section;
  MDEM_SCENE_SECTIONS(MDEM_SCENE_STRUCT)
#undef MDEM_SCENE_STRUCT
#undef MDEM_SCENE_MEMBER

  friend bool operator==(const Scene&, const Scene&) = default;
};

/// A bad scene: the key (dotted, e.g. "contact.alpha") or "" and, where known, line and column.
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string key, const std::string& what, int line = 0, int column = 0)
      : std::runtime_error(what), key_(std::move(key)), line_(line), column_(column) {}
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] int column() const { return column_; }

 private:
  std::string key_;
  int line_, column_;
};

/// Parses TOML text (source_name for messages) onto the defaults, then applies the overrides
/// ("key=value", the value in TOML syntax, e.g. "contact.alpha=1"; a value that does not start
/// with a quote is taken literally for a string key, e.g. "run.kernel=reference"), then
/// validates. Throws SceneError for syntax errors, unknown keys (naming the closest valid key),
/// wrong types and out-of-range values; the message starts with "source:line:column: " when
/// the offending value came from the text and with "--set key=value: " when it came from an
/// override. Tables are the sections of Scene ([specimen], [contact], ...), keys its fields.
/// A float is accepted for an integer key only when it is integral; NaN and inf never are.
Scene parse_scene(const std::string& toml_text, const std::string& source_name,
                  const std::vector<std::string>& overrides = {});

/// Reads and parses a scene file (an empty path: the defaults).
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// The overrides of a named preset ("paper": none; "fast": loading.cycles = 1e5, whose errors on
/// the alpha = 5 test are within the noise of three specimen seeds, docs/accuracy.md). Throws
/// SceneError naming the presets for an unknown name.
std::vector<std::string> preset_overrides(const std::string& name);

/// Throws SceneError if a value is out of range or inconsistent.
void validate(const Scene& s);

/// The scene as TOML (what `mdem check` prints and scene.toml holds): every key present, with its
/// unit, what it is and the values it takes in a comment.
std::string to_toml(const Scene& s);

/// One parameter of the table, as text.
struct ParameterInfo {
  std::string key;      // dotted, "contact.kn"
  std::string unit;     // "N/m"; "-" dimensionless; "" for flags and strings
  std::string literal;  // the default as the table writes it, "1.0e8"
  std::string value;    // the default as to_toml writes it, "100000000.0"
  std::string range;    // the values it takes alone: "> 0", "[0, 1)", "\"fast\" | \"reference\"", "" (any)
  std::string doc;
};
/// Every parameter, in the order of to_toml.
std::vector<ParameterInfo> scene_parameters();
/// Every parameter as Markdown tables, section by section (`mdem params`, docs/scene.md).
std::string scene_parameters_markdown();

/// The value of every key as TOML without comments (toml++'s formatting of the parsed to_toml
/// text): a text that changes when a value does, and only then (cache keys).
std::string scene_values(const Scene& s);
/// The same without the tables ("output") and keys ("contact.alpha") listed in `drop`.
std::string scene_values(const Scene& s, const std::vector<std::string>& drop);

/// Every valid dotted key, in the order to_toml writes them.
std::vector<std::string> scene_keys();

/// The solid fraction of the specimen to be generated: the expected total area of
/// specimen.count discs (radii drawn with the relative numbers specimen.fractions) over the
/// frame area specimen.width * specimen.height. validate() requires it below 0.9.
double solid_fraction(const Scene& s);

}  // namespace mdem
