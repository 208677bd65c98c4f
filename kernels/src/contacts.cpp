// The contact list and the contact-wise passes: the law of contact_law-inl.hpp over the contact
// arrays, full SIMD vectors for the fast pass and one lane for the reference pass, on the target
// that runtime dispatch picks for this CPU.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "src/contacts.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep

#include <type_traits>

#include <hwy/highway.h>

#include "src/contact_law-inl.hpp"
#include "src/leapfrog-inl.hpp"

#include "mdem/contacts.hpp"

HWY_BEFORE_NAMESPACE();
namespace mdem::HWY_NAMESPACE {
namespace {

/// The values of `field` at the discs cl_side[c, c + lanes) refers to: gathered for a vector,
/// loaded for one lane (the same values).
template <class D>
HWY_INLINE Vec<D> load_side(D d, const aligned_vector<double>& field, const std::uint32_t* side, std::size_t c) {
  if constexpr (hn::MaxLanes(D()) == 1) {
    return hn::LoadU(d, field.data() + side[c]);
  } else {
    const auto q = hn::BitCast(hn::Rebind<std::int64_t, D>(),
                               hn::PromoteTo(hn::Rebind<std::uint64_t, D>(),
                                             hn::LoadU(hn::Rebind<std::uint32_t, D>(), side + c)));
    return hn::GatherIndex(d, field.data(), q);
  }
}

/// The discs side[c, c + lanes) refers to, for loading their values: when they lie within one
/// vector's width from the first of them (the contacts are sorted by disc i in each group of the
/// thread layout, so a block's discs i mostly do: 72 % of the biaxial specimen's blocks of eight),
/// `base` and each lane's offset from it, so that a field's values are one load and a
/// permutation; when they lie within two vectors' width (another 24 % on AVX-512), two loads and
/// a two-source permutation (wide_window()); else a gather (the same values every way).
template <class D>
struct Side {
  const std::uint32_t* side;
  std::size_t c;
  std::uint8_t window;  // 0: gathered; 1: within one vector's width of base; 2: within two
  std::size_t base;
  decltype(hn::IndicesFromVec(D(), hn::Zero(hn::Rebind<std::int64_t, D>()))) offset;  // window 1
  Vec<hn::Rebind<std::int64_t, D>> wide_offset, wide_second;  // window 2: wide_indices()
};

// The two-vector window, where the target has a two-source permutation: AVX-512's of sixteen
// doubles, AVX2's of eight floats twice and a blend.
template <class D>
constexpr bool wide_window() {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  return hn::MaxLanes(D()) == 8;
#elif HWY_TARGET == HWY_AVX2
  return hn::MaxLanes(D()) == 4;
#else
  return false;
#endif
}
/// Side::wide_offset and wide_second from each lane's offset from base (0 to 2 lanes - 1):
/// AVX-512 the offsets themselves; AVX2 the 32-bit halves of each lane's place in its vector (a
/// permutation of eight floats) and all ones where that vector is the second.
template <class D>
HWY_INLINE void wide_indices(Side<D>& s, Vec<hn::Rebind<std::int64_t, D>> offset) {
#if HWY_TARGET == HWY_AVX2
  const hn::Rebind<std::int64_t, D> di64;
  const auto twice = hn::ShiftLeft<1>(hn::And(offset, hn::Set(di64, 3)));  // 2 (offset mod 4)
  s.wide_offset = hn::Add(hn::Add(twice, hn::ShiftLeft<32>(twice)), hn::Set(di64, std::int64_t{1} << 32));
  s.wide_second = hn::VecFromMask(di64, hn::Gt(offset, hn::Set(di64, 3)));
#else
  s.wide_offset = offset;
#endif
}
/// The lanes' values from the window's two vectors.
template <class D>
HWY_INLINE Vec<D> wide_lookup([[maybe_unused]] D d, Vec<D> first, Vec<D> second, const Side<D>& s) {
  Vec<D> r = first;
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  if constexpr (wide_window<D>()) r.raw = _mm512_permutex2var_pd(first.raw, s.wide_offset.raw, second.raw);
#elif HWY_TARGET == HWY_AVX2
  if constexpr (wide_window<D>()) {
    const __m256 a = _mm256_permutevar8x32_ps(_mm256_castpd_ps(first.raw), s.wide_offset.raw);
    const __m256 b = _mm256_permutevar8x32_ps(_mm256_castpd_ps(second.raw), s.wide_offset.raw);
    r.raw = _mm256_blendv_pd(_mm256_castps_pd(a), _mm256_castps_pd(b), _mm256_castsi256_pd(s.wide_second.raw));
  }
#endif
  return r;
}

template <class D>
HWY_INLINE Side<D> side_of(D d, const std::uint32_t* side, std::size_t c, std::size_t n) {
  Side<D> r{side, c, 0, 0, {}, {}, {}};
  if constexpr (hn::MaxLanes(D()) > 1) {
    const hn::Rebind<std::uint32_t, D> du32;
    const hn::Rebind<std::int64_t, D> di64;
    // the window's base is the first lane's disc (the least when the block is sorted): every
    // lane's offset from it, unsigned, below the window's width puts them all in the window
    const std::uint32_t lo = side[c];
    const auto off32 = hn::Sub(hn::LoadU(du32, side + c), hn::Set(du32, lo));
    const std::size_t lanes = hn::Lanes(d);
    const auto within = [&](std::size_t width) {
      return hn::AllTrue(du32, hn::Lt(off32, hn::Set(du32, static_cast<std::uint32_t>(width))));
    };
    const auto off = [&] { return hn::BitCast(di64, hn::PromoteTo(hn::Rebind<std::uint64_t, D>(), off32)); };
    if (std::size_t{lo} + lanes <= n && within(lanes)) {
      r.window = 1;
      r.base = lo;
      r.offset = hn::IndicesFromVec(d, off());
    } else if constexpr (wide_window<D>()) {
      if (std::size_t{lo} + 2 * lanes <= n && within(2 * lanes)) {
        r.window = 2;
        r.base = lo;
        wide_indices(r, off());
      }
    }
  }
  return r;
}
template <class D>
HWY_INLINE Vec<D> load_at(D d, const aligned_vector<double>& field, const Side<D>& s) {
  if constexpr (hn::MaxLanes(D()) > 1) {
    if (s.window == 1) return hn::TableLookupLanes(hn::LoadU(d, field.data() + s.base), s.offset);
    if constexpr (wide_window<D>()) {
      if (s.window == 2)
        return wide_lookup(d, hn::LoadU(d, field.data() + s.base), hn::LoadU(d, field.data() + s.base + hn::Lanes(d)), s);
    }
  }
  return load_side(d, field, s.side, s.c);
}

/// The motion of the discs side[c, c + lanes) refers to, their places already loaded.
template <class D>
HWY_INLINE Disc<D> load_motion(D d, const Particles& s, const Side<D>& side, Vec<D> x, Vec<D> y) {
  return {x, y, load_at(d, s.vx, side), load_at(d, s.vy, side), load_at(d, s.omega, side)};
}

/// The pair constants of contacts [c, c + lanes) from their discs' radii and masses.
template <class D>
HWY_INLINE PairConstants<D> compute_constants(D d, const Particles& s, const ContactList& cl, std::size_t c) {
  return pair_constants(d, load_side(d, s.radius, cl.i.data(), c), load_side(d, s.radius, cl.j.data(), c),
                        load_side(d, s.inv_mass, cl.i.data(), c), load_side(d, s.inv_mass, cl.j.data(), c));
}

/// The same, as the contact list keeps them.
template <class D>
HWY_INLINE PairConstants<D> load_constants(D d, const ContactList& cl, std::size_t c) {
  return {hn::LoadU(d, cl.pair_r_i.data() + c), hn::LoadU(d, cl.pair_r_j.data() + c),
          hn::LoadU(d, cl.pair_r_eff.data() + c), hn::LoadU(d, cl.pair_root_m.data() + c)};
}

/// Contacts [begin, end): their pair constants computed and kept (vectors, then one lane).
template <class D>
void constants_pass(D d, const Particles& s, ContactList& cl, std::size_t begin, std::size_t end) {
  const auto store = [&](auto dd, std::size_t c) {
    const auto k = compute_constants(dd, s, cl, c);
    hn::StoreU(k.r_i, dd, cl.pair_r_i.data() + c);
    hn::StoreU(k.r_j, dd, cl.pair_r_j.data() + c);
    hn::StoreU(k.r_eff, dd, cl.pair_r_eff.data() + c);
    hn::StoreU(k.root_m, dd, cl.pair_root_m.data() + c);
  };
  std::size_t c = begin;
  for (; c + hn::Lanes(d) <= end; c += hn::Lanes(d)) store(d, c);
  for (; c < end; ++c) store(OneLane(), c);
}

/// The contacts [c, c + lanes) of cl: the discs' state, the law, the results stored. Kept: the
/// pair constants from the contact list (the fast pass), or computed from the discs (the reference).
template <LawVariant V, bool Kept, Store S, class D>
HWY_INLINE void contact_block(D d, const LawConstants<D>& k, RollingLever lever, double length,
                              const Particles& s, ContactList& cl, std::size_t c) {
  const PairConstants<D> pc = Kept ? load_constants(d, cl, c) : compute_constants(d, s, cl, c);
  const std::uint32_t *side_i = cl.i.data(), *side_j = cl.j.data();
  // the discs j, spread along the curve, lie within a vector's width in 1 % of the blocks: gathered
  const Side<D> si = side_of(d, side_i, c, s.size()), sj{side_j, c, 0, 0, {}, {}, {}};
  const Vec<D> xi = load_at(d, s.x, si), yi = load_at(d, s.y, si);
  const Vec<D> xj = load_at(d, s.x, sj), yj = load_at(d, s.y, sj);
  if constexpr (S == Store::forces) {
    // Every contact of the block open: what the law gives an open contact, without the law (no
    // force, no torque, springs forgotten). Only the sign of a zero force can differ from the
    // law's (0 n_x - 0 n_y), and the gather only adds these to sums that start at +0, where a
    // zero of either sign changes no bit. Store::all stores the law's own zeros.
    if (hn::AllFalse(d, hn::Gt(pair_reach<D>(xi, yi, xj, yj, pc.r_i, pc.r_j).delta, hn::Zero(d)))) {
      const Vec<D> zero = hn::Zero(d);
      hn::StoreU(zero, d, cl.u_s.data() + c);
      hn::StoreU(zero, d, cl.theta_r.data() + c);
      double* r4 = cl.result4.data() + 4 * c;
      for (std::size_t q = 0; q < 4; ++q) hn::StoreU(zero, d, r4 + q * hn::Lanes(d));
      return;
    }
  }
  const Frame<D> g =
      pair_frame(d, load_motion(d, s, si, xi, yi), load_motion(d, s, sj, xj, yj), pc, lever, length);
  Vec<D> u_s = hn::LoadU(d, cl.u_s.data() + c), theta_r = hn::LoadU(d, cl.theta_r.data() + c);
  const Forces<D> f = law<V>(d, k, g, u_s, theta_r);
  hn::StoreU(u_s, d, cl.u_s.data() + c);
  hn::StoreU(theta_r, d, cl.theta_r.data() + c);
  // force on j: N n + T t, t = (-n_y, n_x)
  const Vec<D> fx = hn::MulSub(f.fn, g.nx, hn::Mul(f.ft, g.ny)), fy = hn::MulAdd(f.fn, g.ny, hn::Mul(f.ft, g.nx));
  hn::StoreInterleaved4(fx, fy, f.torque_i, f.torque_j, d, cl.result4.data() + 4 * c);
  if constexpr (S == Store::forces) return;
  hn::StoreU(fx, d, cl.fx.data() + c);
  hn::StoreU(fy, d, cl.fy.data() + c);
  hn::StoreInterleaved2(f.torque_i, f.torque_j, d, cl.torque.data() + 2 * c);
  hn::StoreU(f.fn, d, cl.fn.data() + c);
  hn::StoreU(f.ft, d, cl.ft.data() + c);
  hn::StoreU(f.moment, d, cl.moment.data() + c);
  const hn::Rebind<std::uint64_t, D> du64;
  const auto bit = [&](Mask<D> m, std::uint64_t value) {
    return hn::IfThenElseZero(hn::RebindMask(du64, m), hn::Set(du64, value));
  };
  const auto state = hn::Or(hn::Or(bit(f.touching, ContactState::touching), bit(f.sliding, ContactState::sliding)),
                            bit(f.rolling_slip, ContactState::rolling_slip));
  const hn::Rebind<std::uint8_t, D> du8;
  hn::StoreU(hn::TruncateTo(du8, state), du8, cl.state.data() + c);
}

/// Asks for the lines of the motion (x, y, vx, vy, omega) of the discs j[0, n): a hint, no value
/// changes.
HWY_INLINE void prefetch_motion(const Particles& s, const std::uint32_t* j, std::size_t n) {
  for (std::size_t l = 0; l < n; ++l) {
    for (const aligned_vector<double>* field : {&s.x, &s.y, &s.vx, &s.vy, &s.omega})
      __builtin_prefetch(field->data() + j[l]);
  }
}

/// Contacts [begin, end) in blocks of d's lanes, the rest one by one (the same bits). With
/// `prefetch`, each block first asks for the motion of the discs j of the block
/// prefetch_blocks_ahead further on: gathered, they are the pass's only loads no hardware
/// prefetcher foresees.
template <LawVariant V, bool Kept, Store S, class D>
void contact_pass(D d, const ContactParams& p, const Particles& s, ContactList& cl, std::size_t begin,
                  std::size_t end, double dt, bool prefetch = false) {
  constexpr std::size_t prefetch_blocks_ahead = 8;  // BM_system_step_scaled at 1M discs: 4 to 32 within 3 %
  const LawConstants<D> k(d, p, dt);
  const std::size_t lanes = hn::Lanes(d);
  std::size_t c = begin;
  if (prefetch && hn::MaxLanes(D()) > 1) {
    const std::size_t ahead = prefetch_blocks_ahead * lanes;
    for (; c + ahead + lanes <= end; c += lanes) {
      prefetch_motion(s, cl.j.data() + c + ahead, lanes);
      contact_block<V, Kept, S>(d, k, p.lever, p.rolling_length, s, cl, c);
    }
  }
  for (; c + lanes <= end; c += lanes) contact_block<V, Kept, S>(d, k, p.lever, p.rolling_length, s, cl, c);
  if constexpr (hn::MaxLanes(D()) > 1) {
    const OneLane d1;
    const LawConstants<OneLane> k1(d1, p, dt);
    for (; c < end; ++c) contact_block<V, Kept, S>(d1, k1, p.lever, p.rolling_length, s, cl, c);
  }
}

/// The (fx, fy, torque on the slot's disc) of a slot's lanes from cl.result4: at[l] the place of
/// lane l's record (4 c; the zero record after the last contact's for a padded lane), side the
/// lanes whose disc is the contact's j. On AVX-512 and AVX2 the lanes' 32-byte records loaded and
/// transposed, else gathered: the values of fx[c], fy[c], torque[2 c + side].
template <class D>
struct EntryForces {
  Vec<D> fx, fy, tq;
};
template <class D>
HWY_INLINE EntryForces<D> load_entries(D d, const double* r4, const std::uint32_t* at, Mask<D> side) {
  [[maybe_unused]] constexpr std::size_t N = hn::MaxLanes(D());
#if HWY_TARGET == HWY_AVX2 || HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  if constexpr (N == 4 || N == 8) {
    __m256d a[N];  // the lanes' records: fx, fy, torque_i, torque_j
    for (std::size_t l = 0; l < N; ++l) a[l] = _mm256_load_pd(r4 + at[l]);
    EntryForces<D> r;
    Vec<D> ti, tj;
    if constexpr (N == 8) {
#if HWY_TARGET != HWY_AVX2
      // b_l: records l and l + 4; unpacked: (fx, fx, ti, ti | ...) and (fy, fy, tj, tj | ...)
      __m512d b[4];
      for (std::size_t l = 0; l < 4; ++l) b[l] = _mm512_insertf64x4(_mm512_castpd256_pd512(a[l]), a[l + 4], 1);
      const __m512d t0 = _mm512_unpacklo_pd(b[0], b[1]), t1 = _mm512_unpackhi_pd(b[0], b[1]);
      const __m512d t2 = _mm512_unpacklo_pd(b[2], b[3]), t3 = _mm512_unpackhi_pd(b[2], b[3]);
      const __m512i first = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
      const __m512i second = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
      r.fx.raw = _mm512_permutex2var_pd(t0, first, t2);
      r.fy.raw = _mm512_permutex2var_pd(t1, first, t3);
      ti.raw = _mm512_permutex2var_pd(t0, second, t2);
      tj.raw = _mm512_permutex2var_pd(t1, second, t3);
#endif
    } else {
      const __m256d t0 = _mm256_unpacklo_pd(a[0], a[1]), t1 = _mm256_unpackhi_pd(a[0], a[1]);
      const __m256d t2 = _mm256_unpacklo_pd(a[2], a[3]), t3 = _mm256_unpackhi_pd(a[2], a[3]);
      r.fx.raw = _mm256_permute2f128_pd(t0, t2, 0x20);
      r.fy.raw = _mm256_permute2f128_pd(t1, t3, 0x20);
      ti.raw = _mm256_permute2f128_pd(t0, t2, 0x31);
      tj.raw = _mm256_permute2f128_pd(t1, t3, 0x31);
    }
    r.tq = hn::IfThenElse(side, tj, ti);
    return r;
  }
#endif
  const auto q = hn::BitCast(hn::Rebind<std::int64_t, D>(),
                             hn::PromoteTo(hn::Rebind<std::uint64_t, D>(), hn::LoadU(hn::Rebind<std::uint32_t, D>(), at)));
  return {hn::GatherIndex(d, r4, q), hn::GatherIndex(d, r4 + 1, q),
          hn::IfThenElse(side, hn::GatherIndex(d, r4 + 3, q), hn::GatherIndex(d, r4 + 2, q))};
}

/// The gather's sums into the discs' arrays fx, fy, torque: a full vector stored, a vector that
/// runs past the last disc or holds discs `hold` names stored lane by lane (not those discs).
struct StoreSums {
  const std::uint8_t* hold;
  template <class D>
  HWY_INLINE void operator()(D d, Particles& p, std::size_t k0, const leapfrog_detail::LaneForces<D>& f) const {
    const std::size_t lanes = hn::Lanes(d), np = p.size();
    if (k0 + lanes <= np && !hold) {
      hn::StoreU(f.fx, d, p.fx.data() + k0);
      hn::StoreU(f.fy, d, p.fy.data() + k0);
      hn::StoreU(f.torque, d, p.torque.data() + k0);
      return;
    }
    // not the discs held (another thread gathers them)
    const Mask<D> in = leapfrog_detail::free_lanes(d, hold, k0, np);
    hn::BlendedStore(f.fx, in, d, p.fx.data() + k0);
    hn::BlendedStore(f.fy, in, d, p.fy.data() + k0);
    hn::BlendedStore(f.torque, in, d, p.torque.data() + k0);
  }
};

/// The vectors the gather runs on: the widest of at most gather_lanes doubles (one slice's discs).
using GatherTag = std::conditional_t<(hn::MaxLanes(hn::ScalableTag<double>()) <= ContactList::gather_lanes),
                                     hn::ScalableTag<double>, hn::CappedTag<double, ContactList::gather_lanes>>;

/// The gather's sums not stored but spent at once: the discs' leapfrog step under them (those
/// not held, leapfrog-inl.hpp), the running maximum of their squared distance from the scope's
/// reference places (or of their squared speed) kept per lane (far) and reduced once by
/// distance(). A vector that runs past the last disc steps lane by lane, as leapfrog_block's
/// tail does (the same bits).
template <bool Damped>
struct StepSums {
  double dt, gamma;
  const LeapfrogScope& scope;
  Vec<GatherTag> far = hn::Zero(GatherTag());
  double far_tail = 0.0;
  HWY_INLINE void operator()(GatherTag d, Particles& p, std::size_t k0, const leapfrog_detail::LaneForces<GatherTag>& f) {
    const std::size_t lanes = hn::Lanes(d), np = p.size();
    if (k0 + lanes <= np) {
      far = leapfrog_detail::step_lanes<Damped>(d, p, k0, f, hn::Set(d, dt), hn::Set(d, gamma), scope, far);
      return;
    }
    HWY_ALIGN double fx[ContactList::gather_lanes], fy[ContactList::gather_lanes], tq[ContactList::gather_lanes];
    hn::Store(f.fx, d, fx);
    hn::Store(f.fy, d, fy);
    hn::Store(f.torque, d, tq);
    const OneLane d1;
    for (std::size_t k = k0; k < np; ++k) {
      const leapfrog_detail::LaneForces<OneLane> one{hn::Set(d1, fx[k - k0]), hn::Set(d1, fy[k - k0]),
                                                     hn::Set(d1, tq[k - k0])};
      const Vec<OneLane> d2 = leapfrog_detail::step_lanes<Damped>(d1, p, k, one, hn::Set(d1, dt), hn::Set(d1, gamma),
                                                                  scope, hn::Zero(d1));
      far_tail = std::max(far_tail, hn::GetLane(d2));
    }
  }
  /// The largest squared distance (m^2) of a disc moved (or squared speed, m^2/s^2).
  [[nodiscard]] double distance() const { return std::max(hn::GetLane(hn::MaxOfLanes(GatherTag(), far)), far_tail); }
};

/// The gather of slices [s0, s1): per disc the sum of +-(fx, fy) and the torque of its entries,
/// slot by slot (a lane per disc; a padded slot adds the zero record's +0, which changes no sum:
/// one that starts at +0 is never -0), so each disc adds its contacts in the order of its CSR
/// entries: the bits of the scalar loop
///   fx = 0; for each entry: fx += (is_j ? 1 : -1) * cl.fx[c]; tq += cl.torque[entry].
/// The force on disc i is the contact's with its sign bit flipped, what the product by -1 gives.
/// Each vector of sums goes to `sink` (StoreSums or StepSums).
/// Prefetch: each slot first asks for the records of the slot prefetch_slots_ahead further on in
/// slice_entry (a hint, no value changes).
template <bool Prefetch, class D, class Sink>
void gather_slices(D d, Particles& p, const ContactList& cl, std::size_t s0, std::size_t s1, Sink& sink) {
  constexpr std::size_t L = ContactList::gather_lanes;
  constexpr std::size_t prefetch_slots_ahead = 32;  // BM_system_step_scaled at 1M discs: 16 to 64 within 2 %
  const std::size_t lanes = hn::Lanes(d), np = p.size(), entries = cl.slice_entry.size();
  const Vec<D> zero = hn::Zero(d), flip_sign = hn::Set(d, -0.0);
  const double* r4 = cl.result4.data();
  for (std::size_t s = s0; s < s1; ++s) {
    const std::uint32_t* slots = cl.slice_entry.data() + cl.slice_start[s];
    const std::uint8_t* sides = cl.slice_side.data() + cl.slice_start[s] / L;
    const std::uint32_t width = cl.slice_width(s);
    for (std::size_t g = 0; g < L; g += lanes) {
      const std::size_t k0 = L * s + g;
      if (k0 >= np) break;
      Vec<D> fx = zero, fy = zero, tq = zero;
      for (std::uint32_t u = 0; u < width; ++u) {
        if constexpr (Prefetch) {
          // by index, not by pointer: the place ahead may lie past the last slice
          const std::size_t at = cl.slice_start[s] + L * (u + prefetch_slots_ahead) + g;
          if (at + lanes <= entries)
            for (std::size_t l = 0; l < lanes; ++l) __builtin_prefetch(r4 + cl.slice_entry[at + l]);
        }
        const auto bits = static_cast<std::uint8_t>(sides[u] >> g);
        const Mask<D> is_j = hn::LoadMaskBits(d, &bits);
        const Vec<D> flip = hn::IfThenZeroElse(is_j, flip_sign);
        const EntryForces<D> f = load_entries(d, r4, slots + L * u + g, is_j);
        fx = hn::Add(fx, hn::Xor(f.fx, flip));
        fy = hn::Add(fy, hn::Xor(f.fy, flip));
        tq = hn::Add(tq, f.tq);
      }
      sink(d, p, k0, leapfrog_detail::LaneForces<D>{fx, fy, tq});
    }
  }
}

/// gather_slices() on GatherTag's vectors.
template <class Sink>
void gather_slices_with(Particles& p, const ContactList& cl, std::size_t s0, std::size_t s1, bool prefetch, Sink& sink) {
  if (prefetch) gather_slices<true>(GatherTag(), p, cl, s0, s1, sink);
  else gather_slices<false>(GatherTag(), p, cl, s0, s1, sink);
}

}  // namespace

void GatherSlices(Particles& p, const ContactList& cl, std::size_t s0, std::size_t s1, const std::uint8_t* hold,
                  bool prefetch) {
  StoreSums sink{hold};
  gather_slices_with(p, cl, s0, s1, prefetch, sink);
}

double GatherStepSlices(Particles& p, const ContactList& cl, std::size_t s0, std::size_t s1, double dt, double gamma,
                        const LeapfrogScope& scope, bool prefetch) {
  if (gamma > 0.0) {
    StepSums<true> sink{dt, gamma, scope};
    gather_slices_with(p, cl, s0, s1, prefetch, sink);
    return sink.distance();
  }
  StepSums<false> sink{dt, 0.0, scope};
  gather_slices_with(p, cl, s0, s1, prefetch, sink);
  return sink.distance();
}

void FastPass(const ContactParams& p, LawVariant v, const Particles& s, ContactList& cl,
              std::size_t begin, std::size_t end, double dt, Store store, bool prefetch) {
  const hn::ScalableTag<double> d;
  dispatch_variant(v, [&]<LawVariant V>() {
    if (store == Store::all) contact_pass<V, true, Store::all>(d, p, s, cl, begin, end, dt, prefetch);
    else contact_pass<V, true, Store::forces>(d, p, s, cl, begin, end, dt, prefetch);
  });
}

void ConstantsPass(const Particles& s, ContactList& cl, std::size_t begin, std::size_t end) {
  constants_pass(hn::ScalableTag<double>(), s, cl, begin, end);
}

void ReferencePass(const ContactParams& p, LawVariant v, const Particles& s, ContactList& cl,
                   std::size_t begin, std::size_t end, double dt) {
  dispatch_variant(v, [&]<LawVariant V>() { contact_pass<V, false, Store::all>(OneLane(), p, s, cl, begin, end, dt); });
}

}  // namespace mdem::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <omp.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "mdem/threading.hpp"

namespace mdem {

HWY_EXPORT(FastPass);
HWY_EXPORT(ReferencePass);
HWY_EXPORT(ConstantsPass);
HWY_EXPORT(GatherSlices);
HWY_EXPORT(GatherStepSlices);

bool use_simd_target(const std::string& name, std::string& choices) {
  if (name.empty()) {
    hwy::SetSupportedTargetsForTest(0);
    return true;
  }
  choices.clear();
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) {
    choices += std::string(choices.empty() ? "" : ", ") + hwy::TargetName(t);
    if (name == hwy::TargetName(t)) {
      hwy::SetSupportedTargetsForTest(t);
      return true;
    }
  }
  return false;
}

namespace {
Prefetch prefetch_choice = Prefetch::automatic;
}

void use_prefetch(Prefetch choice) { prefetch_choice = choice; }

PrefetchPlan prefetch_plan(std::size_t discs, std::size_t contacts) {
  switch (prefetch_choice) {
    case Prefetch::never: return {false, false};
    case Prefetch::always: return {true, true};
    case Prefetch::automatic: break;
  }
  return {discs >= prefetch_discs_from, contacts >= prefetch_records_from};
}

const char* simd_target() {
  // the dispatch's choice: the best (lowest) bit of the targets both compiled and supported
  const std::int64_t targets = hwy::SupportedTargets() & HWY_TARGETS;
  return hwy::TargetName(targets & -targets);
}

namespace {
// The contacts in increasing key order without a comparison sort: a counting sort by the lower id,
// then an insertion sort by the higher id inside each lower id's bucket (a few contacts each).
// Keys are unique, so the order is the one std::sort would give.
void sort_by_key(const aligned_vector<std::uint64_t>& key, std::vector<std::uint32_t>& order) {
  const std::size_t n = key.size();
  std::uint32_t max_lo = 0;
  for (const std::uint64_t k : key) max_lo = std::max(max_lo, static_cast<std::uint32_t>(k >> 32));
  std::vector<std::uint32_t> start(n ? std::size_t{max_lo} + 2 : 1, 0);
  for (const std::uint64_t k : key) ++start[(k >> 32) + 1];
  for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  fit(order, n);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t c = 0; c < n; ++c) order[fill[key[c] >> 32]++] = static_cast<std::uint32_t>(c);
  for (std::size_t b = 0; b + 1 < start.size(); ++b)
    for (std::uint32_t u = start[b] + 1; u < start[b + 1]; ++u) {
      const std::uint32_t c = order[u];
      std::uint32_t v = u;
      for (; v > start[b] && key[order[v - 1]] > key[c]; --v) order[v] = order[v - 1];
      order[v] = c;
    }
}

// True if order lists every contact once in strictly increasing key order (distinct keys at
// in-range indices make it a permutation).
bool is_key_order(const aligned_vector<std::uint64_t>& key, const std::vector<std::uint32_t>& order) {
  if (order.size() != key.size()) return false;
  for (std::size_t u = 0; u < order.size(); ++u) {
    if (order[u] >= key.size()) return false;
    if (u > 0 && !(key[order[u - 1]] < key[order[u]])) return false;
  }
  return true;
}
}  // namespace

void ContactList::rebuild(const Particles& p, const std::vector<PairIndex>& pairs, const PairClasses& classes) {
  // the old pairs in key order (key_order is kept by rebuild_gather; the keys have not changed
  // since, only the history has), swapped into the old_ arrays, whose buffers the new pairs take
  old_key.swap(key);
  old_u_s.swap(u_s);
  old_theta_r.swap(theta_r);
  old_key_order.swap(key_order);
  if (!is_key_order(old_key, old_key_order)) sort_by_key(old_key, old_key_order);  // keys set directly

  // new pairs: specimen class first, then boundary class, each in candidate order
  std::size_t n_spec = 0, n = 0;
  std::vector<PairClass> cls(pairs.size());
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    cls[q] = classes.of(p, pairs[q].i, pairs[q].j);
    n_spec += cls[q] == PairClass::specimen ? 1 : 0;
    n += cls[q] != PairClass::excluded ? 1 : 0;
  }
  n_specimen = n_spec;
  fit(i, n);
  fit(j, n);
  fit(key, n);
  std::size_t next_spec = 0, next_bound = n_spec;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    if (cls[q] == PairClass::excluded) continue;
    const std::size_t c = cls[q] == PairClass::specimen ? next_spec++ : next_bound++;
    i[c] = pairs[q].i;
    j[c] = pairs[q].j;
    key[c] = contact_key(p.id[pairs[q].i], p.id[pairs[q].j]);
  }
  refill(u_s, n, 0.0);
  refill(theta_r, n, 0.0);

  // merge: one pass over both key-sorted sequences
  sort_by_key(key, key_order);
  std::size_t a = 0;
  for (const std::uint32_t c : key_order) {
    while (a < old_key_order.size() && old_key[old_key_order[a]] < key[c]) ++a;
    if (a < old_key_order.size() && old_key[old_key_order[a]] == key[c]) {
      u_s[c] = old_u_s[old_key_order[a]];
      theta_r[c] = old_theta_r[old_key_order[a]];
    }
  }

  gather_in_key_order(p);
}

void ContactList::rebuild_gather(const Particles& p) {
  sort_by_key(key, key_order);
  gather_in_key_order(p);
}

void ContactList::gather_in_key_order(const Particles& p) {
  const std::size_t n = size();
  // a record's place (4 c) and the zero record's (4 n) are 32-bit slice entries
  if (n >= (std::size_t{1} << 30)) throw std::length_error("ContactList: more than 2^30 contacts");
  for (auto* v : {&fx, &fy, &fn, &ft, &moment}) refill(*v, n, 0.0);
  refill(torque, 2 * n, 0.0);
  refill(result4, 4 * n + 4, 0.0);  // and the zero record the gather's padded slots read
  refill(state, n, std::uint8_t{0});
  for (auto* v : {&pair_r_i, &pair_r_j, &pair_r_eff, &pair_root_m}) fit(*v, n);
  update_pair_constants(p, 0, n);

  // gather: per disc, its contacts ordered by partner id. Walking the contacts in key order
  // (lower id, then higher id) and filling first every disc's entries as j (partners of lower id,
  // in increasing order), then its entries as i (partners of higher id, in increasing order)
  // leaves each disc's entries sorted without a sort.
  const std::size_t np = p.size();
  refill(gather_start, np + 1, 0u);
  for (std::size_t c = 0; c < n; ++c) {
    ++gather_start[i[c] + 1];
    ++gather_start[j[c] + 1];
  }
  for (std::size_t k = 0; k < np; ++k) gather_start[k + 1] += gather_start[k];
  fit(gather_entry, 2 * n);
  std::vector<std::uint32_t> fill(gather_start.begin(), gather_start.end() - 1);
  for (const std::uint32_t c : key_order) gather_entry[fill[j[c]]++] = (c << 1) | 1u;
  for (const std::uint32_t c : key_order) gather_entry[fill[i[c]]++] = c << 1;

  // the slices: each as wide as its disc of most entries
  const std::size_t ns = (np + gather_lanes - 1) / gather_lanes;
  refill(slice_start, ns + 1, 0u);
  for (std::size_t sl = 0; sl < ns; ++sl) {
    std::uint32_t width = 0;
    for (std::size_t k = gather_lanes * sl; k < std::min(np, gather_lanes * (sl + 1)); ++k)
      width = std::max(width, gather_start[k + 1] - gather_start[k]);
    slice_start[sl + 1] = slice_start[sl] + gather_lanes * width;
  }
  const auto zero_record = static_cast<std::uint32_t>(4 * n);
  fit(slice_entry, slice_start[ns]);
  fit(slice_side, slice_start[ns] / gather_lanes);
  std::uint32_t* out = slice_entry.data();  // slot by slot, written in order
  std::uint8_t* side = slice_side.data();
  for (std::size_t sl = 0; sl < ns; ++sl)
    for (std::uint32_t u = 0; u < slice_width(sl); ++u) {
      std::uint8_t bits = 0;
      for (std::uint32_t l = 0; l < gather_lanes; ++l) {
        const std::size_t k = gather_lanes * sl + l;
        const bool listed = k < np && u < gather_start[k + 1] - gather_start[k];
        const std::uint32_t entry = listed ? gather_entry[gather_start[k] + u] : 1u;  // padded: +0
        *out++ = listed ? 4 * (entry >> 1) : zero_record;
        bits = static_cast<std::uint8_t>(bits | ((entry & 1u) << l));
      }
      *side++ = bits;
    }
}

void ContactList::update_pair_constants(const Particles& p, std::size_t begin, std::size_t end) {
  if (begin < end) HWY_DYNAMIC_DISPATCH(ConstantsPass)(p, *this, begin, end);
}

void ContactList::copy_results_for_gather() {
  refill(result4, 4 * size() + 4, 0.0);
  for (std::size_t c = 0; c < size(); ++c) {
    result4[4 * c] = fx[c];
    result4[4 * c + 1] = fy[c];
    result4[4 * c + 2] = torque[2 * c];
    result4[4 * c + 3] = torque[2 * c + 1];
  }
}

std::vector<std::uint32_t> ContactList::contacts_in_key_order() const {
  std::vector<std::uint32_t> order;
  if (key.empty()) {  // set up by hand without keys: the arrays' order
    order.resize(size());
    std::iota(order.begin(), order.end(), 0u);
    return order;
  }
  if (is_key_order(key, key_order)) return key_order;
  sort_by_key(key, order);
  return order;
}

std::size_t ContactList::touching_count(std::size_t begin, std::size_t end) const {
  std::size_t n = 0;
  for (std::size_t c = begin; c < end; ++c) n += (state[c] & ContactState::touching) ? 1 : 0;
  return n;
}

void pair_forces_block(const ContactParams& p, LawVariant v, const Particles& parts, ContactList& cl,
                       std::size_t begin, std::size_t end, double dt, Kernel kernel, Store store) {
  if (begin >= end) return;
  if (kernel == Kernel::reference) HWY_DYNAMIC_DISPATCH(ReferencePass)(p, v, parts, cl, begin, end, dt);
  else
    HWY_DYNAMIC_DISPATCH(FastPass)(p, v, parts, cl, begin, end, dt, store,
                                   prefetch_plan(parts.size(), cl.size()).discs_j);
}

void require_measured(const ContactList& cl, const char* who) {
  if (!cl.measured)
    throw std::logic_error(std::string(who) + ": the contacts' forces, moments and states are "
                           "not those of the last force pass (System::step stores the gather's copy only; measure "
                           "after System::compute_forces)");
}

void pair_forces(const ContactParams& p, LawVariant v, const Particles& parts, ContactList& cl,
                 std::size_t begin, std::size_t end, double dt, Kernel kernel) {
  if (begin >= end) return;
  cl.measured = true;
  if (kernel == Kernel::reference) {
    pair_forces_block(p, v, parts, cl, begin, end, dt, kernel);
    return;
  }
  // a static block of contacts per thread; the dispatch happens in each (it is thread-safe)
  const auto n = static_cast<std::ptrdiff_t>(end - begin);
#pragma omp parallel if (n > parallel_threshold)
  {
    const Block b = thread_block(end - begin, omp_get_thread_num(), omp_get_num_threads(), 8);
    pair_forces_block(p, v, parts, cl, begin + b.begin, begin + b.end, dt, kernel);
  }
}

void gather_forces_block(Particles& parts, const ContactList& cl, std::size_t slice_begin,
                         std::size_t slice_end, const std::uint8_t* hold) {
  if (slice_begin < slice_end)
    HWY_DYNAMIC_DISPATCH(GatherSlices)(parts, cl, slice_begin, slice_end, hold,
                                       prefetch_plan(parts.size(), cl.size()).records);
}

double gather_and_step_block(Particles& parts, const ContactList& cl, std::size_t slice_begin, std::size_t slice_end,
                             double dt, double local_damping, const LeapfrogScope& scope) {
  if (slice_begin >= slice_end) return 0.0;
  return HWY_DYNAMIC_DISPATCH(GatherStepSlices)(parts, cl, slice_begin, slice_end, dt, local_damping, scope,
                                                prefetch_plan(parts.size(), cl.size()).records);
}

void gather_forces_discs(Particles& parts, const ContactList& cl, std::span<const std::uint32_t> discs) {
  const double sign[2] = {-1.0, 1.0};  // by the side, as in the sliced gather: the same bits
  const double* r4 = cl.result4.data();
  for (const std::uint32_t k : discs) {
    double fx = 0.0, fy = 0.0, tq = 0.0;
    for (std::uint32_t e = cl.gather_start[k]; e < cl.gather_start[k + 1]; ++e) {
      const std::uint32_t entry = cl.gather_entry[e], c = entry >> 1;
      fx += sign[entry & 1u] * r4[4 * std::size_t{c}];
      fy += sign[entry & 1u] * r4[4 * std::size_t{c} + 1];
      tq += r4[4 * std::size_t{c} + 2 + (entry & 1u)];
    }
    parts.fx[k] = fx;
    parts.fy[k] = fy;
    parts.torque[k] = tq;
  }
}

void gather_forces(Particles& parts, const ContactList& cl) {
  const std::size_t ns = cl.slices();
#pragma omp parallel if (static_cast<std::ptrdiff_t>(parts.size()) > parallel_threshold)
  {
    const Block b = thread_block(ns, omp_get_thread_num(), omp_get_num_threads());
    gather_forces_block(parts, cl, b.begin, b.end);
  }
}

}  // namespace mdem
#endif  // HWY_ONCE
