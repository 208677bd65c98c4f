// The loading frame of the biaxial test. Platens are horizontal walls (bottom: wall 0, top: wall 1).
// During preparation the lateral boundaries are rigid walls (left: wall 2, right: wall 3);
// attach_membranes() (membranes.hpp) replaces them by chains of discs.
#pragma once

#include <cstdint>
#include <vector>

#include "mdem/boundaries.hpp"
#include "mdem/contact_law.hpp"

namespace mdem {

enum BiaxialWall : std::uint32_t { wall_bottom = 0, wall_top = 1, wall_left = 2, wall_right = 3 };

/// Four walls around [x0, x1] x [y0, y1] (m): platens with law `platen`, sides with law `side`.
/// All touch inner discs only.
std::vector<WallSpec> frame_walls(double x0, double y0, double x1, double y1, const ContactParams& platen,
                                  const ContactParams& side);
/// The same around [0, width] x [0, height].
std::vector<WallSpec> frame_walls(double width, double height, const ContactParams& platen,
                                  const ContactParams& side);

}  // namespace mdem
