// The benchmark driver: Google Benchmark's main, plus the input and machine in the context block.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "mdem/contacts.hpp"
#include "packing.hpp"

namespace mdem::bench {
namespace {
// "GenuineIntel family 6 model 167 (Intel(R) Xeon(R) Processor), 2 CPUs, AVX-512": the host, as
// docs/performance.md names it (lscpu's family and model, the widest SIMD).
std::string cpu_description() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, vendor = "?", family = "?", model = "?", name = "?", flags;
  int cpus = 0;
  auto value = [](const std::string& l) {
    const auto c = l.find(':');
    const auto v = c == std::string::npos ? std::string::npos : l.find_first_not_of(" \t", c + 1);
    return v == std::string::npos ? std::string() : l.substr(v);
  };
  while (std::getline(in, line)) {
    if (line.rfind("processor", 0) == 0) ++cpus;
    if (cpus > 1) continue;
    if (line.rfind("vendor_id", 0) == 0) vendor = value(line);
    else if (line.rfind("cpu family", 0) == 0) family = value(line);
    else if (line.rfind("model name", 0) == 0) name = value(line);
    else if (line.rfind("model", 0) == 0) model = value(line);
    else if (line.rfind("flags", 0) == 0) (flags = value(line)).push_back(' ');
  }
  flags.insert(flags.begin(), ' ');
  const char* simd = flags.find(" avx512f ") != std::string::npos ? "AVX-512"
                     : flags.find(" avx2 ") != std::string::npos  ? "AVX2"
                                                                   : "SSE";
  std::ostringstream out;
  out << vendor << " family " << family << " model " << model << " (" << name << "), " << cpus << " CPUs, " << simd;
  return out.str();
}
}  // namespace
}  // namespace mdem::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // MDEM_BENCH_TARGET=AVX2: every kernel on that SIMD target (mdem::use_simd_target)
  if (const char* want = std::getenv("MDEM_BENCH_TARGET")) {
    std::string choices;
    if (!mdem::use_simd_target(want, choices)) {
      std::fprintf(stderr, "MDEM_BENCH_TARGET=%s: not a SIMD target of this build and CPU (%s)\n", want, choices.c_str());
      return 2;
    }
  }
  // MDEM_BENCH_PREFETCH=never|always: the passes' software prefetching forced (mdem::use_prefetch)
  if (const char* want = std::getenv("MDEM_BENCH_PREFETCH")) {
    const std::string w = want;
    if (w != "never" && w != "always" && w != "automatic") {
      std::fprintf(stderr, "MDEM_BENCH_PREFETCH=%s: not one of never, always, automatic\n", want);
      return 2;
    }
    mdem::use_prefetch(w == "never" ? mdem::Prefetch::never : w == "always" ? mdem::Prefetch::always : mdem::Prefetch::automatic);
  }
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
  benchmark::AddCustomContext("mdem_cpu", mdem::bench::cpu_description());
  benchmark::AddCustomContext("mdem_simd_target", mdem::simd_target());
  benchmark::AddCustomContext("mdem_compiler", MDEM_COMPILER);
  benchmark::AddCustomContext("mdem_cxx_flags", MDEM_CXX_FLAGS);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
