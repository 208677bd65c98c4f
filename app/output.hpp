// The run folder: created fresh (or replaced with --force), every file written atomically, the
// history appended and flushed row by row, and the VTU snapshots with their .pvd series.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "mdem/biaxial.hpp"
#include "mdem/system.hpp"

namespace mdem {

class OutputFolder {
 public:
  /// Creates `dir`; an existing non-empty folder is refused unless force (then emptied).
  OutputFolder(std::filesystem::path dir, bool force);
  [[nodiscard]] std::filesystem::path path(const std::string& name) const { return dir_ / name; }
  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  void write_text(const std::string& name, const std::string& text) const;

 private:
  std::filesystem::path dir_;
};

/// history.csv: a commented header (units, signs), then one flushed row per recording interval.
class History {
 public:
  explicit History(const std::filesystem::path& file);
  ~History();
  void row(std::initializer_list<double> values);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// VTU snapshots of the discs (and contacts) with their .pvd series.
class Snapshots {
 public:
  Snapshots(const OutputFolder& out, bool contacts);
  ~Snapshots();
  void write(const System& sys, const BiaxialMeasures& m, double cycle, double time, double eps11,
             double epsv, double ratio);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mdem
