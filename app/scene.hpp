// The scene: every parameter of a run, with its unit and default. The defaults are the paper's
// alpha = 5 biaxial test (Iwashita & Oda 1998, Table 1); scenes/ holds the three paper scenes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace mdem {

struct Scene {
  struct Specimen {
    std::int64_t count = 15840;                     // -, inner discs
    std::vector<double> radii = {0.004, 0.005, 0.006};   // m
    std::vector<double> fractions = {1.0, 1.0, 1.0};     // -, relative numbers of each radius
                                                         //    (parse_scene: radii given without
                                                         //    fractions mean equal numbers)
    double density = 2600.0;                        // kg/m^3
    std::int64_t seed = 1;                          // -, generation seed
    double width = 0.85;                            // m, loading frame
    double height = 1.85;                           // m, loading frame
    std::string file;                               // CSV x,y,r[,vx,vy,omega] (SI); empty: generate
    std::string boundaries = "biaxial";             // "biaxial" | "box" | "none"
    friend bool operator==(const Specimen&, const Specimen&) = default;
  } specimen;

  struct Contact {
    double kn = 1.0e8;               // N/m
    double ks = 1.0e7;               // N/m
    double kr = 7.0e2;               // N m/rad
    double damping_ratio = 0.05;     // -, fraction of critical (normal and shear dashpots)
    double eta_r = 1.0e-2;           // N m s/rad, rolling dashpot
    double mu = 0.49;                // -
    double cohesion = 0.0;           // N
    double alpha = 5.0;              // -, rolling resistance coefficient
    double moment_cohesion = 0.0;    // N m
    std::string rolling_lever = "mean_radius";  // "mean_radius" | "min_radius" | "effective_radius" |
                                                //   "contact_width" | "contact_chord" | "fixed"
    double rolling_length = 0.0;     // m, B when rolling_lever = "fixed"
    friend bool operator==(const Contact&, const Contact&) = default;
  } contact;

  struct WallLaw {
    double mu = 0.36;     // -, platen friction
    double alpha = 0.0;   // -, rolling resistance at the platens (B = r)
    friend bool operator==(const WallLaw&, const WallLaw&) = default;
  } wall;

  struct Membrane {
    double radius = 0.008;         // m, chain disc radius
    double density = 2600.0;       // kg/m^3
    double k_link = 1.0e7;         // N/m, link stiffness
    double damping_ratio = 0.05;   // -, link dashpot
    double local_damping = 0.7;    // -, Cundall local damping of the chain discs (a boundary device)
    friend bool operator==(const Membrane&, const Membrane&) = default;
  } membrane;

  struct Loading {
    double confining_pressure = 1.32e5;  // Pa, p0
    std::int64_t cycles = 300000;        // -, compression cycles to the final axial strain (with
                                         //   step_relax: the cycles of platen motion; sets the speed)
    double axial_strain = 0.055;         // -, final eps11
    std::string mode = "constant_rate";  // "constant_rate" | "step_relax"
    double step_strain = 5.5e-4;         // -, step_relax: eps11 per step (divides every stage)
    double relax_tolerance = 1.0e-4;     // -, step_relax: a step ends when the unbalanced-force
                                         //   ratio is below this
    std::int64_t relax_check = 100;      // -, step_relax: cycles between the checks of a hold
    std::int64_t relax_max_cycles = 20000;  // -, step_relax: a hold ends after this many cycles
    friend bool operator==(const Loading&, const Loading&) = default;
  } loading;

  struct Preparation {
    double friction = 0.0;            // -, inter-particle friction while the specimen is compacted
    double local_damping = 0.7;       // -, Cundall local damping while preparing (off in compression)
    double initial_scale = 0.75;      // -, radii start at this fraction of their size, then grow
    double frame_solid_fraction = 0.835;  // -, generate in the frame shrunk (same aspect ratio) so
                                          //    that the full-size discs fill this fraction of it
                                          //    (0, or a frame already as dense: the frame as given)
    double dt = 0.0;                  // s, time step while preparing (0: 2 time.dt, or 0.85 of the
                                      //    preparation's critical step if that is smaller)
    std::int64_t growth_cycles = 2500;      // -, cycles of radius growth
    std::int64_t max_cycles = 400000;       // -, consolidation gives up after this many
    std::int64_t check_every = 500;         // -, cycles between equilibrium checks
    double stress_tolerance = 1.0e-3;       // -, |sigma - p0|/p0 for sigma11, sigma22, platens
    double compact_tolerance = 0.01;        // -, the same for the compaction in the rigid frame, and
                                            //    its unbalanced-force ratio (0: stress_tolerance and
                                            //    unbalanced_tolerance)
    double lateral_tolerance = 1.0e-2;      // -, |sigma22 - p0|/p0 once membranes confine (their
                                            //    grooved contact with the specimen limits it)
    double unbalanced_tolerance = 1.0e-3;   // -, mean unbalanced force / mean contact force
    std::int64_t stable_checks = 5;         // -, consecutive checks that must pass
    double servo_gain = 0.5;               // -, platen servo: fraction of the stress error removed per cycle
    double max_wall_speed = 0.05;           // m/s, servo speed limit
    friend bool operator==(const Preparation&, const Preparation&) = default;
  } preparation;

  struct Time {
    double dt = 1.0e-5;                 // s
    bool allow_unstable = false;        // run even when dt exceeds the critical step
    std::int64_t critical_coordination = 4;  // -, contacts per disc assumed in the critical step
    friend bool operator==(const Time&, const Time&) = default;
  } time;

  struct Neighbour {
    double skin = 1.0e-3;  // m, candidate-pair skin
    bool reorder = true;   // sort the particle arrays into cell order at each rebuild
    friend bool operator==(const Neighbour&, const Neighbour&) = default;
  } neighbour;

  struct Tracers {
    double spacing = 0.1;   // m, grid line spacing in the reference assembly
    double half_width = 0.005;  // m, a disc is a tracer when its centre is this close to a line
    friend bool operator==(const Tracers&, const Tracers&) = default;
  } tracers;

  struct Output {
    std::int64_t record_every = 1000;  // -, cycles between history rows
    std::int64_t every = 0;            // -, cycles between extra snapshots (0: stages only)
    std::vector<double> stages = {0.0, 0.011, 0.022, 0.033, 0.044, 0.055};  // -, eps11 of snapshots
    bool contacts = true;              // write the contacts VTU with every snapshot
    std::int64_t checkpoint_every = 20000;  // -, compression cycles between checkpoints (0: only
                                            //    on SIGINT/SIGTERM)
    friend bool operator==(const Output&, const Output&) = default;
  } output;

  struct Analysis {
    bool enabled = true;            // analyse the stages when the run ends (also: mdem analyse DIR)
    double neighbours = 10.0;       // -, mean disc centres in the local-strain circle
    std::int64_t bands = 8;         // -, observation bands across the main shear band (even)
    double band_width = 0.0;        // d50, width of each observation band (0: half the band thickness)
    double band_length = 0.0;       // d50, length of each observation band along the main band,
                                    //   centred on the specimen's centre (0: the whole specimen)
    double search_window = 8.0;     // d50, width of the trial strips of the band search
    friend bool operator==(const Analysis&, const Analysis&) = default;
  } analysis;

  struct Run {
    std::int64_t threads = 0;          // -, OpenMP threads (0: up to all cores, fewer while that is faster)
    std::string kernel = "fast";       // "fast" | "reference"
    std::string cache = "";            // folder of cached reference assemblies ("" : <out>/../.mdem-cache)
    friend bool operator==(const Run&, const Run&) = default;
  } run;

  friend bool operator==(const Scene&, const Scene&) = default;
};

/// A bad scene: the key (dotted, e.g. "contact.alpha") or "" and, where known, line and column.
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string key, const std::string& what, int line = 0, int column = 0)
      : std::runtime_error(what), key_(std::move(key)), line_(line), column_(column) {}
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] int column() const { return column_; }

 private:
  std::string key_;
  int line_, column_;
};

/// Parses TOML text (source_name for messages) onto the defaults, then applies the overrides
/// ("key=value", the value in TOML syntax, e.g. "contact.alpha=1"; a value that does not start
/// with a quote is taken literally for a string key, e.g. "run.kernel=reference"), then
/// validates. Throws SceneError for syntax errors, unknown keys (naming the closest valid key),
/// wrong types and out-of-range values; the message starts with "source:line:column: " when
/// the offending value came from the text and with "--set key=value: " when it came from an
/// override. Tables are the sections of Scene ([specimen], [contact], ...), keys its fields.
/// A float is accepted for an integer key only when it is integral; NaN and inf never are.
Scene parse_scene(const std::string& toml_text, const std::string& source_name,
                  const std::vector<std::string>& overrides = {});

/// Reads and parses a scene file (an empty path: the defaults).
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// The overrides of a named preset ("paper": none; "fast": loading.cycles = 1e5, whose errors on
/// the alpha = 5 test are within the noise of three specimen seeds, docs/accuracy.md). Throws
/// SceneError naming the presets for an unknown name.
std::vector<std::string> preset_overrides(const std::string& name);

/// Throws SceneError if a value is out of range or inconsistent.
void validate(const Scene& s);

/// The scene as TOML, every key present, with its unit in a comment.
std::string to_toml(const Scene& s);

/// Every valid dotted key, in the order to_toml writes them.
std::vector<std::string> scene_keys();

/// The solid fraction of the specimen to be generated: the expected total area of
/// specimen.count discs (radii drawn with the relative numbers specimen.fractions) over the
/// frame area specimen.width * specimen.height. validate() requires it below 0.9.
double solid_fraction(const Scene& s);

}  // namespace mdem
