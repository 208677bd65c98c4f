#include "mdem/biaxial/laws.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mdem/biaxial/pair_classes.hpp"
#include "mdem/format.hpp"
#include "mdem/integrate.hpp"

namespace mdem {

RollingLever rolling_lever(const std::string& s) {
  if (s == "min_radius") return RollingLever::min_radius;
  if (s == "contact_width") return RollingLever::contact_width;
  if (s == "effective_radius") return RollingLever::effective_radius;
  if (s == "contact_chord") return RollingLever::contact_chord;
  if (s == "fixed") return RollingLever::fixed;
  return RollingLever::mean_radius;
}

ContactParams specimen_law(const Scene& s) {
  ContactParams c;
  c.kn = s.contact.kn;
  c.ks = s.contact.ks;
  c.kr = s.contact.kr;
  c.damping_ratio = s.contact.damping_ratio;
  c.eta_r = s.contact.eta_r;
  c.mu = s.contact.mu;
  c.cohesion = s.contact.cohesion;
  c.alpha = s.contact.alpha;
  c.moment_cohesion = s.contact.moment_cohesion;
  c.lever = rolling_lever(s.contact.rolling_lever);
  c.rolling_length = s.contact.rolling_length;
  return c;
}

ContactParams smooth_law(const Scene& s) {
  ContactParams c = specimen_law(s);
  c.mu = 0.0;
  c.cohesion = 0.0;
  c.alpha = 0.0;
  c.moment_cohesion = 0.0;
  return c;
}

ContactParams platen_law(const Scene& s) {
  ContactParams c = smooth_law(s);
  c.mu = s.wall.mu;
  c.alpha = s.wall.alpha;
  return c;
}

ContactParams table1_law(double alpha) {
  ContactParams c = specimen_law(Scene{});
  c.alpha = alpha;
  return c;
}

System scene_system(const Scene& sc) {
  System s;
  s.params.dt = sc.time.dt;
  s.params.skin = sc.neighbour.skin;
  s.params.reorder = sc.neighbour.reorder;
  s.params.kernel = sc.run.kernel == "reference" ? Kernel::reference : Kernel::fast;
  s.params.pairs = biaxial_pair_classes();
  // run.threads = 0: up to all cores, as many as run the cycles fastest (fewer on a busy machine)
  s.params.adapt_threads = sc.run.threads == 0;
  return s;
}

void set_compression_laws(System& sys, const Scene& sc) {
  sys.params.specimen = specimen_law(sc);
  sys.params.boundary = smooth_law(sc);
  sys.params.local_damping = 0.0;
}

ContactParams preparation_law(const Scene& sc) {
  ContactParams prep = specimen_law(sc);
  prep.alpha = prep.moment_cohesion = 0.0;
  prep.mu = std::max(sc.preparation.friction, sc.contact.mu);  // compaction, then consolidation
  return prep;
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// The phase whose bounds are wanted: its laws and boundaries.
struct Phase {
  ContactParams discs;       // between inner discs
  bool rolling = false;      // their rolling spring and dashpot act
  ContactParams walls;       // at the rigid walls
  bool wall_rolling = false;
  int walls_per_disc = 0;    // the walls a disc can touch at once (0: no walls)
  bool membranes = false;    // chains of membrane discs with links
};

DiscStepSums disc_sums(const Particles& p, std::size_t k) {
  DiscStepSums s;
  s.mass = p.inv_mass[k] > 0 ? 1.0 / p.inv_mass[k] : inf;
  s.inertia = p.inv_inertia[k] > 0 ? 1.0 / p.inv_inertia[k] : inf;
  s.radius = p.radius[k];
  return s;
}

// Which of a disc's contact stiffnesses sets the bound `sums` gives, with c the law of its `n`
// contacts: the translation is contact.kn's; of the rotation, the term that alone allows the
// smallest step (kr and eta_r count only when rolling).
void name_disc_key(StepBound& b, const DiscStepSums& sums, const Scene& sc, const ContactParams& c, bool rolling,
                   int n) {
  const double r = sums.radius;
  if (sums.translation_step() <= sums.rotation_step()) {
    b.key = "contact.kn", b.value = format("%g N/m", c.kn);
    b.what = format("the translation of a %g m disc", r);
    return;
  }
  b.what = format("the rotation of a %g m disc", r);
  const double z2 = 2.0 * n, inertia = sums.inertia;
  const double m_eff = 0.5 * sums.mass;
  const double cs = 2.0 * c.damping_ratio * std::sqrt(m_eff * c.ks);
  const double t_ks = damped_step_limit(z2 * c.ks * r * r / inertia, z2 * cs * r * r / inertia);
  const double t_kr = rolling ? damped_step_limit(z2 * c.kr / inertia, 0.0) : inf;
  const double t_eta = rolling ? damped_step_limit(0.0, z2 * c.eta_r / inertia) : inf;
  if (t_kr <= t_ks && t_kr <= t_eta) {
    b.key = "contact.kr", b.value = format("%g N m/rad", sc.contact.kr);
  } else if (t_eta <= t_ks) {
    b.key = "contact.eta_r", b.value = format("%g N m s/rad", sc.contact.eta_r);
  } else {
    b.key = "contact.ks", b.value = format("%g N/m", sc.contact.ks);
  }
}

// The smallest bound of a phase, for the discs of `probe` (one of each radius).
StepBound phase_bound(const Scene& sc, const Particles& probe, const Phase& ph) {
  const int z = static_cast<int>(sc.time.critical_coordination);
  StepBound best;
  best.step = inf;
  for (std::size_t k = 0; k < probe.size(); ++k) {
    // the disc among discs (first: in a tie it names the discs' law)
    DiscStepSums among = disc_sums(probe, k);
    among.add_disc_contacts(ph.discs, ph.rolling, z);
    if (const double t = among.step(); t < best.step) {
      best.step = t;
      name_disc_key(best, among, sc, ph.discs, ph.rolling, z);
    }
    // the disc at the walls: z contacts, walls_per_disc of them walls
    if (ph.walls_per_disc > 0) {
      const int w = std::min(ph.walls_per_disc, z);
      DiscStepSums at_wall = disc_sums(probe, k);
      at_wall.add_disc_contacts(ph.discs, ph.rolling, z - w).add_wall_contacts(ph.walls, ph.wall_rolling, w);
      if (const double t = at_wall.step(); t < best.step) {
        best.step = t;
        if (ph.wall_rolling && !ph.rolling && at_wall.rotation_step() < at_wall.translation_step()) {
          best.key = "wall.alpha";
          best.value = format("%g (the rolling spring contact.kr = %g N m/rad and dashpot contact.eta_r = %g N m s/rad "
                              "at the walls)",
                              sc.wall.alpha, sc.contact.kr, sc.contact.eta_r);
          best.what = format("the rotation of a %g m disc at a wall", probe.radius[k]);
        } else {
          name_disc_key(best, at_wall, sc, ph.discs, ph.rolling, z);
          best.what += " at a wall";
        }
      }
    }
  }
  if (ph.membranes) {
    // a chain disc between its two links, with z frictionless contacts with the specimen
    Particles one;
    one.add(0, 0, sc.membrane.radius, sc.membrane.density);
    DiscStepSums chain = disc_sums(one, 0);
    const ContactParams smooth = smooth_law(sc);
    chain.add_disc_contacts(smooth, false, z).add_links(sc.membrane.k_link, sc.membrane.damping_ratio, 2);
    if (const double t = chain.step(); t < best.step) {
      best.step = t;
      best.what = format("a %.4g kg membrane disc between two links", chain.mass);
      if (2.0 * sc.membrane.k_link >= z * smooth.kn) {
        best.key = "membrane.k_link", best.value = format("%g N/m", sc.membrane.k_link);
      } else {
        best.key = "membrane.radius",
        best.value = format("%g m (membrane.density = %g kg/m^3: a %.4g kg disc against contact.kn = %g N/m)",
                            sc.membrane.radius, sc.membrane.density, chain.mass, smooth.kn);
      }
    }
  }
  return best;
}

Phase preparation_phase(const Scene& sc) {
  Phase ph;
  ph.discs = preparation_law(sc);
  ph.rolling = false;
  // the rigid frame of the compaction: frictionless sides and platens at the preparation's
  // friction, no rolling resistance; then the membranes
  ph.walls = smooth_law(sc);
  ph.walls.mu = sc.preparation.friction;
  ph.walls_per_disc = 2;
  ph.membranes = true;
  return ph;
}

}  // namespace

StepBound preparation_bound(const Scene& sc, const Particles& probe) {
  return phase_bound(sc, probe, preparation_phase(sc));
}

double preparation_dt(const Scene& sc, const Particles& probe) {
  if (sc.preparation.dt > 0.0) return sc.preparation.dt;
  return std::min(2.0 * sc.time.dt, 0.85 * preparation_bound(sc, probe).step);
}

TimeSteps time_steps(const Scene& sc, const std::vector<double>& radii) {
  const std::string& bounds = sc.specimen.boundaries;
  Particles probe;
  for (double r : radii) probe.add(0, 0, r, sc.specimen.density);
  Phase compression;
  compression.discs = specimen_law(sc);
  compression.rolling = has_rolling(compression.discs);
  compression.walls = platen_law(sc);
  compression.wall_rolling = has_rolling(compression.walls);
  // the platens: a disc touches one; a box's corner discs two
  compression.walls_per_disc = bounds == "biaxial" ? 1 : bounds == "box" ? 2 : 0;
  compression.membranes = bounds == "biaxial";
  TimeSteps t;
  t.dt = sc.time.dt;
  t.limit = phase_bound(sc, probe, compression);
  t.critical = t.limit.step;
  if (bounds == "biaxial") {
    t.preparation_limit = preparation_bound(sc, probe);
    t.preparation_critical = t.preparation_limit.step;
    t.preparation = preparation_dt(sc, probe);
  }
  return t;
}

}  // namespace mdem
