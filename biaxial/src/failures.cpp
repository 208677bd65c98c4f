#include "mdem/biaxial/failures.hpp"

#include "mdem/health.hpp"

namespace mdem {

std::string find_non_finite(const System& sys) {
  const NonFinite bad = first_non_finite(sys);
  return bad ? bad.message() : std::string();
}

void check_finite(const System& sys, const std::string& phase, const std::string& where) {
  const std::string bad = find_non_finite(sys);
  if (bad.empty()) return;
  throw NonFiniteError(phase + ": " + bad + " at cycle " + std::to_string(sys.cycle) + where);
}

void throw_cycle_failure(const System& sys, const std::string& phase, const std::runtime_error& e,
                         const std::string& where) {
  check_finite(sys, phase, where);
  throw std::runtime_error(phase + ": " + e.what() + " at cycle " + std::to_string(sys.cycle) + where);
}

}  // namespace mdem
