#include "mdem/threading.hpp"

namespace mdem {

ThreadGovernor::ThreadGovernor(int max_threads) : max_(std::max(max_threads, 1)), current_(max_) {
  windows_ = probe_every - 1;  // try the other count right after the first (short) window
}

double ThreadGovernor::seconds_per_cycle(int threads) const {
  return per_cycle_[threads == 1 ? 0 : 1];
}

void ThreadGovernor::measured(double seconds) {
  ++cycles_on_[current_ == 1 ? 0 : 1];
  if (max_ == 1) return;
  seconds_ += seconds;
  ++cycles_;
  const bool brief = probing_ || short_;
  const bool full = cycles_ >= (brief ? probe_cycles : keep_cycles) ||
                    (cycles_ >= min_cycles && seconds_ >= (brief ? probe_seconds : keep_seconds));
  if (!full) return;
  per_cycle_[current_ == 1 ? 0 : 1] = seconds_ / static_cast<double>(cycles_);
  cycles_ = 0;
  seconds_ = 0.0;
  short_ = false;
  const int other = current_ == 1 ? max_ : 1;
  if (probing_) {
    // keep the faster of the two (the probe's count if it was faster)
    probing_ = false;
    windows_ = 0;
    if (per_cycle_[other == 1 ? 0 : 1] < per_cycle_[current_ == 1 ? 0 : 1]) current_ = other;
    return;
  }
  if (++windows_ >= probe_every) {
    probing_ = true;
    current_ = other;
  }
}

}  // namespace mdem
