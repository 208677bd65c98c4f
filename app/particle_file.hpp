// Reading a specimen from a CSV particle file: one disc per row, x, y, r[, vx, vy, omega] in SI
// units (m, m/s, rad/s). Lines starting with '#' and blank lines are skipped; a first line that is
// not numeric is a header. A header whose first column is `id` adds an id column in front
// (id, x, y, r[, vx, vy, omega]; unique integers): mdem then numbers the discs in id order.
#pragma once

#include <filesystem>
#include <vector>

#include "mdem/biaxial/specimen.hpp"

namespace mdem {

/// The discs of a file: x, y, r (m) and vx, vy, omega (m/s, rad/s; zero when not given).
using ParticleFile = DiscSet;

/// Reads and checks a particle file. Throws InputError (biaxial_run.hpp) naming the file and the
/// row for a malformed row, a non-finite or non-positive value, a duplicate id, coincident centres,
/// or two discs overlapping by more than half the smaller radius (such a pair would explode at the
/// first step).
ParticleFile read_particle_file(const std::filesystem::path& file);

}  // namespace mdem
