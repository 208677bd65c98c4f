#include "mdem/biaxial/pair_classes.hpp"

#include "mdem/particles.hpp"

namespace mdem {

PairClasses biaxial_pair_classes() {
  PairClasses c;
  c.by_groups.fill(PairClass::boundary);
  const auto inner = static_cast<std::size_t>(Group::inner);
  c.by_groups[inner * PairClasses::groups + inner] = PairClass::specimen;
  c.links_excluded = true;
  return c;
}

}  // namespace mdem
