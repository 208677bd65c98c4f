// Saving and loading a whole System (discs, contact history, walls, membranes) in a versioned,
// checksummed binary file: the reference assembly and checkpoints.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "mdem/system.hpp"

namespace mdem {

/// Extra named values stored beside the system (cycle counters, reference height, ...).
using StateMeta = std::map<std::string, double>;

/// Writes atomically (temp file + rename). Throws std::runtime_error naming the path.
void save_state(const std::filesystem::path& file, const System& sys, const StateMeta& meta);

/// Reads a file written by save_state into sys (its params are left as they are; the contact
/// history is merged at the next rebuild). Throws std::runtime_error for a missing, truncated,
/// corrupt (checksum) or foreign (magic, version) file.
StateMeta load_state(const std::filesystem::path& file, System& sys);

/// FNV-1a 64-bit hash of a string, as 16 hex digits (cache keys).
std::string hash_hex(const std::string& text);

}  // namespace mdem
