#include "state_io.hpp"

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "mdem/viz/atomic_file.hpp"

namespace mdem {

namespace {

constexpr char magic[8] = {'M', 'D', 'E', 'M', 'S', 'T', 'A', 'T'};
constexpr std::uint32_t format_version = 1;
constexpr char checkpoint_magic[8] = {'M', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t checkpoint_version = 1;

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
  /// Fails unless every byte was read.
  void end() const {
    if (pos_ != d_.size()) fail("unexpected bytes after the end");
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

// The struct's bytes as read back by pod<ContactParams>(), with its padding zeroed (copying the
// struct whole would write whatever the padding holds: the same state, different files).
void put_law(Writer& w, const ContactParams& c) {
  static_assert(std::is_standard_layout_v<ContactParams>);
  struct Bytes {
    char b[sizeof(ContactParams)] = {};
  } out;
  auto put = [&](std::size_t offset, const auto& v) { std::memcpy(out.b + offset, &v, sizeof v); };
  put(offsetof(ContactParams, kn), c.kn);
  put(offsetof(ContactParams, ks), c.ks);
  put(offsetof(ContactParams, kr), c.kr);
  put(offsetof(ContactParams, damping_ratio), c.damping_ratio);
  put(offsetof(ContactParams, eta_r), c.eta_r);
  put(offsetof(ContactParams, mu), c.mu);
  put(offsetof(ContactParams, cohesion), c.cohesion);
  put(offsetof(ContactParams, alpha), c.alpha);
  put(offsetof(ContactParams, moment_cohesion), c.moment_cohesion);
  put(offsetof(ContactParams, lever), c.lever);
  static_assert(sizeof(ContactParams) == 9 * sizeof(double) + 8, "a new ContactParams field: add it above");
  w.pod(out);
}

void write_system(Writer& w, const System& sys) {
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
}

void write_meta(Writer& w, const StateMeta& meta) {
  w.pod<std::uint64_t>(meta.size());
  for (const auto& [k, v] : meta) {
    w.str(k);
    w.pod(v);
  }
}

/// magic, version, body length, body, checksum of the body: written atomically (temp file +
/// fsync + rename), so a reader sees the old file or the whole new one.
void seal(const std::filesystem::path& file, const char (&kind)[8], std::uint32_t version,
          const std::string& body) {
  const std::uint64_t sum = fnv1a(body.data(), body.size());
  const std::uint64_t n = body.size();
  std::string all;
  all.reserve(sizeof kind + sizeof version + sizeof n + body.size() + sizeof sum);
  all.append(kind, sizeof kind);
  all.append(reinterpret_cast<const char*>(&version), sizeof version);
  all.append(reinterpret_cast<const char*>(&n), sizeof n);
  all.append(body);
  all.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  viz::write_text_atomic(file, all);
}

/// The body of a file written by seal(), after checking the magic, version, length and checksum.
std::string unseal(const std::filesystem::path& file, const char (&kind)[8], std::uint32_t want,
                   const char* what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(std::string(what) + " " + file.string() + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const std::string name = std::string(what) + " " + file.string();
  const std::size_t head = sizeof kind + sizeof want + sizeof(std::uint64_t);
  if (all.size() < head + sizeof(std::uint64_t) || std::memcmp(all.data(), kind, sizeof kind) != 0) {
    const bool want_state = std::memcmp(kind, magic, sizeof kind) == 0;
    const bool other = all.size() >= sizeof kind &&
                       std::memcmp(all.data(), want_state ? checkpoint_magic : magic, sizeof kind) == 0;
    throw std::runtime_error(name + (other ? (want_state ? ": a checkpoint, not a state file"
                                                         : ": a state file, not a checkpoint")
                                           : std::string(": not an mdem ") + what));
  }
  std::uint32_t version;
  std::memcpy(&version, all.data() + sizeof kind, sizeof version);
  if (version != want)
    throw std::runtime_error(name + ": format version " + std::to_string(version) +
                             ", this mdem reads version " + std::to_string(want));
  std::uint64_t n;
  std::memcpy(&n, all.data() + sizeof kind + sizeof version, sizeof n);
  if (all.size() - head - sizeof(std::uint64_t) != n)
    throw std::runtime_error(name + ": truncated or padded");
  std::string body = all.substr(head, n);
  std::uint64_t sum;
  std::memcpy(&sum, all.data() + head + n, sizeof sum);
  if (sum != fnv1a(body.data(), body.size()))
    throw std::runtime_error(name + ": checksum mismatch (corrupt file)");
  return body;
}

void read_system(Reader& r, System& sys) {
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
}

StateMeta read_meta(Reader& r) {
  StateMeta meta;
  const auto nm = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < nm; ++k) {
    std::string key = r.str();
    meta[key] = r.pod<double>();
  }
  return meta;
}

}  // namespace

std::string hash_hex(const std::string& text) {
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(fnv1a(text.data(), text.size())));
  return out;
}

void save_state(const std::filesystem::path& file, const System& sys, const StateMeta& meta) {
  Writer w;
  write_system(w, sys);
  write_meta(w, meta);
  seal(file, magic, format_version, w.data());
}

StateMeta load_state(const std::filesystem::path& file, System& sys) {
  const std::string body = unseal(file, magic, format_version, "state file");
  Reader r(body, file.string());
  read_system(r, sys);
  StateMeta meta = read_meta(r);
  sys.invalidate();
  return meta;
}

void save_checkpoint(const std::filesystem::path& file, const System& sys, const StateMeta& meta,
                     const StateLabels& labels) {
  Writer w;
  write_system(w, sys);
  // the candidate pairs as they are and the rebuild bookkeeping: an exact restart
  const ContactList& cl = sys.contacts;
  w.vec(cl.i); w.vec(cl.j); w.pod<std::uint64_t>(cl.n_specimen);
  const System::BuildState b = sys.build_state();
  w.vec(b.x); w.vec(b.y); w.vec(b.wall_x); w.vec(b.wall_y); w.pod(b.growth); w.pod(b.stale);
  write_meta(w, meta);
  w.pod<std::uint64_t>(labels.size());
  for (const auto& [k, v] : labels) {
    w.str(k);
    w.str(v);
  }
  seal(file, checkpoint_magic, checkpoint_version, w.data());
}

Checkpoint load_checkpoint(const std::filesystem::path& file, System& sys) {
  const std::string body = unseal(file, checkpoint_magic, checkpoint_version, "checkpoint");
  Reader r(body, file.string());
  read_system(r, sys);
  ContactList& cl = sys.contacts;
  r.vec(cl.i); r.vec(cl.j);
  cl.n_specimen = r.pod<std::uint64_t>();
  if (cl.i.size() != cl.key.size() || cl.j.size() != cl.key.size() || cl.n_specimen > cl.key.size())
    r.fail("inconsistent contact pairs");
  for (std::size_t c = 0; c < cl.key.size(); ++c)
    if (cl.i[c] >= sys.particles.size() || cl.j[c] >= sys.particles.size() ||
        cl.key[c] != contact_key(sys.particles.id[cl.i[c]], sys.particles.id[cl.j[c]]))
      r.fail("inconsistent contact pairs");
  System::BuildState b;
  r.vec(b.x); r.vec(b.y); r.vec(b.wall_x); r.vec(b.wall_y);
  b.growth = r.pod<double>();
  b.stale = r.pod<bool>();
  Checkpoint ck;
  ck.meta = read_meta(r);
  const auto nl = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < nl; ++k) {
    std::string key = r.str();
    ck.labels[key] = r.str();
  }
  r.end();
  sys.restore_build_state(b);
  return ck;
}

}  // namespace mdem
