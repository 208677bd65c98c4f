// The main job: the paper's biaxial test from a scene, into a run folder. The protocol (phases,
// servo, membranes, loading, measures) is the biaxial module's (mdem/biaxial/*.hpp); this driver
// adds the files around it: the reference assembly's cache, the run folder (scene.toml, log.txt,
// reference.state and .json, history.csv, snapshots and their analysis frames, final.state,
// summary.json), the checkpoints every output.checkpoint_every cycles and on SIGINT/SIGTERM
// (checkpoint.hpp) and their resume, and the progress line.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>

#include "mdem/biaxial/phases.hpp"
#include "mdem/scene.hpp"
#include "mdem/system.hpp"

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
  // tests: called after each preparation cycle's integration, before its checkpoint
  std::function<void(System&, const PreparationState&)> after_preparation_cycle;
};

/// Raised for input the run cannot use (exit code 2); other std::exceptions are run failures.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs the scene (with opt.resume: goes on from the checkpoint in opt.out, of its preparation or
/// its compression, as mdem run or mdem prepare wrote it; the scene must be the one the run started
/// with). Returns 0 on success; throws InputError, Interrupted
/// (checkpoint.hpp) or std::runtime_error.
int run_scene(const Scene& scene, const RunOptions& opt);

/// What `mdem check` and every run check of a scene before anything is written: the boundaries
/// against the particle file, the file itself, every time step against its critical one (printed on
/// `info`, with the key that sets it), the generation frame against the count (a loose cloud: a
/// warning on `warn` with the compaction's expected cycles). Throws InputError.
void check_scene(const Scene& scene, std::ostream& info, std::ostream& warn);

/// hash_hex of the bytes of the scene's particle file ("" for a generated specimen): part of its
/// reference assembly's cache key (reference_cache_name).
std::string particle_file_hash(const Scene& sc);

}  // namespace mdem
