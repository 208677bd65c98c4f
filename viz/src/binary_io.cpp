#include "mdem/viz/binary_io.hpp"

#include <fstream>
#include <sstream>

#include "mdem/viz/atomic_file.hpp"

namespace mdem::binary {

void write_file(const std::filesystem::path& file, Kind kind, std::uint32_t version, const std::string& body) {
  if (kind.magic.size() != 8) throw std::logic_error("binary::write_file: a magic has 8 characters");
  const std::uint64_t sum = fnv1a(body.data(), body.size());
  const std::uint64_t n = body.size();
  std::string all;
  all.reserve(8 + sizeof version + sizeof n + body.size() + sizeof sum);
  all.append(kind.magic);
  all.append(reinterpret_cast<const char*>(&version), sizeof version);
  all.append(reinterpret_cast<const char*>(&n), sizeof n);
  all.append(body);
  all.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  viz::write_text_atomic(file, all);
}

std::string read_file(const std::filesystem::path& file, Kind kind, std::uint32_t version,
                      std::initializer_list<Kind> others) {
  const std::string name = std::string(kind.name) + " " + file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(name + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const std::size_t head = 8 + sizeof version + sizeof(std::uint64_t);
  if (all.size() < head + sizeof(std::uint64_t) || all.compare(0, 8, kind.magic) != 0) {
    for (const Kind& o : others)
      if (all.size() >= 8 && all.compare(0, 8, o.magic) == 0)
        throw std::runtime_error(name + ": a " + std::string(o.name) + ", not a " + std::string(kind.name));
    throw std::runtime_error(name + ": not an mdem " + std::string(kind.name));
  }
  std::uint32_t v;
  std::memcpy(&v, all.data() + 8, sizeof v);
  if (v != version)
    throw std::runtime_error(name + ": format version " + std::to_string(v) + ", this mdem reads version " +
                             std::to_string(version));
  std::uint64_t n;
  std::memcpy(&n, all.data() + 8 + sizeof v, sizeof n);
  if (all.size() - head - sizeof(std::uint64_t) != n) throw std::runtime_error(name + ": truncated or padded");
  std::string body = all.substr(head, n);
  std::uint64_t sum;
  std::memcpy(&sum, all.data() + head + n, sizeof sum);
  if (sum != fnv1a(body.data(), body.size())) throw std::runtime_error(name + ": checksum mismatch (corrupt file)");
  return body;
}

}  // namespace mdem::binary
