// Saving and loading a whole System (discs, contact history, walls, membranes) in a versioned,
// checksummed binary file: the reference assembly, the final state and checkpoints.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "mdem/scene.hpp"
#include "mdem/system.hpp"

namespace mdem {

/// Extra named values stored beside the system (cycle counters, reference height, ...).
using StateMeta = std::map<std::string, double>;

/// Writes atomically (temp file + fsync + rename). Throws std::runtime_error naming the path.
void save_state(const std::filesystem::path& file, const System& sys, const StateMeta& meta);

/// Reads a file written by save_state into sys (its params are left as they are; the contact
/// history is merged at the next rebuild). Throws std::runtime_error for a missing, truncated,
/// corrupt (checksum) or foreign (magic, version) file.
StateMeta load_state(const std::filesystem::path& file, System& sys);

/// Named strings stored beside the system in a checkpoint (the effective scene, hashes, ...).
using StateLabels = std::map<std::string, std::string>;

struct Checkpoint {
  StateMeta meta;      // the run's loop variables
  StateLabels labels;  // the scene it belongs to, ...
};

/// A checkpoint: a state file's content plus what makes a restart exact (the candidate pairs as
/// they are, the positions at the last rebuild: System::BuildState; the laws, time step and local
/// damping of the phase the system is in: SystemParams::specimen, boundary, dt, local_damping) and
/// the labels. Its own magic ("MDEMCKPT") and version (3), an FNV-1a checksum; written atomically
/// (temp file, fsync, rename).
void save_checkpoint(const std::filesystem::path& file, const System& sys, const StateMeta& meta,
                     const StateLabels& labels);

/// Reads a checkpoint into sys exactly as it was saved (of its params the laws, dt and local
/// damping are the checkpoint's; the skin, kernel, reordering and pair classes are left). Throws
/// std::runtime_error naming the file for a missing, truncated, corrupt or foreign one (a state
/// file, another format version, anything else).
Checkpoint load_checkpoint(const std::filesystem::path& file, System& sys);

/// FNV-1a 64-bit hash of a string, as 16 hex digits (cache keys).
std::string hash_hex(const std::string& text);

/// Where a run into `out` looks for (and caches) its reference assembly: run.cache, or
/// .mdem-cache beside the run folder (<out>/../.mdem-cache).
std::filesystem::path reference_cache_dir(const Scene& sc, const std::filesystem::path& out);

/// The cached reference assembly's file name in that folder, "reference-<key>.state": the key is a
/// hash of reference_key(sc) (mdem/biaxial/reference.hpp) and of the particle file's bytes
/// (`file_hash`, hash_hex of them; "" for a generated specimen).
std::string reference_cache_name(const Scene& sc, const std::string& file_hash = "");

}  // namespace mdem
