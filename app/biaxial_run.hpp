// The main job: the paper's biaxial test from a scene, into a run folder.
//
// Phases: generate (random discs, radius growth in the rigid frame) -> compact (servo on the four
// rigid walls at the preparation friction) -> consolidate (membranes replace the side walls,
// Table 1 friction, local damping) -> relax (no local damping) = the reference assembly, cached ->
// compress (platens at constant speed, sigma22 = p0 from the membranes) to the final strain,
// with a checkpoint every output.checkpoint_every cycles and on SIGINT/SIGTERM (checkpoint.hpp).
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "mdem/system.hpp"
#include "mdem/scene.hpp"

namespace mdem {

struct RunOptions {
  std::filesystem::path out = "run";  // the run folder
  bool force = false;                 // replace an existing run folder
  int progress = -1;                  // progress line on stderr: 1 on, 0 off, -1 when a terminal
  std::string scene_text;             // the effective scene as TOML (written into the run folder)
  bool resume = false;                // continue the interrupted run in `out` from its checkpoint
  bool prepare_only = false;          // stop once the reference assembly is ready (mdem prepare)
  // tests: called after each compression cycle's integration with the compression cycles done
  std::function<void(System&, std::int64_t)> after_cycle;
};

/// Raised for input the run cannot use (exit code 2); other std::exceptions are run failures.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The System a scene's run starts from, before any disc is added: time step, skin, reordering and
/// kernel from the scene.
System scene_system(const Scene& sc);

/// Where a run into `out` looks for (and caches) its reference assembly: run.cache, or
/// .mdem-cache beside the run folder (<out>/../.mdem-cache).
std::filesystem::path reference_cache_dir(const Scene& sc, const std::filesystem::path& out);

/// The cached reference assembly's file name in that folder, "reference-<key>.state": the key is a
/// hash of every scene value that shapes the assembly (not alpha, the loading, output, run, ...)
/// and of the particle file's bytes (`file_hash`, hash_hex of them; "" for a generated specimen).
std::string reference_cache_name(const Scene& sc, const std::string& file_hash = "");

/// The compression's contact laws: the scene's law between inner discs, the smooth (frictionless)
/// law for membrane contacts, no local damping.
void set_compression_laws(System& sys, const Scene& sc);

struct CompressionStart {
  double h0 = 0.0;            // m, specimen height
  double a0 = 0.0;            // m^2, specimen area
  double platen_speed = 0.0;  // m/s, closing speed of the two platens together (0: no platens)
  std::size_t tracers = 0;    // -, tracer discs flagged
};

/// Sets the paper's compression up on the reference assembly in sys (as loaded or prepared): the
/// platens' law, rotations zeroed, tracers flagged, the platens moving towards each other at
/// constant speed (axial_strain h0 over loading.cycles); the next force pass rebuilds. The
/// membranes keep the pressure they were prepared with; there is no servo. With
/// set_compression_laws, sys then runs the compression as run_scene does (cycles of
/// System::compute_forces + System::integrate; run_scene measures in between).
CompressionStart begin_compression(System& sys, const Scene& sc);

/// Runs the scene (with opt.resume: goes on from the checkpoint in opt.out; the scene must be the
/// one the run started with). Returns 0 on success; throws InputError, Interrupted
/// (checkpoint.hpp) or std::runtime_error.
int run_scene(const Scene& scene, const RunOptions& opt);

}  // namespace mdem
