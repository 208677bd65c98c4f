// What keeps a run from losing work: checkpoints of the preparation's phases and of the
// compression loop (every output.checkpoint_every cycles and on SIGINT/SIGTERM) and the loop
// variables they carry; a run whose discs hold a NaN or an infinity stops before it spoils a
// checkpoint (check_finite, mdem/biaxial/failures.hpp).
//
// A checkpoint is `<run>/checkpoint.state` (state_io.hpp: versioned, checksummed, written
// atomically): the System exactly as it is between two cycles, the loop variables (in the
// preparation its PreparationState, mdem/biaxial/phases.hpp; in the compression LoopState), the
// label "phase" (generate, compact, consolidate, relax or compress), the effective scene, the
// command (run or prepare), the particle file's hash and, in the compression, a hash of
// history.csv as it was then. `mdem run --resume DIR` restores all of it and goes on: a
// preparation to its reference assembly (cached as an uninterrupted one's, byte for byte the same),
// a compression after cutting history.csv and the .pvd series back to the checkpoint; the
// history.csv and final.state it ends with are bit-identical to an uninterrupted run's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>

#include "mdem/biaxial/compression.hpp"
#include "mdem/biaxial/failures.hpp"
#include "mdem/biaxial/open_run.hpp"
#include "mdem/biaxial/phases.hpp"
#include "mdem/system.hpp"
#include "mdem/viz/state_io.hpp"

namespace mdem {

/// SIGINT and SIGTERM set a flag that the run checks at the end of each cycle (it then writes a
/// checkpoint and stops); a second signal ends the process at once.
void install_interrupt_handlers();
/// The signal received since install_interrupt_handlers() (SIGINT, SIGTERM), or 0.
int interrupt_signal();
/// As if `sig` had been received (tests); 0 clears the flag.
void request_interrupt(int sig);

/// The run stopped on a signal after writing a checkpoint (or before there was anything to
/// checkpoint); main exits with 128 + signal (130 for SIGINT, 143 for SIGTERM).
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int sig, const std::string& what) : std::runtime_error(what), sig_(sig) {}
  [[nodiscard]] int signal() const { return sig_; }

 private:
  int sig_;
};

/// The variables of the run, all a checkpoint needs beside the System: the compression's loop
/// variables (mdem/biaxial/compression.hpp) and the run folder's.
struct LoopState : CompressionState {
  bool reference_from_cache = false;
  double preparation_seconds = 0.0;    // s
  std::int64_t snapshots = 0;          // -, VTU snapshots written
  double last_snapshot_time = -std::numeric_limits<double>::infinity();  // their .pvd time, % eps11
  std::int64_t history_bytes = 0;      // -, size of history.csv
  OpenMeasures initial;                // an open scene's measures at its first row (summary.json)

  [[nodiscard]] StateMeta to_meta() const;
  /// Throws std::runtime_error naming a missing key.
  static LoopState from_meta(const StateMeta& meta);
};

/// A preparation's checkpoint meta: its PreparationState and the seconds it had run (-).
StateMeta preparation_meta(const PreparationState& s, double seconds);
/// Throws std::runtime_error naming a missing or bad key. `phase` from the label "phase".
PreparationState preparation_from_meta(const StateMeta& meta, int phase);

/// Writes the checkpoints of one run folder.
class Checkpointer {
 public:
  /// every: cycles between checkpoints (0: only on a signal), counted from the start of the
  /// preparation (System::cycle) in the preparation and from the start of the compression in it.
  /// labels: stored in every checkpoint beside the scene and the phase (the command, the particle
  /// file's hash).
  Checkpointer(std::filesystem::path run_dir, std::int64_t every, std::string scene_text, StateLabels labels = {});

  /// Whether to write one once `cycle` cycles are done (every N, or a signal came).
  [[nodiscard]] bool due(std::int64_t cycle) const {
    return (every_ > 0 && cycle % every_ == 0) || interrupt_signal() != 0;
  }
  /// Checks that sys is finite (NonFiniteError otherwise: the last good checkpoint stays), writes
  /// the checkpoint, then throws Interrupted if a signal came.
  void save(const System& sys, const LoopState& ls);
  /// The same in the preparation: sys after preparation cycle sys.cycle, in state s, having run
  /// `seconds` (s) since the preparation began. `resume_command`: how to go on ("mdem run
  /// --resume" or "mdem prepare --resume").
  void save_preparation(const System& sys, const PreparationState& s, double seconds,
                        const std::string& resume_command);

  /// What the main loop's cycles are called in messages: "compression cycle" (default) or "cycle"
  /// (an open scene's run).
  void set_cycle_name(std::string name) { cycle_name_ = std::move(name); }
  /// The compression cycle of the last checkpoint in the folder (-1: none yet).
  [[nodiscard]] std::int64_t last_cycle() const { return last_cycle_; }
  void set_last_cycle(std::int64_t c) { last_cycle_ = c; }
  [[nodiscard]] std::filesystem::path file() const { return dir_ / "checkpoint.state"; }
  /// " (the last good checkpoint, compression cycle N, is kept: <file>)" or "(no checkpoint yet)".
  [[nodiscard]] std::string kept() const;
  /// s, the time save() took so far (the compression's checkpoints, with their fsyncs).
  [[nodiscard]] double save_seconds() const { return save_seconds_; }

 private:
  std::filesystem::path dir_;
  std::int64_t every_;
  std::string scene_;
  StateLabels labels_;
  std::string cycle_name_ = "compression cycle";
  std::int64_t last_cycle_ = -1;
  double save_seconds_ = 0.0;
};

/// The label of history.csv's first `bytes` bytes kept in a checkpoint ("" if the file is shorter).
std::string history_hash(const std::filesystem::path& history, std::int64_t bytes);

/// "" if the two effective scenes (to_toml texts) agree on every key but run.threads (results do
/// not depend on it), else the keys that differ with both values, e.g.
/// "contact.alpha = 1.0 (the checkpoint's run: 5.0)".
std::string scene_changes(const std::string& now, const std::string& checkpoint);

}  // namespace mdem
