#include "mdem/viz/atomic_file.hpp"

#include <fcntl.h>
#include <stdio_ext.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace mdem::viz {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& what, const fs::path& p, int err) {
  throw std::runtime_error(what + " '" + p.string() + "': " + std::strerror(err));
}

// A failure on the temporary file of an atomic write of `target`.
[[noreturn]] void fail_tmp(const fs::path& target, const std::string& step, const fs::path& tmp, int err) {
  throw std::runtime_error("cannot write '" + target.string() + "': " + step + " '" + tmp.string() +
                           "': " + std::strerror(err));
}

// Writes all of `text` to fd, retrying short writes and EINTR.
void write_all(int fd, std::string_view text, const fs::path& target, const fs::path& tmp) {
  const char* data = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail_tmp(target, "writing", tmp, errno);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

void fsync_file(const fs::path& target, const fs::path& tmp) {
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail_tmp(target, "reopening for fsync", tmp, errno);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail_tmp(target, "fsync of", tmp, err);
  }
  ::close(fd);
}

// Makes the rename durable. Best effort: some file systems refuse fsync on a directory.
void fsync_dir_best_effort(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

fs::path temp_path_for(const fs::path& target) {
  fs::path tmp = target;
  tmp += ".tmp." + std::to_string(::getpid());
  return tmp;
}

void write_atomic_with(const fs::path& path, const std::function<void(const fs::path& tmp)>& produce) {
  if (path.empty()) throw std::runtime_error("cannot write a file with an empty path");
  const fs::path tmp = temp_path_for(path);
  try {
    produce(tmp);
    std::error_code ec;
    if (!fs::is_regular_file(tmp, ec))
      throw std::runtime_error("cannot write '" + path.string() + "': the temporary file '" + tmp.string() +
                               "' was not created");
    fsync_file(path, tmp);
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail_tmp(path, "renaming", tmp, errno);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  fsync_dir_best_effort(path.parent_path());
}

void write_text_atomic(const fs::path& path, std::string_view text) {
  write_atomic_with(path, [&](const fs::path& tmp) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) fail_tmp(path, "creating", tmp, errno);
    try {
      write_all(fd, text, path, tmp);
    } catch (...) {
      ::close(fd);
      throw;
    }
    if (::close(fd) != 0) fail_tmp(path, "closing", tmp, errno);
  });
}

// ---- AppendFile ----------------------------------------------------------------------------

AppendFile::AppendFile(const fs::path& path, Mode mode, bool fsync_each_line)
    : path_(path), fsync_each_line_(fsync_each_line) {
  if (path.empty()) throw std::runtime_error("cannot open a file with an empty path");
  file_ = std::fopen(path.c_str(), mode == Mode::truncate ? "w" : "a");
  if (file_ == nullptr) fail("cannot open for writing", path, errno);
}

AppendFile::~AppendFile() {
  if (file_ != nullptr) std::fclose(file_);
}

AppendFile::AppendFile(AppendFile&& other) noexcept
    : path_(std::move(other.path_)),
      file_(std::exchange(other.file_, nullptr)),
      fsync_each_line_(other.fsync_each_line_) {}

AppendFile& AppendFile::operator=(AppendFile&& other) noexcept {
  if (this != &other) {
    if (file_ != nullptr) std::fclose(file_);
    path_ = std::move(other.path_);
    file_ = std::exchange(other.file_, nullptr);
    fsync_each_line_ = other.fsync_each_line_;
  }
  return *this;
}

void AppendFile::write_raw(std::string_view text) {
  if (file_ == nullptr) throw std::runtime_error("writing '" + path_.string() + "': the file is closed");
  // every earlier write was flushed: the file's size is where this one starts
  struct stat st {};
  const bool sized = ::fstat(::fileno(file_), &st) == 0;
  // a failed write (disk full) leaves the file as it was: no partial line at its end
  auto undo = [&](const char* what, int err) {
    __fpurge(file_);
    std::clearerr(file_);
    if (sized) (void)::ftruncate(::fileno(file_), st.st_size);
    fail(what, path_, err);
  };
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) undo("cannot write", errno != 0 ? errno : EIO);
  if (std::fflush(file_) != 0) undo("cannot write", errno != 0 ? errno : EIO);
  if (fsync_each_line_ && ::fsync(::fileno(file_)) != 0) fail("cannot fsync", path_, errno);
}

void AppendFile::write_line(std::string_view line) {
  if (line.find('\n') != std::string_view::npos)
    throw std::runtime_error("writing '" + path_.string() + "': a line must not contain a newline");
  std::string buf;
  buf.reserve(line.size() + 1);
  buf.append(line);
  buf.push_back('\n');
  write_raw(buf);
}

void AppendFile::write(std::string_view text) { write_raw(text); }

void AppendFile::sync() {
  if (file_ == nullptr) throw std::runtime_error("syncing '" + path_.string() + "': the file is closed");
  if (std::fflush(file_) != 0) fail("cannot flush", path_, errno);
  if (::fsync(::fileno(file_)) != 0) fail("cannot fsync", path_, errno);
}

void AppendFile::close() {
  if (file_ == nullptr) return;
  sync();
  std::FILE* f = std::exchange(file_, nullptr);
  if (std::fclose(f) != 0) fail("cannot close", path_, errno);
}

}  // namespace mdem::viz
