#include "mdem/biaxial/reference.hpp"

#include "mdem/format.hpp"

namespace mdem {

std::string reference_key(const Scene& s) {
  // bump when the preparation changes, so that no stale cached assembly is reused
  // v4: sums in id/key order; v5: the fast preparation (a shrunk generation frame, 2 dt, a short
  // growth, compaction to 1 %)
  constexpr const char* preparation_version = "mdem reference assembly v5\n";
  // the values only (comments must not change the key), without the keys that do not shape the
  // assembly: neither their values nor their defaults enter it; of the loading only p0 does
  // a particle file's discs keep their coordinates (before: shifted to start at the origin)
  const char* file_discs = s.specimen.file.empty() ? "" : "file discs at their own coordinates\n";
  return preparation_version + std::string(file_discs) +
         scene_values(s, {"tracers", "output", "run", "analysis", "loading", "contact.alpha",
                          "contact.moment_cohesion", "contact.rolling_lever", "contact.rolling_length",
                          "wall.alpha"}) +
         format("loading.confining_pressure = %.17g\n", s.loading.confining_pressure);
}

}  // namespace mdem
