// The paper's section 4 measures, computed from the stages of a run (spec section 5):
// particle rotation, the local strain increment (least squares over ~10 neighbours, Lagrange
// strain), the radical (Laguerre) tessellation, the main shear band, the eight observation bands
// and their stress and couple stress (eqs. 3, 4).
//
// Everything works on Frames: one stage of a run with every disc by global id, so that two stages
// compare disc by disc whatever the array order. Axes as everywhere: x lateral (the paper's x2),
// y vertical (the paper's x1); angles counter-clockwise positive; compression positive for stress
// and volumetric strain, tension positive for the strain tensor itself (Lagrange's E).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "mdem/particles.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem::analysis {

/// One stage of a run. Per-disc arrays are indexed by global id.
struct Frame {
  std::int32_t stage = -1;  // index into the run's stage list; -1 for an extra snapshot
  double cycle = 0, time = 0, eps11 = 0, epsv = 0, ratio = 0;  // -, s, -, -, -
  double sigma11 = 0, sigma22 = 0;  // Pa, the specimen's global stresses (set by the caller)
  double box[4] = {0, 0, 0, 0};  // m: x_min, x_max, y_min, y_max, the tessellation container
  std::vector<double> x, y, r;                 // m
  std::vector<double> vx, vy, omega;           // m/s, rad/s
  std::vector<double> theta;                   // rad, rotation since the reference assembly
  std::vector<std::uint8_t> group, tracer;     // Group, tracer flag
  std::vector<std::uint16_t> coordination;     // touching contacts (discs, walls, membranes)
  std::vector<double> sxx, sxy, syx, syy;      // N m: the disc's stress sum S_p(a, b)
  std::vector<double> mx, my;                  // N m^2: the disc's couple-stress sum

  [[nodiscard]] std::size_t size() const { return x.size(); }
  [[nodiscard]] bool inner(std::size_t id) const { return group[id] == static_cast<std::uint8_t>(Group::inner); }
};

/// The frame of sys after compute_forces() (before integrate()): positions, rotation, the per-disc
/// stress sums of stress.hpp and the coordination. The box is the platens' and side walls' lines
/// where there are walls, else the discs' extent.
Frame capture_frame(const System& sys);

/// A Particles object with the frame's discs in id order (for the VTU writers).
Particles frame_particles(const Frame& f);

/// Mean diameter of the inner discs (m): the paper's d50 ("the mean diameter").
double mean_diameter(const Frame& f);

// --- tessellation -------------------------------------------------------------------------------

/// Radical (Laguerre) cell area of every disc (m^2, by id) inside the frame's box, by voro++
/// (a slab of unit thickness). Cells of the membrane discs bound those of the inner discs. A disc
/// whose cell is empty (possible in a power diagram of strongly overlapping discs) gets 0.
std::vector<double> cell_areas(const Frame& f);

// --- local strain -------------------------------------------------------------------------------

/// The circle radius that holds `neighbours` disc centres on average at the frame's density
/// (inner discs over the sum of their cell areas): sqrt(neighbours * A / (N pi)).
double neighbour_radius(const Frame& f, std::span<const double> areas, double neighbours);

struct StrainField {
  double radius = 0;  // m, of the neighbourhood circle
  // by id; NaN where undefined (membrane discs, fewer than 3 neighbours, collinear neighbours)
  std::vector<double> exx, exy, eyy;  // Lagrange strain increment E = (F^T F - I)/2, tension positive
  std::vector<double> ev;             // -(E_xx + E_yy): volumetric strain increment, compression positive
  std::vector<double> gamma;          // 2 sqrt(((E_xx - E_yy)/2)^2 + E_xy^2): max shear strain
  std::vector<double> spin;           // rad, rigid rotation of the neighbourhood, atan2(F_yx - F_xy, F_xx + F_yy)
  std::vector<std::uint16_t> neighbours;  // centres used, the disc itself included
};

/// For each inner disc p: the inner discs whose centres lie within `radius` of p in frame a (p
/// itself included); their positions X in a and x in b, relative to their centroids, give by
/// least squares the displacement gradient H = (sum u X^T)(sum X X^T)^-1 (Eigen), F = I + H.
StrainField local_strain(const Frame& a, const Frame& b, double radius);

// --- the main shear band and the observation bands ----------------------------------------------

struct BandLine {
  double angle = 0;        // deg, direction of the band from +x (counter-clockwise), in (0, 180)
  double inclination = 0;  // deg, the acute angle between the band and the horizontal (sigma_3)
  double cx = 0, cy = 0;   // m, a point of the centre line (the projection of the discs' centroid)
  double nx = 0, ny = 0;   // band axis x1': unit normal of the band, nx > 0 (bands number along it)
  double tx = 0, ty = 0;   // band axis x2': unit direction of the band, x1' turned by +90 deg
  double thickness = 0;    // m, full width at half height of the field's profile across the band
  double contrast = 0;     // -, (peak - background)/background of that profile
  [[nodiscard]] double distance(double x, double y) const { return (x - cx) * nx + (y - cy) * ny; }
  /// m, signed position along the band from (cx, cy), along x2'
  [[nodiscard]] double along(double x, double y) const { return (x - cx) * tx + (y - cy) * ty; }
};

struct BandSearch {
  double d50 = 0;                  // m, unit of the widths below
  double window = 0;               // d50, width of the trial strips (analysis.search_window)
  double min_inclination = 15.0;   // deg, range of band inclinations searched (both senses)
  double max_inclination = 75.0;   // deg
  double min_coverage = 0.6;       // -, a trial strip must hold this share of the longest strip's points
};

/// The main shear band of a field g >= 0 (e.g. the cumulative shear strain) over the points
/// (x, y): the strip of width `window` whose mean g is highest over all inclinations and offsets
/// (a strip along a conjugate band that ends, or through a crossing, scores lower than one along
/// the band's whole length), refined on a finer grid; its thickness is the full width at half
/// height of the profile of g across it (bins of d50/2). Points with a NaN g are ignored.
BandLine detect_band(std::span<const double> x, std::span<const double> y, std::span<const double> g,
                     const BandSearch& search);

/// Observation band of a point at signed distance d from the centre line: 1..n_bands across the
/// band (n_bands/2 | n_bands/2 + 1 on the centre line), each `width` wide; 0 outside.
int band_index(double d, double width, int n_bands);

/// The same for a band of finite length along the main band: a point at position s along it
/// (BandLine::along) belongs to a band only when |s| <= length/2. The bands then cover a
/// rectangle of n_bands x width across and `length` along, centred on (cx, cy): with length =
/// width, n_bands square cells across the band; with length = n_bands x width, one square.
/// length <= 0: strips through the whole specimen (band_index above).
int band_index(double d, double s, double width, double length, int n_bands);

struct BandStress {
  int band = 0;
  std::size_t discs = 0;
  double volume = 0;                                     // m^3: cell areas x 1 m
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();       // Pa, global axes, sigma(a, b), a = plane normal
  Eigen::Vector2d couple = Eigen::Vector2d::Zero();      // N/m, global axes, m(a), a = plane normal
  Eigen::Matrix2d sigma_band = Eigen::Matrix2d::Zero();  // Pa, band axes (x1' normal, x2' along)
  Eigen::Vector2d couple_band = Eigen::Vector2d::Zero(); // N/m: m_1'3, m_2'3
  double sigma_1 = 0, sigma_2 = 0;  // Pa, principal stresses of the symmetric part, sigma_1 >= sigma_2
  double major_from_vertical = 0;   // deg, direction of sigma_1 from the vertical, in (-90, 90], CCW
  double couple_norm = 0;           // -, m_1'3 / (sigma'_kk d50)
  double mean_rotation = 0;         // rad, of the band's discs
};

/// Band stress and couple stress, particle-based: the sums S_p of the band's discs over the sum of
/// their cell areas (every contact is split at its contact point between its two discs, so a
/// contact that straddles two bands counts half-and-half by its lever arms). One entry per band
/// 1..n_bands.
std::vector<BandStress> band_stresses(const Frame& f, std::span<const double> areas,
                                      std::span<const int> band, int n_bands, const BandLine& axes,
                                      double d50);

/// The same stress from contacts, the paper's eq. 3 literally: sum over the contacts (id_i, id_j,
/// force on j, moment on j by i, contact point) of the band's discs, each contact split at its
/// contact point when its discs are in different sets. For checking the particle-based sums.
struct ContactRecord {
  std::uint32_t i = 0, j = 0;  // ids
  double fx = 0, fy = 0;       // N, on j
  double moment = 0;           // N m, on j by i
  double px = 0, py = 0;       // m, contact point
};
std::vector<ContactRecord> contact_records(const System& sys);
Eigen::Matrix2d contact_stress_sum(const Frame& f, std::span<const ContactRecord> contacts,
                                   std::span<const std::uint8_t> in_set);

// --- a run: the main band at the final stage, every snapshot's fields ----------------------------

/// The stage frame before snapshot k (k itself for the first stage and anything before it).
std::size_t previous_stage(std::span<const Frame> frames, std::size_t k);

/// What the analysis of a run fixes once: the tessellation of every snapshot, d50 and the
/// local-strain circle from the first stage, the main shear band of the cumulative shear strain
/// from the first to the final stage, and the observation bands across it (membership and
/// distance fixed at the final stage).
struct RunBands {
  std::size_t first = 0, last = 0;          // frame indices of the first and the final stage
  std::vector<std::vector<double>> areas;   // per frame, by id: radical cell areas (m^2)
  double d50 = 0;                           // m
  double neighbour_radius = 0;              // m, of the local-strain circle
  StrainField total;                        // first to final stage: the band search field
  BandLine band;                            // the main shear band
  int bands = 0;                            // -, observation bands
  double band_width = 0;                    // m, of each observation band
  double band_length = 0;                   // m, along the main band (0: through the specimen)
  std::vector<int> band_of;                 // by id: observation band 1..bands, 0 outside
  std::vector<double> distance;             // by id: signed distance from the centre line (d50); NaN: not inner
  std::vector<std::size_t> band_discs;      // per band: inner discs
};
/// frames in snapshot order; stages: the indices of the stage frames (at least two).
RunBands run_bands(std::span<const Frame> frames, std::span<const std::size_t> stages, const Scene::Analysis& opt);

/// The analysis fields of snapshot k: increments since the previous stage, cumulative strain since
/// the first, per-disc stresses, the band stresses and the bands' mean rotation and strain
/// increments.
struct SnapshotFields {
  std::size_t previous = 0;   // frame index of the stage the increments start from
  StrainField increment;      // since the previous stage
  StrainField cumulative;     // since the first stage
  std::vector<BandStress> bands;
  // by id
  std::vector<double> rotation_deg, rotation_increment, rotation_increment_deg;  // deg, rad, deg
  std::vector<double> sxx, sxy, syx, syy;                // Pa, the disc's stress sum over its cell area
  std::vector<double> band_sxx, band_sxy, band_syx, band_syy, band_mx, band_my;  // Pa, N/m: its band's
  std::vector<std::uint8_t> band;                        // its observation band (0: outside)
  // per band
  std::vector<double> mean_rotation_increment_deg;       // deg, since the previous stage
  std::vector<double> mean_volumetric_increment;         // -, compression positive (NaN: none defined)
};
SnapshotFields snapshot_fields(std::span<const Frame> frames, std::size_t k, const RunBands& rb);

}  // namespace mdem::analysis
