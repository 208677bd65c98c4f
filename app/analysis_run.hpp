// The analysis of a run folder (paper section 4; spec section 5): from the frames saved at every
// snapshot (stages/frame_NNNN.bin), the main shear band at the final stage, the observation bands
// traced back to the first stage, and per snapshot the rotation and strain increments since the
// previous stage, the disc and band stresses. Rewrites particles_NNNN.vtu with these fields and
// writes bands.csv and band.json. Runs when `mdem run` ends, or again with `mdem analyse DIR`.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "mdem/biaxial/analysis.hpp"
#include "mdem/scene.hpp"

namespace mdem {

/// stages/frame_NNNN.bin: the frame of snapshot k (same number as particles_NNNN.vtu).
std::string frame_file_name(int snapshot);

/// Versioned, checksummed, atomic.
void save_frame(const std::filesystem::path& file, const analysis::Frame& f);
/// Throws std::runtime_error for a missing, foreign, truncated or corrupt file.
analysis::Frame load_frame(const std::filesystem::path& file);

struct AnalysisResult {
  std::size_t snapshots = 0, stages = 0;
  double d50 = 0;               // m
  double neighbour_radius = 0;  // m
  double band_width = 0;        // m, of each observation band
  double band_length = 0;       // m, of each observation band along the main band (0: unbounded)
  analysis::BandLine band;      // the main shear band at the final stage
  std::vector<std::size_t> band_discs;  // discs in bands 1..n
};

/// Analyses the run folder `dir`. Throws std::runtime_error when it has fewer than two stage
/// frames or a frame is unreadable. `log` receives one line per step.
AnalysisResult analyse_run(const std::filesystem::path& dir, const Scene::Analysis& opt,
                           const std::function<void(const std::string&)>& log);

}  // namespace mdem
