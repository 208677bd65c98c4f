#include "mdem/biaxial/servo.hpp"

#include <algorithm>
#include <cmath>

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

double corrected_target(double target, double p0, const BiaxialMeasures& m) {
  const double boundary = m.platen_stress + m.membrane_load / (m.area / m.height * thickness);
  if (m.sigma(1, 1) > 0 && boundary > 0)
    return std::clamp(target * (1.0 + 0.5 * (p0 / m.sigma(1, 1) - 1.0)), 0.8 * p0, 1.2 * p0);
  return target;
}

Equilibrium equilibrium_criterion(const Scene& sc, bool membranes) {
  const auto& p = sc.preparation;
  const bool loose = !membranes && p.compact_tolerance > 0.0;
  Equilibrium e;
  e.membranes = membranes;
  e.stress_tolerance = loose ? p.compact_tolerance : p.stress_tolerance;
  e.lateral_tolerance = membranes ? p.lateral_tolerance : e.stress_tolerance;
  e.unbalanced_tolerance = loose ? std::max(p.compact_tolerance, p.unbalanced_tolerance) : p.unbalanced_tolerance;
  return e;
}

bool Equilibrium::holds(const BiaxialMeasures& m, double p0) const {
  const double e11 = std::abs(m.sigma(1, 1) / p0 - 1), e22 = std::abs(m.sigma(0, 0) / p0 - 1);
  const double ep = membranes ? 0.0 : std::abs(m.platen_stress / p0 - 1);
  const double es = membranes ? 0.0 : std::abs(m.side_stress / p0 - 1);
  const double tol = stress_tolerance;
  return e11 < tol && e22 < lateral_tolerance && ep < tol && es < tol && m.unbalanced_ratio < unbalanced_tolerance;
}

}  // namespace mdem
