// The benchmark input: the 15840-disc dense packing that the LAMMPS peer timed
// (bench/data/packing.data, from shared/peers/lammps), loaded into mdem, and the contact state built from it.
//
// The packing is periodic in LAMMPS. mdem has no periodic images, so the discs are taken as they
// are: the discs along the four edges simply have fewer contacts (and, in a full cycle, the edge
// discs are pushed outwards since nothing confines them).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "mdem/cell_list.hpp"
#include "mdem/contact_law.hpp"
#include "mdem/contacts.hpp"
#include "mdem/particles.hpp"
#include "mdem/system.hpp"

namespace mdem::bench {

/// kg/m^3: disc mass rho pi r^2 (1 m); Table 1's (the default scene's specimen.density).
extern const double packing_density;

/// Table 1 of the spec (mdem::table1_law: the default scene's contact law; k_n 1e8 N/m, k_s 1e7
/// N/m, k_r 700 N m/rad, zeta 0.05, eta_r 1e-2 N m s/rad, mu 0.49), with the rolling-resistance
/// coefficient alpha (-) given.
ContactParams table1_law(double alpha);
/// The same law for specimen and boundary pairs, the default scene's dt (1e-5 s), skin (1e-3 m) and
/// reordering, the given kernel.
SystemParams table1_system(double alpha, Kernel kernel);

/// $MDEM_PACKING if set, else bench/data/packing.data in the source tree.
std::string packing_path();

struct Packing {
  std::string path;
  Particles particles;  // in the file's id order (mdem id k = k-th smallest LAMMPS id), at the
                        // file's (near-zero) velocities
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;  // m, the LAMMPS box
};

/// The packing, read once. Returns nullptr and sets `error` if it cannot be read.
const Packing* packing(std::string& error);

/// k x k copies of the periodic packing, copy (a, b) shifted by (a Lx, b Ly), in one box k Lx by
/// k Ly: the copies meet as the periodic images did, so only the outer edges are new. Ids are
/// renumbered (copy by copy, each in the original's order); velocities are copied.
Packing tiled_packing(const Packing& pk, int k);
/// The discs whose centres lie in the centred window of `area_fraction` of the box area (the
/// box's aspect ratio kept), that window as the box. Ids renumbered in the original's order.
Packing cropped_packing(const Packing& pk, double area_fraction);

/// The contact state the force kernels run on: the discs reordered into cell order (as
/// System::rebuild does), the cell list, the candidate pairs, the contact list, and one force
/// pass (alpha = 0, reference kernel) so that the results and the touching flags are set.
struct Prepared {
  Particles particles;
  CellList cells;
  std::vector<PairIndex> pairs;
  ContactList contacts;
  std::size_t touching = 0;  // touching contacts after the force pass
  double mean_overlap = 0;   // m, over touching contacts
  double max_overlap = 0;    // m
  double cell_size = 0;      // m, 2 r_max + skin
};

/// Built once from packing(). Returns nullptr and sets `error` if the packing cannot be read.
const Prepared* prepared(std::string& error);

/// The discs within 2 r_max + skin of the LAMMPS box edges (those that had periodic partners),
/// with their initial positions. restore() puts them back there at rest: held after every step,
/// they confine the interior in the packing's static state (bench_cycle.cpp explains why).
struct Frame {
  std::vector<std::uint32_t> ids;
  std::vector<double> x, y;  // m
  void restore(Particles& p) const;
  /// The same after a step of `sys`, each disc put back by the thread that moves it in sys's
  /// thread layout (the parts of thread t of the team), in one parallel region: done by one
  /// thread, the writes to the other thread's discs made it read those lines back across the
  /// cores in its next contact pass (BM_system_step on 2 threads 145-149 us a cycle against 129,
  /// Zen 5, far placement: 17-20 us that were the harness's, not the cycle's; LAMMPS's ranks
  /// each fix their own atoms). The same values either way.
  void restore(System& sys) const;

 private:
  /// Frame disc f (array index k) at its place, at rest.
  void put_back(Particles& p, std::size_t f, std::uint32_t k) const;
};
Frame edge_frame(const Packing& pk, double skin);

}  // namespace mdem::bench
