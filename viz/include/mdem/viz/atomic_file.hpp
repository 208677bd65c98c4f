// Crash-safe file output.
//
// Whole files (VTU snapshots, the .pvd collection, FIELDS.md) are written atomically: the bytes go
// to `<name>.tmp.<pid>` in the target's folder, are flushed and fsync'ed, and the temporary file is
// renamed over the target. A reader (ParaView, a resumed run) therefore sees either the old file or
// the complete new one, never a truncated one. Line-oriented logs (history.csv) are appended one
// flushed line at a time with AppendFile.
//
// Every failure throws std::runtime_error naming the path and the errno text; a failed atomic write
// removes its temporary file and leaves the target untouched.
#pragma once

#include <cstdio>
#include <filesystem>
#include <functional>
#include <string_view>

namespace mdem::viz {

/// The temporary name used for an atomic write of `target`: `<target>.tmp.<pid>`, same folder.
std::filesystem::path temp_path_for(const std::filesystem::path& target);

/// Atomically replaces `path` with `text` (see the file comment).
void write_text_atomic(const std::filesystem::path& path, std::string_view text);

/// Atomically replaces `path` with a file made by `produce(tmp)`, which must create the file at
/// `tmp` (and may throw). The file at `tmp` is then fsync'ed and renamed to `path`. If `produce`
/// throws or anything fails, `tmp` is removed and the exception propagates (runtime_error naming
/// `path` for failures detected here).
void write_atomic_with(const std::filesystem::path& path,
                       const std::function<void(const std::filesystem::path& tmp)>& produce);

/// A file opened for appending lines, each one flushed to the OS as it is written (so a crash of
/// the process loses nothing already written) and, with `fsync_each_line`, to the disk as well
/// (survives a power loss, costs a disk round trip per line).
class AppendFile {
 public:
  enum class Mode { truncate, append };  // truncate: start a new, empty file; append: keep the old lines

  AppendFile(const std::filesystem::path& path, Mode mode, bool fsync_each_line = false);
  ~AppendFile();
  AppendFile(AppendFile&& other) noexcept;
  AppendFile& operator=(AppendFile&& other) noexcept;
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  /// Writes `line` followed by '\n' (the line must not contain a newline) and flushes. A write
  /// that fails (a full disk) throws and leaves the file as it was before it, without a partial line.
  void write_line(std::string_view line);
  /// Writes `text` as is (may hold several complete lines) and flushes.
  void write(std::string_view text);
  /// Flushes and fsyncs now, whatever the per-line setting.
  void sync();
  /// Flushes, fsyncs and closes; throws on failure. The destructor closes without throwing.
  void close();

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] bool is_open() const { return file_ != nullptr; }

 private:
  void write_raw(std::string_view text);
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  bool fsync_each_line_ = false;
};

}  // namespace mdem::viz
