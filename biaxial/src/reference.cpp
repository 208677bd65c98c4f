#include "mdem/biaxial/reference.hpp"

namespace mdem {

std::string reference_key(const Scene& s) {
  // bump when the preparation changes, so that no stale cached assembly is reused
  // v4: sums in id/key order; v5: the fast preparation (a shrunk generation frame, 2 dt, a short
  // growth, compaction to 1 %)
  constexpr const char* preparation_version = "mdem reference assembly v5\n";
  Scene k = s;
  const Scene d;
  k.contact.alpha = d.contact.alpha;
  k.contact.moment_cohesion = d.contact.moment_cohesion;
  k.contact.rolling_lever = d.contact.rolling_lever;
  k.contact.rolling_length = d.contact.rolling_length;
  k.wall.alpha = d.wall.alpha;
  k.loading = d.loading;  // only p0 shapes the assembly
  k.loading.confining_pressure = s.loading.confining_pressure;
  k.tracers = d.tracers;
  k.output = d.output;  // output.checkpoint_every too: checkpoints do not change a trajectory
  k.run = d.run;
  k.analysis = d.analysis;
  return preparation_version + scene_values(k);  // values only: comments must not change the key
}

}  // namespace mdem
