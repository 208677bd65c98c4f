// A ParaView collection (.pvd): the list of VTU files of a time series. ParaView opens it as one
// source with a time axis; entries that share a time but differ in `part` are shown together as the
// blocks of a multiblock data set.
//
// The file is rewritten atomically after every change, so after a crash it is valid and lists
// exactly the snapshots written so far. A resumed run reloads it with PvdCollection::open.
//
// `time` is whatever the series is indexed by (simulated time in s, or axial strain); the caller
// chooses and documents it. File names are stored as given, normally relative to the .pvd's folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mdem::viz {

struct PvdEntry {
  double time = 0.0;
  std::string file;  // as written in the .pvd: relative to its folder
  int part = 0;
  friend bool operator==(const PvdEntry&, const PvdEntry&) = default;
};

class PvdCollection {
 public:
  /// An empty collection for `path`; nothing is written until the first change.
  explicit PvdCollection(std::filesystem::path path);

  /// Reads an existing .pvd (one written by this class, or any simple VTK collection); throws
  /// std::runtime_error naming the path if it cannot be read or parsed.
  static PvdCollection load(const std::filesystem::path& path);
  /// load() if `path` exists, otherwise an empty collection.
  static PvdCollection open(const std::filesystem::path& path);

  /// Adds an entry and rewrites the file. An entry with the same time and part is replaced (a
  /// resumed run rewriting a snapshot). time must be finite; file non-empty, one line.
  void add(double time, std::string file, int part = 0);
  /// Drops the entries with time > t (a run resumed from an earlier state) and rewrites the file.
  void erase_after(double t);
  /// Writes the file atomically now.
  void write() const;

  [[nodiscard]] const std::vector<PvdEntry>& entries() const { return entries_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// The XML text that write() stores.
  [[nodiscard]] std::string xml() const;

 private:
  std::filesystem::path path_;
  std::vector<PvdEntry> entries_;
};

}  // namespace mdem::viz
