#include "mdem/viz/state_io.hpp"

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "mdem/biaxial/reference.hpp"
#include "mdem/viz/binary_io.hpp"

namespace mdem {

namespace {

using binary::Reader;
using binary::Writer;
using binary::fnv1a;

constexpr binary::Kind state_kind{"MDEMSTAT", "state file"};
constexpr std::uint32_t format_version = 2;  // 2: ContactParams::rolling_length
constexpr binary::Kind checkpoint_kind{"MDEMCKPT", "checkpoint"};
// 2: ContactParams::rolling_length; 3: the phase's laws, time step and local damping (the
// preparation's phases change them), the preparation's checkpoints
constexpr std::uint32_t checkpoint_version = 3;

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
  put(offsetof(ContactParams, rolling_length), c.rolling_length);
  static_assert(sizeof(ContactParams) == 10 * sizeof(double) + 8, "a new ContactParams field: add it above");
  w.pod(out);
}

// by_key: the contacts in key order, so that a state file does not depend on the order the
// arrays keep them in (a checkpoint keeps that order: it restarts on the arrays as they are)
void write_system(Writer& w, const System& sys, bool by_key) {
  const Particles& p = sys.particles;
  w.pod<std::uint64_t>(sys.cycle);
  w.vec(p.x); w.vec(p.y); w.vec(p.vx); w.vec(p.vy); w.vec(p.omega); w.vec(p.theta);
  w.vec(p.fx); w.vec(p.fy); w.vec(p.torque); w.vec(p.radius); w.vec(p.inv_mass);
  w.vec(p.inv_inertia); w.vec(p.id); w.vec(p.group); w.vec(p.chain); w.vec(p.tracer);
  w.vec(p.index_of);
  const ContactList& cl = sys.contacts;
  if (by_key) {
    const std::vector<std::uint32_t> order = cl.contacts_in_key_order();
    aligned_vector<std::uint64_t> key(order.size());
    aligned_vector<double> u_s(order.size()), theta_r(order.size());
    for (std::size_t q = 0; q < order.size(); ++q) {
      key[q] = cl.key[order[q]];
      u_s[q] = cl.u_s[order[q]];
      theta_r[q] = cl.theta_r[order[q]];
    }
    w.vec(key); w.vec(u_s); w.vec(theta_r);
  } else {
    w.vec(cl.key); w.vec(cl.u_s); w.vec(cl.theta_r);
  }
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
  write_system(w, sys, true);
  write_meta(w, meta);
  binary::write_file(file, state_kind, format_version, w.data());
}

StateMeta load_state(const std::filesystem::path& file, System& sys) {
  const std::string body = binary::read_file(file, state_kind, format_version, {checkpoint_kind});
  Reader r(body, "state file " + file.string());
  read_system(r, sys);
  StateMeta meta = read_meta(r);
  sys.invalidate();
  return meta;
}

void save_checkpoint(const std::filesystem::path& file, const System& sys, const StateMeta& meta,
                     const StateLabels& labels) {
  Writer w;
  write_system(w, sys, false);
  // the candidate pairs as they are and the rebuild bookkeeping: an exact restart
  const ContactList& cl = sys.contacts;
  w.vec(cl.i); w.vec(cl.j); w.pod<std::uint64_t>(cl.n_specimen);
  const System::BuildState b = sys.build_state();
  w.vec(b.x); w.vec(b.y); w.vec(b.wall_x); w.vec(b.wall_y); w.pod(b.growth); w.pod(b.stale);
  // the laws and the step of the phase the system is in (a preparation phase's differ from the
  // scene's compression laws)
  put_law(w, sys.params.specimen);
  put_law(w, sys.params.boundary);
  w.pod(sys.params.dt);
  w.pod(sys.params.local_damping);
  write_meta(w, meta);
  w.pod<std::uint64_t>(labels.size());
  for (const auto& [k, v] : labels) {
    w.str(k);
    w.str(v);
  }
  binary::write_file(file, checkpoint_kind, checkpoint_version, w.data());
}

Checkpoint load_checkpoint(const std::filesystem::path& file, System& sys) {
  const std::string body = binary::read_file(file, checkpoint_kind, checkpoint_version, {state_kind});
  Reader r(body, "state file " + file.string());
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
  sys.params.specimen = r.pod<ContactParams>();
  sys.params.boundary = r.pod<ContactParams>();
  sys.params.dt = r.pod<double>();
  sys.params.local_damping = r.pod<double>();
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

std::filesystem::path reference_cache_dir(const Scene& sc, const std::filesystem::path& out) {
  return sc.run.cache.empty() ? std::filesystem::absolute(out).parent_path() / ".mdem-cache"
                              : std::filesystem::path(sc.run.cache);
}

std::string reference_cache_name(const Scene& sc, const std::string& file_hash) {
  return "reference-" + hash_hex(reference_key(sc) + file_hash) + ".state";
}

}  // namespace mdem
