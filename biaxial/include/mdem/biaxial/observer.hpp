// What the biaxial test tells its driver while it runs, and where the driver steps in: the log, the
// progress of each phase, the end of every preparation cycle (checkpoints, signals), and in the
// compression (or an open scene's run) the history rows, the snapshots, the evidence of a failure
// and the end of every cycle (checkpoints). Every hook does nothing by default; app/ implements them with files.
#pragma once

#include <string>

#include "mdem/biaxial/measures.hpp"
#include "mdem/system.hpp"

namespace mdem {

struct CompressionState;  // compression.hpp
struct PreparationState;  // phases.hpp
struct OpenRecord;        // open_run.hpp

/// One measured cycle of the compression: what history.csv and a snapshot record.
struct Record {
  double cycle = 0;           // -, compression cycles done
  double time = 0;            // s, since the start of the compression
  double eps11 = 0;           // -, axial strain, compression positive
  double epsv = 0;            // -, volumetric strain (A0 - A)/A0, compression positive
  double ratio = 0;           // -, sigma11/sigma22 (0 when sigma22 = 0)
  double boundary_ratio = 0;  // -, platen stress / p0 (0 without platens)
  double membrane_share = 0;  // -, axial load through the membrane ends / total axial load
  BiaxialMeasures m;
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;

  /// A line of what the run did, phase by phase.
  virtual void log(const std::string& line) { (void)line; }
  /// The progress of `phase`: the fraction done, the cycles still to run (an estimate), a detail
  /// and the cycles per second so far. Called often: throttle it.
  virtual void progress(const std::string& phase, double fraction, double remaining_cycles,
                        const std::string& detail, double cycles_per_second) {
    (void)phase, (void)fraction, (void)remaining_cycles, (void)detail, (void)cycles_per_second;
  }
  /// The phase whose progress was shown is over.
  virtual void phase_done() {}
  /// The end of a preparation cycle (sys is between two cycles, s where the preparation is): the
  /// checkpoints; may throw to stop the preparation.
  virtual void after_preparation_cycle(System& sys, const PreparationState& s) { (void)sys, (void)s; }

  /// A history row of the compression.
  virtual void record(const System& sys, const Record& r) { (void)sys, (void)r; }
  /// A snapshot: of output.stages[stage], or an extra one (stage -1).
  virtual void snapshot(const System& sys, const Record& r, int stage) { (void)sys, (void)r, (void)stage; }
  /// A disc escaped: the run fails right after this, with the system as it was found.
  virtual void escaped(const System& sys, const Record& r) { (void)sys, (void)r; }
  /// A history row and a snapshot of an open scene (open_run.hpp).
  virtual void record_open(const System& sys, const OpenRecord& r) { (void)sys, (void)r; }
  virtual void snapshot_open(const System& sys, const OpenRecord& r) { (void)sys, (void)r; }
  /// The end of a compression cycle (or an open scene's): s.cycle cycles are done (checkpoints;
  /// may throw to stop).
  virtual void after_cycle(System& sys, const CompressionState& s) { (void)sys, (void)s; }
  /// Appended to the message of a failure in the compression (e.g. which checkpoint is kept).
  [[nodiscard]] virtual std::string failure_note() const { return {}; }
};

}  // namespace mdem
