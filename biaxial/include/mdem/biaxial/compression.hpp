// The compression of the biaxial test on the reference assembly.
#pragma once

#include <cstddef>

#include "mdem/system.hpp"

namespace mdem {

/// Flags as tracers the inner discs whose centres lie within half_width of a grid of vertical
/// and horizontal lines `spacing` apart through the specimen's centre. Returns how many.
std::size_t flag_tracers(System& sys, double spacing, double half_width);

}  // namespace mdem
