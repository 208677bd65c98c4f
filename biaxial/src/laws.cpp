#include "mdem/biaxial/laws.hpp"

#include <algorithm>

#include "mdem/biaxial/pair_classes.hpp"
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

double preparation_critical_dt(const Scene& sc, const Particles& probe) {
  ContactParams prep = specimen_law(sc);
  prep.alpha = prep.moment_cohesion = 0.0;
  prep.mu = std::max(sc.preparation.friction, sc.contact.mu);  // compaction, then consolidation
  return critical_time_step(prep, probe, false, static_cast<int>(sc.time.critical_coordination));
}

double preparation_dt(const Scene& sc, const Particles& probe) {
  if (sc.preparation.dt > 0.0) return sc.preparation.dt;
  return std::min(2.0 * sc.time.dt, 0.85 * preparation_critical_dt(sc, probe));
}

TimeSteps time_steps(const Scene& sc, const std::vector<double>& radii) {
  const bool biaxial = sc.specimen.boundaries == "biaxial";
  Particles probe;
  for (double r : radii) probe.add(0, 0, r, sc.specimen.density);
  if (biaxial) probe.add(0, 0, sc.membrane.radius, sc.membrane.density);
  const ContactParams law = specimen_law(sc);
  TimeSteps t;
  t.dt = sc.time.dt;
  t.critical = critical_time_step(law, probe, has_rolling(law), static_cast<int>(sc.time.critical_coordination));
  if (biaxial) {
    t.preparation = preparation_dt(sc, probe);
    t.preparation_critical = preparation_critical_dt(sc, probe);
  }
  return t;
}

}  // namespace mdem
