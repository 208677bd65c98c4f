// Which law each pair of the biaxial test obeys, given to the contact list (SystemParams::pairs):
// two inner discs the specimen law (the scene's contact law); a pair with a membrane disc the
// boundary law (frictionless, no rolling resistance); the two neighbours of a membrane link none:
// they interact through the link only.
#pragma once

#include "mdem/contacts.hpp"

namespace mdem {

PairClasses biaxial_pair_classes();

}  // namespace mdem
