#include "state_io.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace mdem {

namespace {

constexpr char magic[8] = {'M', 'D', 'E', 'M', 'S', 'T', 'A', 'T'};
constexpr std::uint32_t format_version = 1;

std::uint64_t fnv1a(const char* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ULL) {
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
  Reader(const std::string& d, const std::string& what) : d_(d), what_(what) {}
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
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error("state file " + what_ + ": " + why);
  }

 private:
  void need(std::size_t n) const {
    if (d_.size() - pos_ < n) fail("truncated");
  }
  const std::string& d_;
  std::string what_;
  std::size_t pos_ = 0;
};

void put_law(Writer& w, const ContactParams& c) { w.pod(c); }

}  // namespace

std::string hash_hex(const std::string& text) {
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(fnv1a(text.data(), text.size())));
  return out;
}

void save_state(const std::filesystem::path& file, const System& sys, const StateMeta& meta) {
  Writer w;
  const Particles& p = sys.particles;
  w.pod<std::uint64_t>(sys.cycle);
  w.vec(p.x); w.vec(p.y); w.vec(p.vx); w.vec(p.vy); w.vec(p.omega); w.vec(p.theta);
  w.vec(p.fx); w.vec(p.fy); w.vec(p.torque); w.vec(p.radius); w.vec(p.inv_mass);
  w.vec(p.inv_inertia); w.vec(p.id); w.vec(p.group); w.vec(p.chain); w.vec(p.tracer);
  w.vec(p.index_of);
  const ContactList& cl = sys.contacts;
  w.vec(cl.key); w.vec(cl.u_s); w.vec(cl.theta_r);
  w.pod<std::uint64_t>(sys.walls.size());
  for (const WallSpec& ws : sys.walls) {
    w.pod(ws.wall);
    put_law(w, ws.law);
    w.pod(ws.groups);
  }
  w.pod<std::uint64_t>(sys.wall_contacts.entries.size());
  for (const auto& e : sys.wall_contacts.entries) {
    w.pod(e.wall);
    w.pod(e.id);
    w.pod(e.history);
  }
  w.pod<std::uint64_t>(sys.membranes.size());
  for (const MembraneChain& m : sys.membranes) {
    w.vec(m.ids); w.vec(m.rest);
    w.pod(m.k_link); w.pod(m.damping_ratio); w.pod(m.pressure); w.pod(m.inside);
    w.pod(m.closed); w.pod(m.wall_first); w.pod(m.wall_last); w.pod(m.tension_only); w.pod(m.surface_offset); w.pod(m.local_damping);
  }
  w.pod<std::uint64_t>(meta.size());
  for (const auto& [k, v] : meta) {
    w.str(k);
    w.pod(v);
  }
  const std::string& body = w.data();
  const std::uint64_t sum = fnv1a(body.data(), body.size());

  const std::filesystem::path tmp = file.string() + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(errno));
    out.write(magic, sizeof magic);
    out.write(reinterpret_cast<const char*>(&format_version), sizeof format_version);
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
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + file.string());
  }
}

StateMeta load_state(const std::filesystem::path& file, System& sys) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("state file " + file.string() + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const std::string name = file.string();
  const std::size_t head = sizeof magic + sizeof format_version + sizeof(std::uint64_t);
  if (all.size() < head + sizeof(std::uint64_t) || std::memcmp(all.data(), magic, sizeof magic) != 0)
    throw std::runtime_error("state file " + name + ": not an mdem state file");
  std::uint32_t version;
  std::memcpy(&version, all.data() + sizeof magic, sizeof version);
  if (version != format_version)
    throw std::runtime_error("state file " + name + ": format version " + std::to_string(version) +
                             ", this mdem reads version " + std::to_string(format_version));
  std::uint64_t n;
  std::memcpy(&n, all.data() + sizeof magic + sizeof version, sizeof n);
  if (all.size() != head + n + sizeof(std::uint64_t))
    throw std::runtime_error("state file " + name + ": truncated or padded");
  const std::string body = all.substr(head, n);
  std::uint64_t sum;
  std::memcpy(&sum, all.data() + head + n, sizeof sum);
  if (sum != fnv1a(body.data(), body.size()))
    throw std::runtime_error("state file " + name + ": checksum mismatch (corrupt file)");

  Reader r(body, name);
  sys.cycle = r.pod<std::uint64_t>();
  Particles& p = sys.particles;
  r.vec(p.x); r.vec(p.y); r.vec(p.vx); r.vec(p.vy); r.vec(p.omega); r.vec(p.theta);
  r.vec(p.fx); r.vec(p.fy); r.vec(p.torque); r.vec(p.radius); r.vec(p.inv_mass);
  r.vec(p.inv_inertia); r.vec(p.id); r.vec(p.group); r.vec(p.chain); r.vec(p.tracer);
  r.vec(p.index_of);
  const std::size_t np = p.x.size();
  for (auto sz : {p.y.size(), p.vx.size(), p.vy.size(), p.omega.size(), p.theta.size(), p.radius.size(),
                  p.inv_mass.size(), p.inv_inertia.size(), p.id.size(), p.group.size(), p.chain.size(),
                  p.tracer.size(), p.index_of.size()})
    if (sz != np) r.fail("inconsistent particle arrays");
  for (std::size_t k = 0; k < np; ++k)
    if (p.id[k] >= np || p.index_of[p.id[k]] != k) r.fail("inconsistent particle ids");
  ContactList& cl = sys.contacts;
  cl = ContactList{};
  r.vec(cl.key); r.vec(cl.u_s); r.vec(cl.theta_r);
  if (cl.u_s.size() != cl.key.size() || cl.theta_r.size() != cl.key.size()) r.fail("inconsistent contacts");
  sys.walls.resize(r.pod<std::uint64_t>());
  for (WallSpec& ws : sys.walls) {
    ws.wall = r.pod<Wall>();
    ws.law = r.pod<ContactParams>();
    ws.groups = r.pod<std::uint8_t>();
  }
  sys.wall_contacts.entries.resize(r.pod<std::uint64_t>());
  for (auto& e : sys.wall_contacts.entries) {
    e = {};
    e.wall = r.pod<std::uint32_t>();
    e.id = r.pod<std::uint32_t>();
    e.history = r.pod<ContactHistory>();
    if (e.id >= np || e.wall >= sys.walls.size()) r.fail("inconsistent wall contacts");
    e.particle = p.index_of[e.id];
  }
  sys.membranes.resize(r.pod<std::uint64_t>());
  for (MembraneChain& m : sys.membranes) {
    r.vec(m.ids); r.vec(m.rest);
    m.k_link = r.pod<double>(); m.damping_ratio = r.pod<double>(); m.pressure = r.pod<double>();
    m.inside = r.pod<int>(); m.closed = r.pod<bool>(); m.wall_first = r.pod<int>(); m.wall_last = r.pod<int>();
    m.tension_only = r.pod<bool>();
    m.surface_offset = r.pod<double>();
    m.local_damping = r.pod<double>();
    for (auto id : m.ids) if (id >= np) r.fail("inconsistent membrane ids");
  }
  StateMeta meta;
  const auto nm = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < nm; ++k) {
    std::string key = r.str();
    meta[key] = r.pod<double>();
  }
  sys.invalidate();
  return meta;
}

}  // namespace mdem
