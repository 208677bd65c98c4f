// Versioned, checksummed binary files (state files, checkpoints, analysis frames): an 8-byte
// magic, a format version, the body length, the body and its FNV-1a 64-bit checksum; written
// atomically (temp file + fsync + rename), so a reader sees the old file or the whole new one. The
// body is built with Writer (plain-old-data values and vectors, this machine's byte order) and
// read back with Reader, which refuses lengths that run past the end.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace mdem::binary {

inline std::uint64_t fnv1a(const char* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (std::size_t k = 0; k < n; ++k) {
    h ^= static_cast<unsigned char>(data[k]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class V>
  void vec(const V& v) {
    pod<std::uint64_t>(v.size());
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0]));
  }
  void str(const std::string& s) { vec(s); }
  [[nodiscard]] const std::string& data() const { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  /// `what` names the file in messages ("state file run/final.state").
  Reader(const std::string& d, std::string what) : d_(d), what_(std::move(what)) {}
  template <class T>
  T pod() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class V>
  void vec(V& v) {
    const auto n = pod<std::uint64_t>();
    if (n > (d_.size() - pos_) / sizeof(typename V::value_type)) fail("a length runs past the end");
    v.resize(n);
    if (n) {
      std::memcpy(v.data(), d_.data() + pos_, n * sizeof(typename V::value_type));
      pos_ += n * sizeof(typename V::value_type);
    }
  }
  std::string str() {
    std::string s;
    vec(s);
    return s;
  }
  [[nodiscard]] bool at_end() const { return pos_ == d_.size(); }
  /// Fails unless every byte was read.
  void end() const {
    if (!at_end()) fail("unexpected bytes after the end");
  }
  [[noreturn]] void fail(const std::string& why) const { throw std::runtime_error(what_ + ": " + why); }

 private:
  void need(std::size_t n) const {
    if (d_.size() - pos_ < n) fail("truncated");
  }
  const std::string& d_;
  std::string what_;
  std::size_t pos_ = 0;
};

/// A kind of file: its 8-character magic and what it is called in messages ("state file").
struct Kind {
  std::string_view magic;
  std::string_view name;
};

/// Writes the kind's magic, version, body and checksum to `file` atomically. Throws
/// std::runtime_error naming the file (cannot create, disk full, cannot rename).
void write_file(const std::filesystem::path& file, Kind kind, std::uint32_t version, const std::string& body);

/// Reads a file written by write_file and returns its body. Throws std::runtime_error
/// "<name> <file>: ..." for a missing, foreign (magic; a file of one of the `others` kinds is
/// named as such), other-version, truncated or corrupt (checksum) file.
std::string read_file(const std::filesystem::path& file, Kind kind, std::uint32_t version,
                      std::initializer_list<Kind> others = {});

}  // namespace mdem::binary
