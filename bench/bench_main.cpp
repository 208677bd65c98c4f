// The benchmark driver: Google Benchmark's main, plus the input and machine in the context block.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdio>
#include <string>

#include "packing.hpp"

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::string error;
  if (const mdem::bench::Prepared* p = mdem::bench::prepared(error)) {
    benchmark::AddCustomContext("mdem_packing", mdem::bench::packing_path());
    benchmark::AddCustomContext("mdem_discs", std::to_string(p->particles.size()));
    benchmark::AddCustomContext("mdem_candidate_pairs", std::to_string(p->contacts.size()));
    benchmark::AddCustomContext("mdem_touching_contacts", std::to_string(p->touching));
    benchmark::AddCustomContext("mdem_mean_overlap_m", std::to_string(p->mean_overlap));
    benchmark::AddCustomContext("mdem_max_overlap_m", std::to_string(p->max_overlap));
  } else {
    std::fprintf(stderr, "mdem bench: %s\n", error.c_str());
    benchmark::AddCustomContext("mdem_packing", "missing: " + error);
  }
  {  // the law and step every full-cycle benchmark runs (bench/lammps_ab.py checks LAMMPS's)
    const mdem::SystemParams sp = mdem::bench::table1_system(5.0, mdem::Kernel::fast);
    const mdem::ContactParams& c = sp.specimen;
    char law[320];
    std::snprintf(law, sizeof law,
                  "kn=%.17g ks=%.17g kr=%.17g damping_ratio=%.17g eta_r=%.17g mu=%.17g "
                  "density=%.17g dt=%.17g skin=%.17g",
                  c.kn, c.ks, c.kr, c.damping_ratio, c.eta_r, c.mu, mdem::bench::packing_density,
                  sp.dt, sp.skin);
    benchmark::AddCustomContext("mdem_table1", law);
  }
  benchmark::AddCustomContext("mdem_omp_max_threads", std::to_string(omp_get_max_threads()));
  benchmark::AddCustomContext("mdem_compiler", MDEM_COMPILER);
  benchmark::AddCustomContext("mdem_cxx_flags", MDEM_CXX_FLAGS);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
