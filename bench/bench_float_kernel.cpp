// Single against double precision in the force pass (issue 6: "single vs double precision in the
// kernels"). A prototype, not a library kernel: the Table 1 law with rolling (the default variant:
// damping, friction, rolling, mean-radius lever) written once as a template on the arithmetic
// type R and run as R = double and R = float on the same contact list.
//   - the disc state stays double in memory; the centre-to-centre offset, the relative velocity
//     and the radii are formed in double and rounded to R once (so the float version does not
//     lose the positions' absolute magnitude, only the relative quantities' last bits);
//   - the history (u_s, theta_r) stays double and is updated in double from an R increment;
//   - the results are stored as double, as the library's arrays are.
// Counters: the time per pair, and the error of the float results against the double ones:
// err_f the RMS of |f_float - f_double| over the RMS |f| of the touching contacts, err_m the same
// for the torques, and changed_state the contacts whose touching/sliding state differs.
#include <cmath>
#include <cstdint>
#include <random>

#include "bench_common.hpp"

namespace mdem::bench {
namespace {

struct Out {
  aligned_vector<double> u_s, theta_r, fx, fy, ti, tj;
  aligned_vector<std::uint8_t> state;
  explicit Out(const ContactList& cl)
      : u_s(cl.u_s), theta_r(cl.theta_r), fx(cl.size()), fy(cl.size()), ti(cl.size()),
        tj(cl.size()), state(cl.size()) {}
};

template <class R>
void law_pass(const ContactParams& p, const Particles& s, const ContactList& cl, Out& o, double dt_d) {
  const auto n = static_cast<std::ptrdiff_t>(cl.size());
#pragma omp parallel
  {
    const std::uint32_t* __restrict ci = cl.i.data();
    const std::uint32_t* __restrict cj = cl.j.data();
    const double* __restrict x = s.x.data();
    const double* __restrict y = s.y.data();
    const double* __restrict vx = s.vx.data();
    const double* __restrict vy = s.vy.data();
    const double* __restrict w = s.omega.data();
    const double* __restrict rad = s.radius.data();
    const double* __restrict im = s.inv_mass.data();
    double* __restrict us_ = o.u_s.data();
    double* __restrict tr_ = o.theta_r.data();
    double* __restrict fx_ = o.fx.data();
    double* __restrict fy_ = o.fy.data();
    double* __restrict ti_ = o.ti.data();
    double* __restrict tj_ = o.tj.data();
    std::uint8_t* __restrict st_ = o.state.data();
    const R kn = R(p.kn), ks = R(p.ks), kr = R(p.kr), mu = R(p.mu), eta_r = R(p.eta_r);
    const R alpha = R(p.alpha), two_zeta = R(2.0 * p.damping_ratio), dt = R(dt_d);
    const R sqrt_kn = std::sqrt(kn), sqrt_ks = std::sqrt(ks);
    const std::ptrdiff_t nt = omp_get_num_threads(), t = omp_get_thread_num();
    const std::ptrdiff_t chunk = (n + nt - 1) / nt, lo = t * chunk, hi = lo + chunk < n ? lo + chunk : n;
#pragma omp simd
    for (std::ptrdiff_t c = lo; c < hi; ++c) {
      const std::uint32_t a = ci[c], b = cj[c];
      const R ri = R(rad[a]), rj = R(rad[b]);
      const R dx = R(x[b] - x[a]), dy = R(y[b] - y[a]);
      const R dist = std::sqrt(dx * dx + dy * dy);
      const R inv = R(1) / dist;
      const R nx = dx * inv, ny = dy * inv;
      const R delta = ri + rj - dist;
      const R arm_i = ri - R(0.5) * delta, arm_j = rj - R(0.5) * delta;
      const R dvx = R(vx[b] - vx[a]), dvy = R(vy[b] - vy[a]);
      const R wi = R(w[a]), wj = R(w[b]);
      const R imi = R(im[a]), imj = R(im[b]);
      const R m_eff = R(1) / (imi + imj);  // both discs free here
      const bool touching = delta > R(0);
      const R tx = -ny, ty = nx;
      const R vn = dvx * nx + dvy * ny;
      const R vt = dvx * tx + dvy * ty - (wi * arm_i + wj * arm_j);
      const R en = kn * delta;
      const R crit = two_zeta * std::sqrt(m_eff);
      const R cn = crit * sqrt_kn, cs = crit * sqrt_ks;
      R fn = en - cn * vn;
      fn = fn > R(0) ? fn : R(0);
      // shear: the spring in double, its increment in R
      double us = us_[c] + double(vt * dt);
      const R shear_limit = mu * en;
      const R ft_spring = -ks * R(us);
      const bool sliding = std::abs(ft_spring) >= shear_limit;
      const double us_slip = std::copysign(double(shear_limit / ks), us);
      const R ft_stick = ft_spring - cs * vt;
      us = sliding ? us_slip : us;
      const R ft = sliding ? -ks * R(us_slip) : ft_stick;
      // rolling
      const R lever = R(0.5) * (ri + rj);
      const R wr = wi - wj;
      double tr = tr_[c] + double(wr * dt);
      const R moment_limit = alpha * lever * en;
      const R m_spring = -kr * R(tr);
      const bool rslip = std::abs(m_spring) >= moment_limit;
      const double tr_slip = std::copysign(double(moment_limit / kr), tr);
      const R m_stick = m_spring - eta_r * wr;
      tr = rslip ? tr_slip : tr;
      const R mom = rslip ? -kr * R(tr_slip) : m_stick;
      const R fn_o = touching ? fn : R(0), ft_o = touching ? ft : R(0), mo_o = touching ? mom : R(0);
      us_[c] = touching ? us : 0.0;
      tr_[c] = touching ? tr : 0.0;
      fx_[c] = double(fn_o * nx - ft_o * ny);
      fy_[c] = double(fn_o * ny + ft_o * nx);
      ti_[c] = double(-arm_i * ft_o + mo_o);
      tj_[c] = double(-arm_j * ft_o - mo_o);
      st_[c] = static_cast<std::uint8_t>(static_cast<int>(touching) | (static_cast<int>(touching & sliding) << 1));
    }
  }
}

// arg 0: 0 double, 1 float; arg 1 threads
void BM_force_pass_precision(benchmark::State& state) {
  const Prepared* prep = prepared_or_skip(state);
  if (!prep) return;
  const bool single = state.range(0) != 0;
  use_threads(state, static_cast<int>(state.range(1)));
  const SystemParams sp = table1_system(5.0, Kernel::fast);
  // a seeded random velocity field and history so that contacts stick, slide and roll
  Particles parts = prep->particles;
  ContactList cl = prep->contacts;
  std::mt19937_64 rng(20261214);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    parts.vx[k] = 1e-3 * g(rng);
    parts.vy[k] = 1e-3 * g(rng);
    parts.omega[k] = 0.2 * g(rng);
  }
  for (std::size_t c = 0; c < cl.size(); ++c) {
    cl.u_s[c] = 1e-6 * g(rng);
    cl.theta_r[c] = 1e-4 * g(rng);
  }
  Out ref(cl), out(cl);
  law_pass<double>(sp.specimen, parts, cl, ref, sp.dt);
  {
    Out once(cl);
    law_pass<float>(sp.specimen, parts, cl, once, sp.dt);
    double df = 0, f2 = 0, dm = 0, m2 = 0, changed = 0;
    for (std::size_t c = 0; c < cl.size(); ++c) {
      changed += ref.state[c] != once.state[c] ? 1 : 0;
      if (!(ref.state[c] & 1)) continue;
      df += std::pow(once.fx[c] - ref.fx[c], 2) + std::pow(once.fy[c] - ref.fy[c], 2);
      f2 += ref.fx[c] * ref.fx[c] + ref.fy[c] * ref.fy[c];
      dm += std::pow(once.ti[c] - ref.ti[c], 2) + std::pow(once.tj[c] - ref.tj[c], 2);
      m2 += ref.ti[c] * ref.ti[c] + ref.tj[c] * ref.tj[c];
    }
    state.counters["err_f"] = std::sqrt(df / f2);
    state.counters["err_m"] = std::sqrt(dm / m2);
    state.counters["changed_state"] = changed;
  }
  for (auto _ : state) {
    if (single) law_pass<float>(sp.specimen, parts, cl, out, sp.dt);
    else law_pass<double>(sp.specimen, parts, cl, out, sp.dt);
    benchmark::DoNotOptimize(out.fx.data());
    benchmark::ClobberMemory();
  }
  contact_counters(state, *prep);
}
BENCHMARK(BM_force_pass_precision)
    ->ArgNames({"float", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->UseRealTime()->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
