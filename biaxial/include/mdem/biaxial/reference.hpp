// The reference assembly: the specimen prepared to p0 (phases.hpp) that every compression of a
// scene starts from, whatever its alpha and its loading, as in the paper.
#pragma once

#include <string>

#include "mdem/scene.hpp"

namespace mdem {

/// The text that identifies a scene's reference assembly: the preparation's version and the value
/// of every key that shapes it (not alpha, the loading but p0, the tracers, output, analysis, run).
/// Two scenes with the same key prepare the same assembly bit for bit; the run folder's cache is
/// named after its hash (mdem/viz/state_io.hpp, reference_cache_name).
std::string reference_key(const Scene& s);

}  // namespace mdem
