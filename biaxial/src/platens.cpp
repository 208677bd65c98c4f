#include "mdem/biaxial/platens.hpp"


namespace mdem {

std::vector<WallSpec> frame_walls(double x0, double y0, double x1, double y1, const ContactParams& platen,
                                  const ContactParams& side) {
  const std::uint8_t inner = 1u << static_cast<unsigned>(Group::inner);
  std::vector<WallSpec> w(4);
  w[wall_bottom] = {Wall{x0, y0, 0, 1, 0, 0}, platen, inner};
  w[wall_top] = {Wall{x0, y1, 0, -1, 0, 0}, platen, inner};
  w[wall_left] = {Wall{x0, y0, 1, 0, 0, 0}, side, inner};
  w[wall_right] = {Wall{x1, y0, -1, 0, 0, 0}, side, inner};
  return w;
}

std::vector<WallSpec> frame_walls(double width, double height, const ContactParams& platen,
                                  const ContactParams& side) {
  return frame_walls(0.0, 0.0, width, height, platen, side);
}

}  // namespace mdem
