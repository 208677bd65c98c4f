// The run folder: created fresh (or replaced with --force), every file written atomically, the
// history appended and flushed row by row, and the VTU snapshots with their .pvd series.
#pragma once

#include <filesystem>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "mdem/biaxial/measures.hpp"
#include "mdem/biaxial/open_run.hpp"
#include "mdem/system.hpp"

namespace mdem {
namespace viz {
class FieldSet;
}  // namespace viz


class OutputFolder {
 public:
  /// Creates `dir`; an existing non-empty folder is refused unless force (then emptied). Throws
  /// InputError (biaxial_run.hpp) when the folder is refused or cannot be created.
  OutputFolder(std::filesystem::path dir, bool force);
  /// An existing run folder, as it is (a resumed run). Throws InputError if it is not a folder.
  static OutputFolder existing(std::filesystem::path dir);
  [[nodiscard]] std::filesystem::path path(const std::string& name) const { return dir_ / name; }
  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  void write_text(const std::string& name, const std::string& text) const;

 private:
  OutputFolder() = default;
  std::filesystem::path dir_;
};

/// history.csv: a commented header (units, signs), then one flushed row per recording interval.
/// Its columns are the biaxial test's (compression) or an open scene's (open_run.hpp).
class History {
 public:
  enum class Kind { compression, open };
  /// resume: keep the rows of an existing file (cut back to the checkpoint beforehand).
  explicit History(const std::filesystem::path& file, bool resume = false, Kind kind = Kind::compression);
  ~History();
  void row(std::initializer_list<double> values);
  /// Bytes in the file so far (every row is flushed).
  [[nodiscard]] std::int64_t bytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// VTU snapshots of the discs (and contacts) with their .pvd series: indexed by the axial strain
/// in % (the biaxial test: write) or by the time in s (an open scene: write_open).
class Snapshots {
 public:
  Snapshots(const OutputFolder& out, bool contacts);
  ~Snapshots();
  void write(const System& sys, const BiaxialMeasures& m, double cycle, double time, double eps11,
             double epsv, double ratio);
  void write_open(const System& sys, const OpenRecord& r);
  /// A resumed run: `count` snapshots were written up to the checkpoint, the last at .pvd time
  /// `last_time`; the .pvd series are reloaded and cut back to it (later VTU files are rewritten).
  void resume(std::int64_t count, double last_time);
  [[nodiscard]] std::int64_t count() const;
  /// The .pvd time (eps11 in %, or the time in s) of the last snapshot, -inf before the first.
  [[nodiscard]] double last_time() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  /// One snapshot: particles_NNNN.vtu (and contacts_NNNN.vtu) with the field data fd, added to
  /// the .pvd series at `pvd_time`; FIELDS.md with the first, its opening paragraph `intro`.
  void write_snapshot(const System& sys, const viz::FieldSet& fd, double pvd_time, const std::string& intro);
};

/// A flat JSON object of numbers, booleans and strings (reference.json, summary.json's scalars) as
/// a TOML table: JSON of that kind is a TOML inline table once each "key": becomes "key" =.
toml::table read_flat_json(const std::filesystem::path& file);

}  // namespace mdem
