// contact_law(), disc_disc_geometry() and rolling_lever() of contact_law.hpp: the one-lane
// instantiation of the law in contact_law-inl.hpp, on the SIMD target that the contact passes use
// (so that disc-wall contacts round like disc-disc ones).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/contact_law.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <hwy/highway.h>

#include "src/contact_law-inl.hpp"

HWY_BEFORE_NAMESPACE();
namespace mdem::HWY_NAMESPACE {

template <LawVariant V>
ContactResult law_one(const LawConstants<OneLane>& k, const ContactGeometry& geometry, ContactHistory& h) {
  const OneLane d;
  const Frame<OneLane> g{hn::Set(d, geometry.nx),      hn::Set(d, geometry.ny),
                         hn::Set(d, geometry.delta),   hn::Set(d, geometry.arm_i),
                         hn::Set(d, geometry.arm_j),   hn::Set(d, geometry.dvx),
                         hn::Set(d, geometry.dvy),     hn::Set(d, geometry.omega_i),
                         hn::Set(d, geometry.omega_j), hn::Sqrt(hn::Set(d, geometry.m_eff)),
                         hn::Set(d, geometry.lever)};
  Vec<OneLane> u_s = hn::Set(d, h.u_s), theta_r = hn::Set(d, h.theta_r);
  const Forces<OneLane> f = law<V>(d, k, g, u_s, theta_r);
  h.u_s = hn::GetLane(u_s);
  h.theta_r = hn::GetLane(theta_r);
  ContactResult r;
  r.fn = hn::GetLane(f.fn);
  r.ft = hn::GetLane(f.ft);
  r.moment = hn::GetLane(f.moment);
  r.torque_i = hn::GetLane(f.torque_i);
  r.torque_j = hn::GetLane(f.torque_j);
  r.en = hn::GetLane(f.en);
  r.touching = hn::AllTrue(d, f.touching);
  r.sliding = hn::AllTrue(d, f.sliding);
  r.rolling_slip = hn::AllTrue(d, f.rolling_slip);
  return r;
}
template <LawVariant V>
ContactResult law_one(const ContactParams& p, const ContactGeometry& geometry, ContactHistory& h, double dt) {
  return law_one<V>(LawConstants<OneLane>(OneLane(), p, dt), geometry, h);
}
void LawsMany(const ContactParams& p, LawVariant v, std::size_t n, const ContactGeometry* g, ContactHistory* h,
              ContactResult* r, double dt) {
  const LawConstants<OneLane> k(OneLane(), p, dt);  // once for all n
  dispatch_variant(v, [&]<LawVariant V>() {
    for (std::size_t q = 0; q < n; ++q) r[q] = law_one<V>(k, g[q], h[q]);
  });
}

// one exported function per variant: contact_law<V>() dispatches straight to its own
ContactResult LawFull(const ContactParams& p, const ContactGeometry& g, ContactHistory& h, double dt) {
  return law_one<LawVariant::full>(p, g, h, dt);
}
ContactResult LawNoRolling(const ContactParams& p, const ContactGeometry& g, ContactHistory& h, double dt) {
  return law_one<LawVariant::no_rolling>(p, g, h, dt);
}
ContactResult LawFrictionless(const ContactParams& p, const ContactGeometry& g, ContactHistory& h, double dt) {
  return law_one<LawVariant::frictionless>(p, g, h, dt);
}

ContactGeometry DiscDiscGeometry(const double* i, const double* j, RollingLever lever, double length) {
  const OneLane d;
  const auto disc = [&](const double* v) {
    return Disc<OneLane>{hn::Set(d, v[0]), hn::Set(d, v[1]), hn::Set(d, v[2]), hn::Set(d, v[3]), hn::Set(d, v[4])};
  };
  const Vec<OneLane> r_i = hn::Set(d, i[5]), r_j = hn::Set(d, j[5]), inv_i = hn::Set(d, i[6]), inv_j = hn::Set(d, j[6]);
  const Frame<OneLane> f = pair_frame(d, disc(i), disc(j), pair_constants(d, r_i, r_j, inv_i, inv_j), lever, length);
  return ContactGeometry{.nx = hn::GetLane(f.nx),
                         .ny = hn::GetLane(f.ny),
                         .delta = hn::GetLane(f.delta),
                         .arm_i = hn::GetLane(f.arm_i),
                         .arm_j = hn::GetLane(f.arm_j),
                         .dvx = hn::GetLane(f.dvx),
                         .dvy = hn::GetLane(f.dvy),
                         .omega_i = hn::GetLane(f.omega_i),
                         .omega_j = hn::GetLane(f.omega_j),
                         .m_eff = hn::GetLane(effective_mass(d, inv_i, inv_j)),
                         .lever = hn::GetLane(f.lever)};
}

double RollingLeverOne(RollingLever lever, double r_i, double r_j, double delta, double length) {
  const OneLane d;
  const Vec<OneLane> ri = hn::Set(d, r_i), rj = hn::Set(d, r_j);
  return hn::GetLane(lever_arm(d, lever, length, ri, rj, effective_radius<OneLane>(ri, rj), hn::Set(d, delta)));
}

}  // namespace mdem::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace mdem {

HWY_EXPORT(LawFull);
HWY_EXPORT(LawNoRolling);
HWY_EXPORT(LawFrictionless);
HWY_EXPORT(LawsMany);
HWY_EXPORT(DiscDiscGeometry);
HWY_EXPORT(RollingLeverOne);

template <>
ContactResult contact_law<LawVariant::full>(const ContactParams& p, const ContactGeometry& g,
                                            ContactHistory& h, double dt) {
  return HWY_DYNAMIC_DISPATCH(LawFull)(p, g, h, dt);
}
template <>
ContactResult contact_law<LawVariant::no_rolling>(const ContactParams& p, const ContactGeometry& g,
                                                  ContactHistory& h, double dt) {
  return HWY_DYNAMIC_DISPATCH(LawNoRolling)(p, g, h, dt);
}
template <>
ContactResult contact_law<LawVariant::frictionless>(const ContactParams& p, const ContactGeometry& g,
                                                    ContactHistory& h, double dt) {
  return HWY_DYNAMIC_DISPATCH(LawFrictionless)(p, g, h, dt);
}

void contact_laws(const ContactParams& p, LawVariant v, std::size_t n, const ContactGeometry* g, ContactHistory* h,
                  ContactResult* r, double dt) {
  if (n > 0) HWY_DYNAMIC_DISPATCH(LawsMany)(p, v, n, g, h, r, dt);
}
double rolling_lever(RollingLever lever, double r_i, double r_j, double delta, double length) {
  return HWY_DYNAMIC_DISPATCH(RollingLeverOne)(lever, r_i, r_j, delta, length);
}

ContactGeometry disc_disc_geometry(double xi, double yi, double vxi, double vyi, double wi, double ri,
                                   double inv_mi, double xj, double yj, double vxj, double vyj,
                                   double wj, double rj, double inv_mj, RollingLever lever,
                                   double rolling_length) {
  const double i[7] = {xi, yi, vxi, vyi, wi, ri, inv_mi}, j[7] = {xj, yj, vxj, vyj, wj, rj, inv_mj};
  return HWY_DYNAMIC_DISPATCH(DiscDiscGeometry)(i, j, lever, rolling_length);
}

}  // namespace mdem
#endif  // HWY_ONCE
