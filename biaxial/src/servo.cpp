#include "mdem/biaxial/servo.hpp"

#include <algorithm>

#include "mdem/biaxial/measures.hpp"
#include "mdem/biaxial/platens.hpp"

namespace mdem {

void servo_walls(System& sys, bool sides, double target, double gain, double max_speed) {
  const double h = specimen_height(sys);
  const double width = specimen_area(sys) / h;
  // opposite walls move together, symmetrically, on their mean stress: two independent servos
  // would leave the rigid translation of the specimen uncontrolled (it drifts)
  auto pair = [&](std::uint32_t a, std::uint32_t b, double length, bool platens) {
    double load = sys.wall_load(a) + sys.wall_load(b);
    // a platen's load includes what the membrane end discs tied to it pass on
    if (platens) load += sys.membrane_wall_load(a) + sys.membrane_wall_load(b);
    const double stress = 0.5 * load / (length * thickness);
    const double nc = std::max<double>(
        1.0, 0.5 * static_cast<double>(sys.wall_contacts.touching(a) + sys.wall_contacts.touching(b)));
    double v = gain * (target - stress) * length * thickness / (sys.walls[a].law.kn * nc * sys.params.dt);
    v = std::clamp(v, -max_speed, max_speed);
    for (const std::uint32_t w : {a, b}) {
      Wall& wall = sys.walls[w].wall;
      wall.vx = v * wall.nx;
      wall.vy = v * wall.ny;
    }
  };
  pair(wall_bottom, wall_top, width, true);
  if (sides && sys.walls.size() >= 4) pair(wall_left, wall_right, h, false);
}

}  // namespace mdem
