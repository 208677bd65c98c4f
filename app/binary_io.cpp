#include "binary_io.hpp"

#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <sstream>

namespace mdem::binary {

void write_file(const std::filesystem::path& file, const char (&magic)[9], std::uint32_t version,
                const std::string& body) {
  const std::uint64_t sum = fnv1a(body.data(), body.size());
  const std::filesystem::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
    out.write(magic, 8);
    out.write(reinterpret_cast<const char*>(&version), sizeof version);
    const std::uint64_t n = body.size();
    out.write(reinterpret_cast<const char*>(&n), sizeof n);
    out.write(body.data(), static_cast<std::streamsize>(body.size()));
    out.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string() + " (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + file.string() + ": " + ec.message());
  }
}

std::string read_file(const std::filesystem::path& file, const char (&magic)[9], std::uint32_t version,
                      const std::string& what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(what + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const std::size_t head = 8 + sizeof version + sizeof(std::uint64_t);
  if (all.size() < head + sizeof(std::uint64_t) || std::memcmp(all.data(), magic, 8) != 0)
    throw std::runtime_error(what + ": not a file of this kind (magic " + std::string(magic, 8) + ")");
  std::uint32_t v;
  std::memcpy(&v, all.data() + 8, sizeof v);
  if (v != version)
    throw std::runtime_error(what + ": format version " + std::to_string(v) + ", this mdem reads version " +
                             std::to_string(version));
  std::uint64_t n;
  std::memcpy(&n, all.data() + 8 + sizeof v, sizeof n);
  if (all.size() != head + n + sizeof(std::uint64_t)) throw std::runtime_error(what + ": truncated or padded");
  std::string body = all.substr(head, n);
  std::uint64_t sum;
  std::memcpy(&sum, all.data() + head + n, sizeof sum);
  if (sum != fnv1a(body.data(), body.size())) throw std::runtime_error(what + ": checksum mismatch (corrupt file)");
  return body;
}

}  // namespace mdem::binary
