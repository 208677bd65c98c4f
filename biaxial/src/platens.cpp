#include "mdem/biaxial/platens.hpp"


namespace mdem {

std::vector<WallSpec> frame_walls(double width, double height, const ContactParams& platen,
                                  const ContactParams& side) {
  const std::uint8_t inner = 1u << static_cast<unsigned>(Group::inner);
  std::vector<WallSpec> w(4);
  w[wall_bottom] = {Wall{0, 0, 0, 1, 0, 0}, platen, inner};
  w[wall_top] = {Wall{0, height, 0, -1, 0, 0}, platen, inner};
  w[wall_left] = {Wall{0, 0, 1, 0, 0, 0}, side, inner};
  w[wall_right] = {Wall{width, 0, -1, 0, 0, 0}, side, inner};
  return w;
}

}  // namespace mdem
