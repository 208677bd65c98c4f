// Named data arrays for the VTU writers, independent of the kernels: any analysis can build a
// FieldSet and hand it to write_points_vtu / write_lines_vtu without touching kernels or viz.
//
// Layout follows VTK: `values` holds `components` numbers per tuple, tuple after tuple.
//   1 component   a scalar
//   3 components  a vector; 2D vectors are stored (x, y, 0)
//   9 components  a 3x3 tensor, row-major (xx, xy, xz, yx, yy, yz, zx, zy, zz); 2D tensors have a
//                 zero z row and column. ParaView labels the components XX, XY, ... ZZ.
// Integer fields (ids, flags, indices) keep exact integers and are written with the VTK type of
// their IntWidth, so an array keeps one type over a whole time series.
//
// Names are identifiers ([A-Za-z_][A-Za-z0-9_]*, so that ParaView's Calculator can use them) and
// unique within a set. Every field carries a doc line: units and sign convention.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace mdem::viz {

/// VTK type of an integer field: u8 (UInt8, flags and small codes 0..255), i32 (Int32), i64 (Int64).
enum class IntWidth : std::uint8_t { u8, i32, i64 };

struct Field {
  std::string name;
  int components = 1;              // 1, 3 or 9 for the helpers; any >= 1 through FieldSet::add
  std::vector<double> values;      // floating-point fields: components * tuples numbers
  std::vector<std::int64_t> ints;  // integer fields: components * tuples numbers
  bool integer = false;            // which of values / ints holds the data
  IntWidth width = IntWidth::i64;  // integer fields only
  std::string doc;                 // units and sign convention, one line

  [[nodiscard]] std::size_t size() const { return integer ? ints.size() : values.size(); }
  [[nodiscard]] std::size_t tuples() const { return size() / static_cast<std::size_t>(components); }
};

/// An ordered set of fields. With a tuple count given at construction (the number of points or
/// cells) every add checks it; without one (field data: per-snapshot values) each field may have its
/// own length. All checks throw std::invalid_argument naming the field.
class FieldSet {
 public:
  FieldSet() = default;
  explicit FieldSet(std::size_t tuples) : tuples_(tuples) {}

  /// Adds a prepared field after checking its name, components, length and integer range.
  FieldSet& add(Field f);

  FieldSet& add_scalar(std::string name, std::span<const double> v, std::string doc);
  /// A single value (field data: cycle time, strain, ...).
  FieldSet& add_scalar(std::string name, double v, std::string doc);
  /// A 2D vector, written as 3 components (x, y, 0).
  FieldSet& add_vector2(std::string name, std::span<const double> x, std::span<const double> y,
                        std::string doc);
  /// A 2D tensor t(a, b), written as 9 components row-major with a zero z row and column.
  FieldSet& add_tensor2(std::string name, std::span<const double> xx, std::span<const double> xy,
                        std::span<const double> yx, std::span<const double> yy, std::string doc);
  /// Integer fields, one component.
  FieldSet& add_int(std::string name, std::span<const std::int64_t> v, std::string doc,
                    IntWidth w = IntWidth::i64);
  FieldSet& add_int(std::string name, std::span<const std::int32_t> v, std::string doc,
                    IntWidth w = IntWidth::i32);
  FieldSet& add_int(std::string name, std::span<const std::uint32_t> v, std::string doc,
                    IntWidth w = IntWidth::i64);
  FieldSet& add_int(std::string name, std::span<const std::uint8_t> v, std::string doc,
                    IntWidth w = IntWidth::u8);
  /// A single integer (field data: cycle number, stage index, ...).
  FieldSet& add_int(std::string name, std::int64_t v, std::string doc, IntWidth w = IntWidth::i64);

  [[nodiscard]] const std::vector<Field>& fields() const { return fields_; }
  [[nodiscard]] std::size_t size() const { return fields_.size(); }
  [[nodiscard]] bool empty() const { return fields_.empty(); }
  [[nodiscard]] const Field* find(std::string_view name) const;
  [[nodiscard]] std::optional<std::size_t> tuples() const { return tuples_; }

  /// Throws std::invalid_argument naming the first field whose tuple count is not n (`what` names
  /// the role in the message, e.g. "point data of particles.vtu").
  void check_tuples(std::size_t n, std::string_view what) const;

 private:
  std::optional<std::size_t> tuples_;
  std::vector<Field> fields_;
};

/// A Markdown table (name, VTK type and components, doc) of the fields, for FIELDS.md.
std::string fields_doc_markdown(const FieldSet& fields);

/// Whether `name` is a valid field name (see the file comment).
bool is_valid_field_name(std::string_view name);

}  // namespace mdem::viz
