#include "mdem/biaxial/analysis.hpp"

#include <Eigen/LU>  // fixed-size 2x2 inverse
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <voro++/voro++.hh>

#include "mdem/biaxial/platens.hpp"
#include "mdem/stress.hpp"

namespace mdem::analysis {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double deg = 180.0 / std::numbers::pi;

/// Uniform grid of point indices, cell size h, for radius searches.
class PointGrid {
 public:
  PointGrid(std::span<const double> x, std::span<const double> y, std::span<const std::uint32_t> pts,
            double h)
      : x_(x), y_(y), h_(h) {
    x0_ = y0_ = std::numeric_limits<double>::max();
    double x1 = -x0_, y1 = -y0_;
    for (auto p : pts) {
      x0_ = std::min(x0_, x[p]), y0_ = std::min(y0_, y[p]);
      x1 = std::max(x1, x[p]), y1 = std::max(y1, y[p]);
    }
    nx_ = std::max<std::int64_t>(1, static_cast<std::int64_t>((x1 - x0_) / h) + 1);
    ny_ = std::max<std::int64_t>(1, static_cast<std::int64_t>((y1 - y0_) / h) + 1);
    start_.assign(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
    for (auto p : pts) ++start_[cell(x[p], y[p]) + 1];
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    items_.resize(pts.size());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (auto p : pts) items_[fill[cell(x[p], y[p])]++] = p;
  }
  /// f(point) for every point within r of (px, py), in a fixed order.
  template <class F>
  void within(double px, double py, double r, F&& f) const {
    const auto cx0 = clampx(static_cast<std::int64_t>(std::floor((px - r - x0_) / h_)));
    const auto cx1 = clampx(static_cast<std::int64_t>(std::floor((px + r - x0_) / h_)));
    const auto cy0 = clampy(static_cast<std::int64_t>(std::floor((py - r - y0_) / h_)));
    const auto cy1 = clampy(static_cast<std::int64_t>(std::floor((py + r - y0_) / h_)));
    for (std::int64_t cy = cy0; cy <= cy1; ++cy)
      for (std::int64_t cx = cx0; cx <= cx1; ++cx) {
        const auto c = static_cast<std::size_t>(cy * nx_ + cx);
        for (std::uint32_t e = start_[c]; e < start_[c + 1]; ++e) {
          const std::uint32_t q = items_[e];
          const double dx = x_[q] - px, dy = y_[q] - py;
          if (dx * dx + dy * dy <= r * r) f(q);
        }
      }
  }

 private:
  [[nodiscard]] std::int64_t clampx(std::int64_t c) const { return std::clamp<std::int64_t>(c, 0, nx_ - 1); }
  [[nodiscard]] std::int64_t clampy(std::int64_t c) const { return std::clamp<std::int64_t>(c, 0, ny_ - 1); }
  [[nodiscard]] std::size_t cell(double px, double py) const {
    const auto cx = clampx(static_cast<std::int64_t>((px - x0_) / h_));
    const auto cy = clampy(static_cast<std::int64_t>((py - y0_) / h_));
    return static_cast<std::size_t>(cy * nx_ + cx);
  }
  std::span<const double> x_, y_;
  double h_, x0_, y0_;
  std::int64_t nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> start_, items_;
};

std::vector<std::uint32_t> inner_ids(const Frame& f) {
  std::vector<std::uint32_t> ids;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (f.inner(k)) ids.push_back(static_cast<std::uint32_t>(k));
  return ids;
}

/// Mean of g over the points in [s, s + w) of the sorted projections, with their count.
struct StripScore {
  double mean = -1, offset = 0;
  std::size_t count = 0;
};

/// The best strip of width w along direction angle (deg): points projected on the normal.
StripScore best_strip(std::span<const double> x, std::span<const double> y, std::span<const double> g,
                      std::span<const std::uint32_t> pts, double angle, double w, double bin,
                      double min_coverage) {
  const double a = angle / deg;
  const double nx = std::sin(a), ny = -std::cos(a);  // the band axis x1' (BandLine)
  double s0 = std::numeric_limits<double>::max(), s1 = -s0;
  for (auto p : pts) {
    const double s = x[p] * nx + y[p] * ny;
    s0 = std::min(s0, s), s1 = std::max(s1, s);
  }
  const auto nb = static_cast<std::size_t>((s1 - s0) / bin) + 1;
  std::vector<double> sum(nb, 0.0);
  std::vector<std::size_t> cnt(nb, 0);
  for (auto p : pts) {
    const auto b = static_cast<std::size_t>((x[p] * nx + y[p] * ny - s0) / bin);
    sum[b] += g[p];
    ++cnt[b];
  }
  const auto wb = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(w / bin)));
  if (nb < wb) return {};
  // window sums by prefix sums
  std::vector<double> ps(nb + 1, 0.0);
  std::vector<std::size_t> pc(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) ps[b + 1] = ps[b] + sum[b], pc[b + 1] = pc[b] + cnt[b];
  std::size_t longest = 0;
  for (std::size_t b = 0; b + wb <= nb; ++b) longest = std::max(longest, pc[b + wb] - pc[b]);
  StripScore best;
  for (std::size_t b = 0; b + wb <= nb; ++b) {
    const std::size_t c = pc[b + wb] - pc[b];
    if (c == 0 || static_cast<double>(c) < min_coverage * static_cast<double>(longest)) continue;
    const double m = (ps[b + wb] - ps[b]) / static_cast<double>(c);
    if (m > best.mean) best = {m, s0 + (static_cast<double>(b) + 0.5 * static_cast<double>(wb)) * bin, c};
  }
  return best;
}

Eigen::Matrix2d tensor(double xx, double xy, double yx, double yy) {
  Eigen::Matrix2d t;
  t << xx, xy, yx, yy;
  return t;
}

}  // namespace

Frame capture_frame(const System& sys) {
  require_measured(sys.contacts, "capture_frame");
  const Particles& p = sys.particles;
  const std::size_t n = p.size();
  Frame f;
  for (auto* v : {&f.x, &f.y, &f.r, &f.vx, &f.vy, &f.omega, &f.theta, &f.sxx, &f.sxy, &f.syx, &f.syy, &f.mx, &f.my})
    v->assign(n, 0.0);
  f.group.assign(n, 0);
  f.tracer.assign(n, 0);
  f.coordination.assign(n, 0);
  const std::vector<DiscStress> sums = disc_stress_sums(p, sys.contacts, sys.wall_contacts);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t id = p.id[k];
    f.x[id] = p.x[k], f.y[id] = p.y[k], f.r[id] = p.radius[k];
    f.vx[id] = p.vx[k], f.vy[id] = p.vy[k], f.omega[id] = p.omega[k], f.theta[id] = p.theta[k];
    f.group[id] = p.group[k], f.tracer[id] = p.tracer[k];
    const DiscStress& s = sums[k];
    f.sxx[id] = s.sigma_v(0, 0), f.sxy[id] = s.sigma_v(0, 1), f.syx[id] = s.sigma_v(1, 0), f.syy[id] = s.sigma_v(1, 1);
    f.mx[id] = s.couple_v(0), f.my[id] = s.couple_v(1);
  }
  const ContactList& cl = sys.contacts;
  for (std::size_t c = 0; c < cl.size(); ++c) {
    if (!(cl.state[c] & ContactState::touching)) continue;
    ++f.coordination[p.id[cl.i[c]]];
    ++f.coordination[p.id[cl.j[c]]];
  }
  for (const auto& e : sys.wall_contacts.entries)
    if (e.result.touching) ++f.coordination[e.id];
  // the container: the discs' extent, narrowed to the walls' lines where there are walls
  double b[4] = {std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                 std::numeric_limits<double>::max(), -std::numeric_limits<double>::max()};
  for (std::size_t k = 0; k < n; ++k) {
    b[0] = std::min(b[0], p.x[k] - p.radius[k]), b[1] = std::max(b[1], p.x[k] + p.radius[k]);
    b[2] = std::min(b[2], p.y[k] - p.radius[k]), b[3] = std::max(b[3], p.y[k] + p.radius[k]);
  }
  if (sys.walls.size() >= 2) {
    b[2] = sys.walls[wall_bottom].wall.py;
    b[3] = sys.walls[wall_top].wall.py;
  }
  if (sys.walls.size() >= 4) {
    b[0] = sys.walls[wall_left].wall.px;
    b[1] = sys.walls[wall_right].wall.px;
  }
  std::copy(b, b + 4, f.box);
  return f;
}

Particles frame_particles(const Frame& f) {
  Particles p;
  for (std::size_t id = 0; id < f.size(); ++id) {
    p.add(f.x[id], f.y[id], f.r[id], 1.0, static_cast<Group>(f.group[id]));
    p.vx[id] = f.vx[id], p.vy[id] = f.vy[id], p.omega[id] = f.omega[id], p.theta[id] = f.theta[id];
    p.tracer[id] = f.tracer[id];
  }
  return p;
}

double mean_diameter(const Frame& f) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (f.inner(k)) s += 2.0 * f.r[k], ++n;
  return n ? s / static_cast<double>(n) : 0.0;
}

std::vector<double> cell_areas(const Frame& f) {
  const std::size_t n = f.size();
  std::vector<double> area(n, 0.0);
  if (n == 0) return area;
  const double w = f.box[1] - f.box[0], h = f.box[3] - f.box[2];
  if (!(w > 0) || !(h > 0)) throw std::invalid_argument("cell_areas: the frame's box is empty");
  // about 5 discs per block, as voro++ recommends
  const double side = std::sqrt(w * h * 5.0 / static_cast<double>(n));
  const int bx = std::max(1, static_cast<int>(w / side)), by = std::max(1, static_cast<int>(h / side));
  // a slab about one block thick: a slab much thicker than the cells are wide makes voro++ search
  // far (1 m for 1 cm cells took seconds per thousand cells); area = prism volume / thickness
  const double slab = side;
  voro::container_poly con(f.box[0], f.box[1], f.box[2], f.box[3], 0.0, slab, bx, by, 1, false, false,
                           false, 8);
  for (std::size_t id = 0; id < n; ++id) {
    // a centre outside the container (a membrane disc beyond a wall line) cannot be put
    const double x = std::clamp(f.x[id], f.box[0], f.box[1]);
    const double y = std::clamp(f.y[id], f.box[2], f.box[3]);
    con.put(static_cast<int>(id), x, y, 0.5 * slab, f.r[id]);
  }
  voro::c_loop_all loop(con);
  voro::voronoicell cell;
  if (loop.start()) do {
      if (con.compute_cell(cell, loop)) area[static_cast<std::size_t>(loop.pid())] = cell.volume() / slab;
    } while (loop.inc());
  return area;
}

double neighbour_radius(const Frame& f, std::span<const double> areas, double neighbours) {
  double a = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < f.size(); ++k)
    if (f.inner(k)) a += areas[k], ++n;
  if (n == 0 || !(a > 0)) throw std::invalid_argument("neighbour_radius: no inner disc with a cell");
  return std::sqrt(neighbours * a / (static_cast<double>(n) * std::numbers::pi));
}

StrainField local_strain(const Frame& a, const Frame& b, double radius) {
  if (a.size() != b.size()) throw std::invalid_argument("local_strain: frames of different runs");
  const std::size_t n = a.size();
  StrainField s;
  s.radius = radius;
  for (auto* v : {&s.exx, &s.exy, &s.eyy, &s.ev, &s.gamma, &s.spin}) v->assign(n, nan);
  s.neighbours.assign(n, 0);
  const std::vector<std::uint32_t> ids = inner_ids(a);
  const PointGrid grid(a.x, a.y, ids, radius);
  std::vector<std::uint32_t> nb;
  for (const std::uint32_t p : ids) {
    nb.clear();
    grid.within(a.x[p], a.y[p], radius, [&](std::uint32_t q) { nb.push_back(q); });
    s.neighbours[p] = static_cast<std::uint16_t>(std::min<std::size_t>(nb.size(), 65535));
    if (nb.size() < 3) continue;
    Eigen::Vector2d X0 = Eigen::Vector2d::Zero(), x0 = Eigen::Vector2d::Zero();
    for (auto q : nb) X0 += Eigen::Vector2d(a.x[q], a.y[q]), x0 += Eigen::Vector2d(b.x[q], b.y[q]);
    X0 /= static_cast<double>(nb.size());
    x0 /= static_cast<double>(nb.size());
    Eigen::Matrix2d XX = Eigen::Matrix2d::Zero(), UX = Eigen::Matrix2d::Zero();
    for (auto q : nb) {
      const Eigen::Vector2d X = Eigen::Vector2d(a.x[q], a.y[q]) - X0;
      const Eigen::Vector2d u = Eigen::Vector2d(b.x[q], b.y[q]) - x0 - X;
      XX += X * X.transpose();
      UX += u * X.transpose();
    }
    // collinear neighbours leave the gradient across their line undefined
    if (XX.determinant() <= 1e-10 * XX.trace() * XX.trace()) continue;
    const Eigen::Matrix2d H = UX * XX.inverse();  // H XX = UX, closed-form 2x2 inverse
    const Eigen::Matrix2d F = Eigen::Matrix2d::Identity() + H;
    const Eigen::Matrix2d E = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
    s.exx[p] = E(0, 0), s.exy[p] = E(0, 1), s.eyy[p] = E(1, 1);
    s.ev[p] = -(E(0, 0) + E(1, 1));
    s.gamma[p] = 2.0 * std::hypot(0.5 * (E(0, 0) - E(1, 1)), E(0, 1));
    s.spin[p] = std::atan2(F(1, 0) - F(0, 1), F(0, 0) + F(1, 1));
  }
  return s;
}

BandLine detect_band(std::span<const double> x, std::span<const double> y, std::span<const double> g,
                     const BandSearch& search) {
  if (!(search.d50 > 0)) throw std::invalid_argument("detect_band: d50 must be positive");
  std::vector<std::uint32_t> pts;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (std::isfinite(g[k])) pts.push_back(static_cast<std::uint32_t>(k));
  if (pts.size() < 10) throw std::invalid_argument("detect_band: fewer than 10 points with a value");
  const double w = search.window * search.d50;
  // coarse: every degree of both senses, offsets in d50/2 steps
  double best_angle = 0, best_mean = -1;
  auto scan = [&](double from, double to, double step, double bin) {
    for (double ang = from; ang <= to + 1e-9; ang += step) {
      const StripScore s = best_strip(x, y, g, pts, ang, w, bin, search.min_coverage);
      if (s.mean > best_mean) best_mean = s.mean, best_angle = ang;
    }
  };
  scan(search.min_inclination, search.max_inclination, 1.0, 0.5 * search.d50);
  scan(180.0 - search.max_inclination, 180.0 - search.min_inclination, 1.0, 0.5 * search.d50);
  // fine: a tenth of a degree, offsets in d50/8 steps
  const double coarse = best_angle;
  best_mean = -1;
  scan(coarse - 1.0, coarse + 1.0, 0.1, 0.125 * search.d50);
  const StripScore s = best_strip(x, y, g, pts, best_angle, w, 0.125 * search.d50, search.min_coverage);

  BandLine L;
  L.angle = best_angle;
  L.inclination = best_angle <= 90.0 ? best_angle : 180.0 - best_angle;
  const double a = best_angle / deg;
  L.tx = std::cos(a), L.ty = std::sin(a);
  L.nx = L.ty, L.ny = -L.tx;  // x2' is x1' turned by +90 deg: right-handed band axes
  // the centre line through the point of the discs' centroid line at offset s.offset
  double mx = 0, my = 0;
  for (auto p : pts) mx += x[p], my += y[p];
  mx /= static_cast<double>(pts.size()), my /= static_cast<double>(pts.size());
  const double along = mx * L.tx + my * L.ty;
  L.cx = along * L.tx + s.offset * L.nx;
  L.cy = along * L.ty + s.offset * L.ny;

  // profile across the band (bins of d50/2 over +-40 d50, along the strip's covered length)
  const double bin = 0.5 * search.d50;
  const int half = 80;
  std::vector<double> sum(2 * half, 0.0);
  std::vector<std::size_t> cnt(2 * half, 0);
  for (auto p : pts) {
    const auto b = static_cast<std::int64_t>(std::floor(L.distance(x[p], y[p]) / bin)) + half;
    if (b < 0 || b >= 2 * half) continue;
    sum[static_cast<std::size_t>(b)] += g[p];
    ++cnt[static_cast<std::size_t>(b)];
  }
  std::vector<double> prof(2 * half, nan);
  for (std::size_t b = 0; b < prof.size(); ++b)
    if (cnt[b] > 0) prof[b] = sum[b] / static_cast<double>(cnt[b]);
  // smooth over the window's scale of a d50 (3 bins)
  std::vector<double> sm(prof.size(), nan);
  for (std::size_t b = 1; b + 1 < prof.size(); ++b) {
    double t = 0;
    int m = 0;
    for (std::size_t c = b - 1; c <= b + 1; ++c)
      if (std::isfinite(prof[c])) t += prof[c], ++m;
    if (m) sm[b] = t / m;
  }
  // background: the median of g over all points; peak: the profile's maximum near the line
  std::vector<double> gv;
  gv.reserve(pts.size());
  for (auto p : pts) gv.push_back(g[p]);
  std::nth_element(gv.begin(), gv.begin() + static_cast<std::ptrdiff_t>(gv.size() / 2), gv.end());
  const double background = gv[gv.size() / 2];
  const auto wbins = static_cast<std::int64_t>(std::ceil(0.5 * w / bin));
  std::int64_t ipk = half;
  double peak = -1;
  for (std::int64_t b = half - wbins; b < half + wbins; ++b)
    if (std::isfinite(sm[static_cast<std::size_t>(b)]) && sm[static_cast<std::size_t>(b)] > peak)
      peak = sm[static_cast<std::size_t>(b)], ipk = b;
  const double level = background + 0.5 * (peak - background);
  std::int64_t lo = ipk, hi = ipk;
  while (lo - 1 >= 0 && std::isfinite(sm[static_cast<std::size_t>(lo - 1)]) && sm[static_cast<std::size_t>(lo - 1)] >= level) --lo;
  while (hi + 1 < 2 * half && std::isfinite(sm[static_cast<std::size_t>(hi + 1)]) && sm[static_cast<std::size_t>(hi + 1)] >= level) ++hi;
  // half-height crossings interpolated between bin centres
  auto cross = [&](std::int64_t in, std::int64_t out) {
    const double a_in = sm[static_cast<std::size_t>(in)];
    const double a_out = out >= 0 && out < 2 * half && std::isfinite(sm[static_cast<std::size_t>(out)])
                             ? sm[static_cast<std::size_t>(out)] : level;
    const double t = a_in != a_out ? (a_in - level) / (a_in - a_out) : 0.5;
    return (static_cast<double>(in - half) + 0.5 + t * static_cast<double>(out - in)) * bin;
  };
  const double d_lo = cross(lo, lo - 1), d_hi = cross(hi, hi + 1);
  L.thickness = d_hi - d_lo;
  L.contrast = background > 0 ? (peak - background) / background : 0.0;
  // centre the line between the half-height crossings
  const double shift = 0.5 * (d_lo + d_hi);
  L.cx += shift * L.nx;
  L.cy += shift * L.ny;
  return L;
}

int band_index(double d, double width, int n_bands) {
  if (!(width > 0) || !std::isfinite(d)) return 0;
  const double k = std::floor(d / width) + n_bands / 2 + 1;
  return k >= 1 && k <= n_bands ? static_cast<int>(k) : 0;
}

int band_index(double d, double s, double width, double length, int n_bands) {
  if (length > 0 && !(std::abs(s) <= 0.5 * length)) return 0;
  return band_index(d, width, n_bands);
}

std::vector<BandStress> band_stresses(const Frame& f, std::span<const double> areas,
                                      std::span<const int> band, int n_bands, const BandLine& axes,
                                      double d50) {
  std::vector<BandStress> out(static_cast<std::size_t>(n_bands));
  for (int k = 0; k < n_bands; ++k) out[static_cast<std::size_t>(k)].band = k + 1;
  for (std::size_t id = 0; id < f.size(); ++id) {
    const int k = band[id];
    if (k < 1 || k > n_bands) continue;
    BandStress& b = out[static_cast<std::size_t>(k - 1)];
    ++b.discs;
    b.volume += areas[id] * thickness;
    b.sigma += tensor(f.sxx[id], f.sxy[id], f.syx[id], f.syy[id]);
    b.couple += Eigen::Vector2d(f.mx[id], f.my[id]);
    b.mean_rotation += f.theta[id];
  }
  Eigen::Matrix2d Q;  // rows: the band axes x1', x2'
  Q << axes.nx, axes.ny, axes.tx, axes.ty;
  for (BandStress& b : out) {
    if (b.discs == 0 || !(b.volume > 0)) continue;
    b.sigma /= b.volume;
    b.couple /= b.volume;
    b.mean_rotation /= static_cast<double>(b.discs);
    b.sigma_band = Q * b.sigma * Q.transpose();
    b.couple_band = Q * b.couple;
    const Eigen::Matrix2d sym = 0.5 * (b.sigma + b.sigma.transpose());
    // principal values and the major direction of a symmetric 2x2 tensor, in closed form
    const double mean = 0.5 * (sym(0, 0) + sym(1, 1));
    const double rad = std::hypot(0.5 * (sym(0, 0) - sym(1, 1)), sym(0, 1));
    b.sigma_1 = mean + rad, b.sigma_2 = mean - rad;
    // the major axis makes phi with +x, tan(2 phi) = 2 s_xy/(s_xx - s_yy); from the vertical: phi - 90
    const double phi = 0.5 * std::atan2(2.0 * sym(0, 1), sym(0, 0) - sym(1, 1)) * deg;
    double ang = phi - 90.0;
    if (ang <= -90.0) ang += 180.0;
    if (ang > 90.0) ang -= 180.0;
    b.major_from_vertical = ang;
    const double tr = b.sigma_band.trace();
    b.couple_norm = tr != 0.0 && d50 > 0 ? b.couple_band(0) / (tr * d50) : 0.0;
  }
  return out;
}

std::vector<ContactRecord> contact_records(const System& sys) {
  require_measured(sys.contacts, "contact_records");
  const Particles& p = sys.particles;
  const ContactList& cl = sys.contacts;
  std::vector<ContactRecord> out;
  for (std::size_t c = 0; c < cl.size(); ++c) {
    if (!(cl.state[c] & ContactState::touching)) continue;
    const std::uint32_t a = cl.i[c], b = cl.j[c];
    const double dx = p.x[b] - p.x[a], dy = p.y[b] - p.y[a];
    const double len = std::hypot(dx, dy);
    const double delta = p.radius[a] + p.radius[b] - len;
    const double arm = p.radius[a] - 0.5 * delta;
    out.push_back({p.id[a], p.id[b], cl.fx[c], cl.fy[c], -cl.moment[c], p.x[a] + arm * dx / len,
                   p.y[a] + arm * dy / len});
  }
  for (const auto& e : sys.wall_contacts.entries) {
    if (!e.result.touching) continue;
    const std::size_t k = e.particle;
    const double arm = p.radius[k] - 0.5 * e.delta;
    // the wall is body j: force on it fn n + ft t, n from the disc to the wall
    const double fx = e.result.fn * e.nx - e.result.ft * e.ny, fy = e.result.fn * e.ny + e.result.ft * e.nx;
    out.push_back({p.id[k], std::numeric_limits<std::uint32_t>::max(), fx, fy, -e.result.moment,
                   p.x[k] + arm * e.nx, p.y[k] + arm * e.ny});
  }
  return out;
}

Eigen::Matrix2d contact_stress_sum(const Frame& f, std::span<const ContactRecord> contacts,
                                   std::span<const std::uint8_t> in_set) {
  Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
  constexpr std::uint32_t wall = std::numeric_limits<std::uint32_t>::max();
  for (const ContactRecord& c : contacts) {
    const Eigen::Vector2d fj(c.fx, c.fy), xc(c.px, c.py);
    const bool in_i = in_set[c.i] != 0, in_j = c.j != wall && in_set[c.j] != 0;
    if (in_i && in_j) {
      // eq. 3: l f with the branch from i to j and the force on j
      s += Eigen::Vector2d(f.x[c.j] - f.x[c.i], f.y[c.j] - f.y[c.i]) * fj.transpose();
    } else if (in_i) {
      // the part of i: -(x_c - x_i) (x) f_on_i, f_on_i = -f_j
      s += (xc - Eigen::Vector2d(f.x[c.i], f.y[c.i])) * fj.transpose();
    } else if (in_j) {
      s -= (xc - Eigen::Vector2d(f.x[c.j], f.y[c.j])) * fj.transpose();
    }
  }
  return s;
}

std::size_t previous_stage(std::span<const Frame> frames, std::size_t k) {
  std::size_t prev = k;
  for (std::size_t j = 0; j < k; ++j)
    if (frames[j].stage >= 0) prev = j;
  return prev;
}

RunBands run_bands(std::span<const Frame> frames, std::span<const std::size_t> stages, const Scene::Analysis& opt) {
  RunBands rb;
  rb.first = stages.front();
  rb.last = stages.back();
  const Frame& first = frames[rb.first];
  const Frame& last = frames[rb.last];
  const std::size_t n = first.size();

  // tessellation of every snapshot; d50 and the strain circle from the first stage
  for (const Frame& f : frames) rb.areas.push_back(cell_areas(f));
  rb.d50 = mean_diameter(first);
  rb.neighbour_radius = neighbour_radius(first, rb.areas[rb.first], opt.neighbours);

  // the main shear band: the cumulative shear strain from the first to the final stage
  rb.total = local_strain(first, last, rb.neighbour_radius);
  BandSearch search;
  search.d50 = rb.d50;
  search.window = opt.search_window;
  rb.band = detect_band(last.x, last.y, rb.total.gamma, search);
  const BandLine& L = rb.band;
  rb.band_width = opt.band_width > 0 ? opt.band_width * rb.d50 : (L.thickness > 0 ? 0.5 * L.thickness : 4.0 * rb.d50);
  rb.band_length = opt.band_length * rb.d50;

  // band membership and distance, fixed at the final stage
  rb.bands = static_cast<int>(opt.bands);
  rb.band_of.assign(n, 0);
  rb.distance.assign(n, nan);
  rb.band_discs.assign(static_cast<std::size_t>(rb.bands), 0);
  for (std::size_t id = 0; id < n; ++id) {
    if (!last.inner(id)) continue;
    const double d = L.distance(last.x[id], last.y[id]);
    rb.distance[id] = d / rb.d50;
    rb.band_of[id] = band_index(d, L.along(last.x[id], last.y[id]), rb.band_width, rb.band_length, rb.bands);
    if (rb.band_of[id] > 0) ++rb.band_discs[static_cast<std::size_t>(rb.band_of[id] - 1)];
  }
  return rb;
}

SnapshotFields snapshot_fields(std::span<const Frame> frames, std::size_t k, const RunBands& rb) {
  const Frame& f = frames[k];
  const Frame& first = frames[rb.first];
  SnapshotFields s;
  s.previous = previous_stage(frames, k);
  const Frame& prev = frames[s.previous];
  const std::size_t n = f.size();
  const int nb = rb.bands;
  s.increment = local_strain(prev, f, rb.neighbour_radius);
  // from the first stage (the final stage's is the band search field, already computed)
  s.cumulative = k == rb.last ? rb.total : local_strain(first, f, rb.neighbour_radius);
  s.bands = band_stresses(f, rb.areas[k], rb.band_of, nb, rb.band, rb.d50);

  s.rotation_deg.resize(n), s.rotation_increment.resize(n), s.rotation_increment_deg.resize(n);
  s.sxx.resize(n), s.sxy.resize(n), s.syx.resize(n), s.syy.resize(n);
  for (auto* v : {&s.band_sxx, &s.band_sxy, &s.band_syx, &s.band_syy, &s.band_mx, &s.band_my}) v->assign(n, 0);
  s.band.resize(n);
  std::vector<double> sum_drot(static_cast<std::size_t>(nb), 0), sum_dev(static_cast<std::size_t>(nb), 0);
  std::vector<std::size_t> cnt_dev(static_cast<std::size_t>(nb), 0);
  const std::vector<double>& areas = rb.areas[k];
  for (std::size_t id = 0; id < n; ++id) {
    s.rotation_deg[id] = f.theta[id] * deg;
    s.rotation_increment[id] = f.theta[id] - prev.theta[id];
    s.rotation_increment_deg[id] = s.rotation_increment[id] * deg;
    const double a = areas[id];
    s.sxx[id] = a > 0 ? f.sxx[id] / a : 0.0, s.sxy[id] = a > 0 ? f.sxy[id] / a : 0.0;
    s.syx[id] = a > 0 ? f.syx[id] / a : 0.0, s.syy[id] = a > 0 ? f.syy[id] / a : 0.0;
    s.band[id] = static_cast<std::uint8_t>(rb.band_of[id]);
    if (rb.band_of[id] > 0) {
      const auto b = static_cast<std::size_t>(rb.band_of[id] - 1);
      const BandStress& bs = s.bands[b];
      s.band_sxx[id] = bs.sigma(0, 0), s.band_sxy[id] = bs.sigma(0, 1), s.band_syx[id] = bs.sigma(1, 0);
      s.band_syy[id] = bs.sigma(1, 1);
      s.band_mx[id] = bs.couple(0), s.band_my[id] = bs.couple(1);
      sum_drot[b] += s.rotation_increment[id];
      if (std::isfinite(s.increment.ev[id])) sum_dev[b] += s.increment.ev[id], ++cnt_dev[b];
    }
  }
  s.mean_rotation_increment_deg.assign(static_cast<std::size_t>(nb), nan);
  s.mean_volumetric_increment.assign(static_cast<std::size_t>(nb), nan);
  for (const BandStress& bs : s.bands) {
    const auto b = static_cast<std::size_t>(bs.band - 1);
    const double dn = bs.discs ? static_cast<double>(bs.discs) : nan;
    s.mean_rotation_increment_deg[b] = sum_drot[b] / dn * deg;
    s.mean_volumetric_increment[b] = cnt_dev[b] ? sum_dev[b] / static_cast<double>(cnt_dev[b]) : nan;
  }
  return s;
}

}  // namespace mdem::analysis
