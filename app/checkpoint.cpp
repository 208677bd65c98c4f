#include "checkpoint.hpp"

#include "mdem/format.hpp"

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace mdem {

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
  g_signal = sig;
  // SA_RESETHAND: the next one takes the default action (ends the process at once)
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa = {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return g_signal; }

void request_interrupt(int sig) { g_signal = sig; }

// ---------------------------------------------------------------------------------------------

StateMeta LoopState::to_meta() const {
  // every value is an integer below 2^53 or a double: exact in a double
  return {{"cycle", static_cast<double>(cycle)},
          {"next_stage", static_cast<double>(next_stage)},
          {"peak_ratio", peak_ratio},
          {"eps_at_peak", eps_at_peak},
          {"peak_boundary_ratio", peak_boundary_ratio},
          {"eps_at_boundary_peak", eps_at_boundary_peak},
          {"max_membrane_share", max_membrane_share},
          {"h0", h0},
          {"a0", a0},
          {"platen_speed", platen_speed},
          {"preparation_cycles", static_cast<double>(preparation_cycles)},
          {"tracers", static_cast<double>(tracers)},
          {"reference_from_cache", reference_from_cache ? 1.0 : 0.0},
          {"preparation_seconds", preparation_seconds},
          {"snapshots", static_cast<double>(snapshots)},
          {"last_snapshot_time", last_snapshot_time},
          {"history_bytes", static_cast<double>(history_bytes)},
          {"step", static_cast<double>(step)},
          {"holding", holding ? 1.0 : 0.0},
          {"hold_cycles", static_cast<double>(hold_cycles)},
          {"holds_at_max", static_cast<double>(holds_at_max)},
          {"initial_kinetic_energy", initial.kinetic_energy},
          {"initial_rotational_energy", initial.rotational_energy},
          {"initial_contacts", static_cast<double>(initial.contacts)},
          {"initial_coordination", initial.coordination},
          {"initial_sliding_fraction", initial.sliding_fraction},
          {"initial_rolling_slip_fraction", initial.rolling_slip_fraction},
          {"initial_momentum_x", initial.momentum_x},
          {"initial_momentum_y", initial.momentum_y},
          {"initial_angular_momentum", initial.angular_momentum}};
}

LoopState LoopState::from_meta(const StateMeta& meta) {
  auto get = [&](const char* key) {
    const auto it = meta.find(key);
    if (it == meta.end()) throw std::runtime_error(std::string("the checkpoint has no loop variable ") + key);
    return it->second;
  };
  auto count = [&](const char* key) {
    const double v = get(key);
    if (!(v >= 0 && v < 9.0e15 && v == std::floor(v)))
      throw std::runtime_error(std::string("the checkpoint's loop variable ") + key + " = " + format("%g", v) +
                               " is not a count");
    return static_cast<std::int64_t>(v);
  };
  LoopState s;
  s.cycle = count("cycle");
  s.next_stage = count("next_stage");
  s.peak_ratio = get("peak_ratio");
  s.eps_at_peak = get("eps_at_peak");
  s.peak_boundary_ratio = get("peak_boundary_ratio");
  s.eps_at_boundary_peak = get("eps_at_boundary_peak");
  s.max_membrane_share = get("max_membrane_share");
  s.h0 = get("h0");
  s.a0 = get("a0");
  s.platen_speed = get("platen_speed");
  s.preparation_cycles = count("preparation_cycles");
  s.tracers = count("tracers");
  s.reference_from_cache = get("reference_from_cache") != 0.0;
  s.preparation_seconds = get("preparation_seconds");
  s.snapshots = count("snapshots");
  s.last_snapshot_time = get("last_snapshot_time");
  s.history_bytes = count("history_bytes");
  s.step = count("step");
  s.holding = get("holding") != 0.0;
  s.hold_cycles = count("hold_cycles");
  s.holds_at_max = count("holds_at_max");
  s.initial.kinetic_energy = get("initial_kinetic_energy");
  s.initial.rotational_energy = get("initial_rotational_energy");
  s.initial.contacts = static_cast<std::size_t>(count("initial_contacts"));
  s.initial.coordination = get("initial_coordination");
  s.initial.sliding_fraction = get("initial_sliding_fraction");
  s.initial.rolling_slip_fraction = get("initial_rolling_slip_fraction");
  s.initial.momentum_x = get("initial_momentum_x");
  s.initial.momentum_y = get("initial_momentum_y");
  s.initial.angular_momentum = get("initial_angular_momentum");
  return s;
}

// ---------------------------------------------------------------------------------------------

StateMeta preparation_meta(const PreparationState& s, double seconds) {
  return {{"phase_cycle", static_cast<double>(s.cycle)},
          {"phase_stable_checks", static_cast<double>(s.stable)},
          {"servo_target", s.target},
          {"preparation_seconds", seconds}};
}

PreparationState preparation_from_meta(const StateMeta& meta, int phase) {
  auto get = [&](const char* key) {
    const auto it = meta.find(key);
    if (it == meta.end()) throw std::runtime_error(std::string("the checkpoint has no preparation variable ") + key);
    return it->second;
  };
  auto count = [&](const char* key) {
    const double v = get(key);
    if (!(v >= 0 && v < 9.0e15 && v == std::floor(v)))
      throw std::runtime_error(std::string("the checkpoint's preparation variable ") + key + " = " +
                               format("%g", v) + " is not a count");
    return static_cast<std::int64_t>(v);
  };
  PreparationState s;
  s.phase = phase;
  s.cycle = count("phase_cycle");
  s.stable = count("phase_stable_checks");
  s.target = get("servo_target");
  return s;
}

Checkpointer::Checkpointer(fs::path run_dir, std::int64_t every, std::string scene_text, StateLabels labels)
    : dir_(std::move(run_dir)), every_(every), scene_(std::move(scene_text)), labels_(std::move(labels)) {}

void Checkpointer::save(const System& sys, const LoopState& ls) {
  const auto t0 = std::chrono::steady_clock::now();
  check_finite(sys, cycle_name_ == "cycle" ? "run" : "compress",
               " (" + cycle_name_ + " " + std::to_string(ls.cycle) + ")" + kept());
  StateLabels labels = labels_;
  labels["scene"] = scene_;
  labels["phase"] = "compress";
  labels["history"] = history_hash(dir_ / "history.csv", ls.history_bytes);
  save_checkpoint(file(), sys, ls.to_meta(), labels);
  last_cycle_ = ls.cycle;
  save_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (const int sig = interrupt_signal())
    throw Interrupted(sig, std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal") +
                               " after " + cycle_name_ + " " + std::to_string(ls.cycle) + ": checkpoint written to " +
                               file().string() + "; continue with: mdem run --resume " + dir_.string());
}

void Checkpointer::save_preparation(const System& sys, const PreparationState& s, double seconds,
                                    const std::string& resume_command) {
  const std::string phase = phase_name(s.phase);
  const std::string where = format("preparation cycle %llu (%s, cycle %lld of the phase)",
                                   static_cast<unsigned long long>(sys.cycle), phase.c_str(),
                                   static_cast<long long>(s.cycle));
  check_finite(sys, phase, " (" + where + ")");
  StateLabels labels = labels_;
  labels["scene"] = scene_;
  labels["phase"] = phase;
  save_checkpoint(file(), sys, preparation_meta(s, seconds), labels);
  if (const int sig = interrupt_signal())
    throw Interrupted(sig, std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal") +
                               " while preparing the reference assembly, after " + where +
                               ": checkpoint written to " + file().string() + "; continue with: " + resume_command +
                               " " + dir_.string());
}

std::string Checkpointer::kept() const {
  if (last_cycle_ < 0) return "; no checkpoint had been written";
  return "; the last good checkpoint (" + cycle_name_ + " " + std::to_string(last_cycle_) + ") is kept: " +
         file().string();
}

std::string history_hash(const fs::path& history, std::int64_t bytes) {
  std::ifstream in(history, std::ios::binary);
  std::string text(static_cast<std::size_t>(bytes), '\0');
  if (!in || !in.read(text.data(), bytes)) return {};
  return hash_hex(text);
}

std::string scene_changes(const std::string& now, const std::string& checkpoint) {
  // to_toml writes one "key = value  # comment" line per key under its [section]
  auto keys = [](const std::string& text) {
    std::map<std::string, std::string> out;
    std::istringstream in(text);
    std::string line, section;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (line[0] == '[') {
        section = line.substr(1, line.find(']') - 1);
        continue;
      }
      const auto eq = line.find(" = ");
      if (eq == std::string::npos) continue;
      std::string value = line.substr(eq + 3);
      // the value ends at the comment (strings are TOML-escaped: a '#' inside one is in quotes)
      bool quoted = false;
      std::size_t end = 0;
      for (; end < value.size(); ++end) {
        if (value[end] == '"' && (end == 0 || value[end - 1] != '\\')) quoted = !quoted;
        if (value[end] == '#' && !quoted) break;
      }
      value = value.substr(0, end);
      while (!value.empty() && value.back() == ' ') value.pop_back();
      out[section + "." + line.substr(0, eq)] = value;
    }
    return out;
  };
  const auto a = keys(now), b = keys(checkpoint);
  std::string diff;
  auto add = [&](const std::string& k, const std::string& va, const std::string& vb) {
    if (k == "run.threads") return;
    diff += (diff.empty() ? "" : "; ") + k + " = " + va + " (the checkpoint's run: " + vb + ")";
  };
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end()) add(k, v, "no such key");
    else if (it->second != v) add(k, v, it->second);
  }
  for (const auto& [k, v] : b)
    if (!a.contains(k)) add(k, "no such key", v);
  return diff;
}

}  // namespace mdem
