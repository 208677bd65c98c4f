// How the biaxial test stops when its state goes bad: the first NaN or infinity found in the
// system, named with its disc, quantity and cycle, and a force pass that says where it failed.
#pragma once

#include <stdexcept>
#include <functional>
#include <string>

#include "mdem/system.hpp"

namespace mdem {

/// A disc or wall holds a NaN or an infinity (a run failure, exit code 1).
class NonFiniteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "" when every value of the system is finite (its discs' state and forces, the contact
/// histories and forces, the walls, the membranes); otherwise what is not, as
/// first_non_finite(sys).message() (mdem/health.hpp) words it, e.g. "disc 17: vx = nan".
std::string find_non_finite(const System& sys);

/// Throws NonFiniteError "<phase>: disc 17: vx = nan at cycle 1234<where>" if find_non_finite
/// finds something.
void check_finite(const System& sys, const std::string& phase, const std::string& where = "");

/// Throws what compute_forces_checked does for a cycle that failed with e (non-finite values first).
[[noreturn]] void throw_cycle_failure(const System& sys, const std::string& phase, const std::runtime_error& e,
                                      const std::string& where);

/// The force pass; a failure there (the cell list refuses non-finite positions) is reported with
/// the disc and the quantity that is not finite, the phase, the cycle and where(), whose text is
/// made only when it is needed.
template <class Where>
void compute_forces_checked(System& sys, const std::string& phase, const Where& where) {
  try {
    sys.compute_forces();
  } catch (const std::runtime_error& e) {
    throw_cycle_failure(sys, phase, e, where());
  }
}

/// A whole cycle (System::step: compute_forces() then integrate() in one pass, the same bits), with
/// compute_forces_checked's report; where() makes the text of it only when it is needed. control:
/// what acts between the two (System::step's), if anything.
template <class Where>
void step_checked(System& sys, const std::string& phase, const Where& where,
                  const std::function<void()>& control = nullptr) {
  try {
    sys.step(control);
  } catch (const std::runtime_error& e) {
    throw_cycle_failure(sys, phase, e, where());
  }
}

}  // namespace mdem
