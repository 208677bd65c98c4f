// VTK XML unstructured-grid (.vtu) files: a cloud of points (one VTK_VERTEX cell per point: the
// particles) and a set of line cells between points (the contacts: force chains).
//
// Files are VTK XML 1.0 with UInt64 headers, raw (unencoded) appended binary data and zlib
// compression: doubles and integers round-trip exactly. Points are 3D with z = 0 and stored as
// Float64. Each file is produced in memory and written with write_atomic_with (atomic_file.hpp),
// so a reader never sees a partial file.
//
// Field docs: ParaView shows no per-array metadata, so with VtuOptions::embed_docs the file also
// holds a string array `field_docs` in its field data, one entry "<name> (point|cell|field): <doc>"
// per field, in that order; ParaView shows it in the Spreadsheet view (Attribute: Field Data).
// fields_doc_markdown (fields.hpp) gives the same as a table for a FIELDS.md beside the outputs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mdem/viz/fields.hpp"

namespace mdem::viz {

struct VtuOptions {
  bool compress = true;        // zlib
  int compression_level = 5;   // 1 (fast) .. 9 (small)
  bool embed_docs = true;      // write the `field_docs` string array (see the file comment)
};

/// The name of the embedded doc array; reserved: no field may use it.
inline constexpr const char* field_docs_name = "field_docs";

/// Points (x[k], y[k], 0), one VTK_VERTEX cell per point. point_data must have x.size() tuples;
/// field_data arrays (per-snapshot values: cycle, time, strain) may have any length.
void write_points_vtu(const std::filesystem::path& path, std::span<const double> x,
                      std::span<const double> y, const FieldSet& point_data,
                      const FieldSet& field_data = {}, const VtuOptions& options = {});

/// Points (x[k], y[k], 0) and one VTK_LINE cell (a[c], b[c]) per entry of a and b (point indices).
/// cell_data must have a.size() tuples, point_data (optional) x.size().
void write_lines_vtu(const std::filesystem::path& path, std::span<const double> x,
                     std::span<const double> y, std::span<const std::uint32_t> a,
                     std::span<const std::uint32_t> b, const FieldSet& cell_data,
                     const FieldSet& field_data = {}, const FieldSet& point_data = {},
                     const VtuOptions& options = {});

// ---- reading back (tests, tools) --------------------------------------------------------------

struct ArraySummary {
  std::string name;
  std::string type;                  // VTK type name: "double", "int", "long long", "unsigned char", "string", ...
  int components = 0;
  std::size_t tuples = 0;
  bool integer = false;              // integer VTK type: ints holds the exact values
  std::vector<double> values;        // every numeric array, as double
  std::vector<std::int64_t> ints;    // integer arrays
  std::vector<std::string> strings;  // string arrays
};

struct VtuSummary {
  std::size_t points = 0, cells = 0;
  std::vector<double> xyz;                  // 3 per point
  std::vector<int> cell_types;              // VTK cell type per cell (1 = vertex, 3 = line)
  std::vector<std::int64_t> offsets;        // cells + 1 entries, offsets[0] = 0
  std::vector<std::int64_t> connectivity;   // point indices
  std::vector<ArraySummary> point_data, cell_data, field_data;

  [[nodiscard]] static const ArraySummary* find(const std::vector<ArraySummary>& arrays,
                                                std::string_view name);
};

/// Reads a .vtu with vtkXMLUnstructuredGridReader; throws std::runtime_error naming the path (and
/// VTK's message) if it cannot.
VtuSummary read_vtu_summary(const std::filesystem::path& path);

}  // namespace mdem::viz
