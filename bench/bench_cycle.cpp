// Family (e): one full System cycle (System::step, no walls, no membranes) on the packing:
// neighbour check (and a rebuild when a disc moved more than half the skin), contact-wise force
// pass, gather, leapfrog.
//
// The packing is in equilibrium under ~1.3e5 Pa only with its periodic images. Taken as it is,
// with nothing at its edges, it decompresses: an unloading wave runs in from the edges at the
// sound speed (~200 m/s, i.e. ~2 mm a cycle) and within 1000 cycles almost every contact opens
// (measured: 28.7k touching contacts at the start, a few hundred at the end). So two setups:
//   frame 0  free: the discs as they are (the state changes while it is timed; not comparable)
//   frame 1  held frame: the discs within 2 r_max + skin of the LAMMPS box edges (those that had
//            periodic partners) are put back at their initial position, at rest, after every
//            step. The interior then keeps the LAMMPS static state, like LAMMPS's timed run.
//            The restore (~700 discs, a few us) is inside the timed region.
// Each repetition starts again from the packing and runs a fixed number of cycles, so that every
// repetition does the same work. Counters: disc-cycles/s, time per candidate pair and cycle,
// touching contacts at the end, and rebuilds per cycle (LAMMPS: 6 in 5000 static steps).
#include <algorithm>

#include "bench_common.hpp"
#include "mdem/system.hpp"

namespace mdem::bench {
namespace {

constexpr int timed_cycles = 1000;  // per repetition

// arg 0 alpha (-), arg 1 kernel (0 reference, 1 fast), arg 2 threads (0: adapted, up to the
// cores), arg 3 frame (0 free, 1 held)
void BM_system_step(benchmark::State& state) {
  const Packing* pk = packing_or_skip(state);
  if (!pk) return;
  const double alpha = static_cast<double>(state.range(0));
  const Kernel kernel = state.range(1) ? Kernel::fast : Kernel::reference;
  const bool adapt = use_threads(state, static_cast<int>(state.range(2)));
  const bool held = state.range(3) != 0;
  time_cycles(state, *pk, alpha, kernel, held, adapt);
}
BENCHMARK(BM_system_step)
    ->ArgNames({"alpha", "fast", "threads", "frame"})
    ->Args({5, 0, 1, 1})
    ->ArgsProduct({{0, 5}, {1}, {1, 2}, {1}})
    ->ArgsProduct({{5}, {1}, {1, 2}, {0}})
    ->Args({5, 1, 0, 1})  // threads 0: the count chosen cycle by cycle (SystemParams::adapt_threads)
    ->Iterations(timed_cycles)
    ->UseRealTime()->Apply(spread_statistics)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mdem::bench
