#include "mdem/biaxial/open_run.hpp"

#include <algorithm>
#include <chrono>

#include "mdem/biaxial/failures.hpp"
#include "mdem/format.hpp"

namespace mdem {

OpenMeasures measure_open(const System& sys) {
  require_measured(sys.contacts, "measure_open");
  const Particles& p = sys.particles;
  const ContactList& cl = sys.contacts;
  OpenMeasures m;
  for (const std::uint32_t k : p.index_of) {  // id order
    if (p.inv_mass[k] > 0) {
      const double mass = 1.0 / p.inv_mass[k];
      m.kinetic_energy += 0.5 * mass * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
      m.momentum_x += mass * p.vx[k];
      m.momentum_y += mass * p.vy[k];
      m.angular_momentum += mass * (p.x[k] * p.vy[k] - p.y[k] * p.vx[k]);
    }
    if (p.inv_inertia[k] > 0) {
      const double inertia = 1.0 / p.inv_inertia[k];
      const double rot = 0.5 * inertia * p.omega[k] * p.omega[k];
      m.kinetic_energy += rot;
      m.rotational_energy += rot;
      m.angular_momentum += inertia * p.omega[k];
    }
  }
  std::size_t sliding = 0, rolling = 0;
  for (const std::uint32_t c : cl.contacts_in_key_order()) {
    if (!(cl.state[c] & ContactState::touching)) continue;
    ++m.contacts;
    sliding += (cl.state[c] & ContactState::sliding) ? 1 : 0;
    rolling += (cl.state[c] & ContactState::rolling_slip) ? 1 : 0;
  }
  const auto n = static_cast<double>(p.size());
  const auto nc = static_cast<double>(m.contacts);
  m.coordination = p.size() ? 2.0 * nc / n : 0.0;
  m.sliding_fraction = m.contacts ? static_cast<double>(sliding) / nc : 0.0;
  m.rolling_slip_fraction = m.contacts ? static_cast<double>(rolling) / nc : 0.0;
  return m;
}

void run_open(System& sys, const Scene& sc, CompressionState& s, RunObserver& obs) {
  const std::int64_t cycles = sc.loading.cycles;
  const std::int64_t c_start = s.cycle;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t c = c_start;; ++c) {
    const auto where = [&] { return format(" (cycle %lld)", static_cast<long long>(c)) + obs.failure_note(); };
    compute_forces_checked(sys, "run", where);
    const bool row = c % sc.output.record_every == 0 || c == cycles;
    const bool snap = c == 0 || c == cycles || (sc.output.every > 0 && c % sc.output.every == 0);
    if (row || snap) {
      check_finite(sys, "run", where());
      const OpenRecord r{c, static_cast<double>(c) * sc.time.dt, measure_open(sys)};
      if (row) obs.record_open(sys, r);
      if (snap) obs.snapshot_open(sys, r);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      obs.progress("run", static_cast<double>(c) / static_cast<double>(cycles), static_cast<double>(cycles - c),
                   format("t %.4g s  KE %.4g J/m  contacts %zu", r.time, r.m.kinetic_energy, r.m.contacts),
                   static_cast<double>(c - c_start) / std::max(secs, 1e-9));
    }
    if (c >= cycles) break;
    sys.integrate();
    s.cycle = c + 1;
    obs.after_cycle(sys, s);
  }
  obs.phase_done();
}

}  // namespace mdem
