#include "mdem/threading.hpp"

#include <algorithm>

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
  if (settle_ > 0) {
    --settle_;
    return;
  }
  seconds_ += seconds;
  ++cycles_;
  const bool brief = probing_ || short_;
  const bool full = cycles_ >= (brief ? probe_cycles : keep_cycles) ||
                    (cycles_ >= min_cycles && seconds_ >= (brief ? probe_seconds : keep_seconds));
  if (!full) return;
  double& now = per_cycle_[current_ == 1 ? 0 : 1];
  const double before = now;  // this count's last window (0: none)
  now = seconds_ / static_cast<double>(cycles_);
  cycles_ = 0;
  seconds_ = 0.0;
  short_ = false;
  const int other = current_ == 1 ? max_ : 1;
  if (probing_) {
    // keep the faster of the two (the probe's count if it was faster)
    probing_ = false;
    windows_ = 0;
    const double probed = now, kept = per_cycle_[other == 1 ? 0 : 1];
    if (kept < probed) change_count();  // back to the count kept, unless the probe's was faster
    // one thread clearly slower than all: the next probe later
    const bool clear = current_ == max_ && per_cycle_[0] > clear_margin * per_cycle_[1];
    interval_ = clear ? std::min(2 * interval_, max_probe_every) : probe_every;
    return;
  }
  if (before > 0.0 && now > clear_margin * before) {  // slower than its last window: probe now
    interval_ = probe_every;
    windows_ = interval_;
  }
  if (++windows_ >= interval_) {
    probing_ = true;
    change_count();
  }
}

void ThreadGovernor::change_count() {
  current_ = current_ == 1 ? max_ : 1;
  settle_ = settle_cycles;
}

}  // namespace mdem
