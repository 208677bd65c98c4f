// Two discs pressed together by delta, through the installed kernels: the law's normal force
// k_n delta, the same through the contact list (cell list, candidate pairs, contact-wise pass,
// particle-wise gather), one leapfrog step (v = F dt/m), and the Table 1 law and a scene through
// the biaxial module. Exit code 0 when every number is as expected.
#include <cmath>
#include <cstdio>

#include "mdem/biaxial/laws.hpp"
#include "mdem/cell_list.hpp"
#include "mdem/contact_law.hpp"
#include "mdem/contacts.hpp"
#include "mdem/integrate.hpp"
#include "mdem/particles.hpp"
#include "mdem/scene.hpp"

namespace {
int failures = 0;
void expect(bool ok, const char* what, double got, double want) {
  if (ok) return;
  std::printf("consumer: %s: got %.17g, expected %.17g\n", what, got, want);
  ++failures;
}
}  // namespace

int main() {
  mdem::ContactParams law;  // an outside project sets its own law
  law.kn = 2.0e7;           // N/m
  law.ks = 5.0e6;           // N/m
  law.mu = 0.3;
  const double r = 0.01, delta = 1.0e-5, dt = 1.0e-6;  // m, m, s

  // the law alone: at rest, only the spring acts
  mdem::ContactGeometry g;
  g.nx = 1.0;
  g.delta = delta;
  g.arm_i = g.arm_j = r - 0.5 * delta;
  g.m_eff = 1.0;
  mdem::ContactHistory h;
  const mdem::ContactResult c = mdem::contact_law(law, g, h, dt);
  expect(std::abs(c.fn - law.kn * delta) <= 1e-12 * law.kn * delta, "contact_law fn", c.fn, law.kn * delta);

  // the contact list
  mdem::Particles p;
  p.add(0.0, 0.0, r, 2600.0);
  p.add(2.0 * r - delta, 0.0, r, 2600.0);
  mdem::CellList cells;
  const double skin = 1e-3;
  cells.build(p, 2.0 * r + skin);
  mdem::ContactList cl;
  cl.rebuild(p, mdem::candidate_pairs(p, cells, skin));
  mdem::pair_forces(law, mdem::variant_for(law), p, cl, 0, cl.size(), dt, mdem::Kernel::fast);
  mdem::gather_forces(p, cl);
  const double f = law.kn * delta;
  expect(cl.size() == 1, "pairs", static_cast<double>(cl.size()), 1.0);
  expect(std::abs(p.fx[1] - f) <= 1e-9 * f, "fx on disc 1", p.fx[1], f);
  expect(std::abs(p.fx[0] + f) <= 1e-9 * f, "fx on disc 0", p.fx[0], -f);

  // the integrator
  const double m = p.mass(1);
  mdem::leapfrog(p, dt, 0.0);
  expect(std::abs(p.vx[1] - f / m * dt) <= 1e-9 * f / m * dt, "vx after a step", p.vx[1], f / m * dt);

  // the biaxial module: Table 1 from the scene's table, a scene from TOML
  expect(mdem::table1_law(5.0).kn == 1.0e8 && mdem::table1_law(5.0).alpha == 5.0, "table1_law kn",
         mdem::table1_law(5.0).kn, 1.0e8);
  const mdem::Scene s = mdem::parse_scene("[contact]\nalpha = 1.5\n", "consumer.toml");
  expect(mdem::specimen_law(s).alpha == 1.5, "scene alpha", mdem::specimen_law(s).alpha, 1.5);

  std::printf("consumer: %s\n", failures ? "FAILED" : "ok");
  return failures ? 1 : 0;
}
