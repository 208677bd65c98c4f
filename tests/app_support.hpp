// Running the mdem binary from a test (tests/test_app_*.cpp): a child process with its stdout and
// stderr in files, its exit code (128 + signal when a signal ended it), and folder snapshots.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace mdem::test {

namespace fs = std::filesystem;

inline fs::path source_dir() {
  const char* s = std::getenv("MDEM_SOURCE_DIR");
  return s ? fs::path(s) : fs::path(MDEM_SOURCE_DIR_FALLBACK);
}

inline fs::path mdem_binary() { return fs::path(MDEM_BINARY); }

inline std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const fs::path& f, const std::string& text) {
  std::ofstream(f, std::ios::binary) << text;
}

/// A fresh, empty folder under the temp folder, unique to this process.
inline fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("mdem_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A wrapper that runs mdem through /bin/sh after `commands` (e.g. "ulimit -f 64;").
inline std::vector<std::string> shell(const std::string& commands) {
  return {"/bin/sh", "-c", commands + " exec \"$0\" \"$@\""};
}

/// Starts `wrapper... mdem args...` with stdout and stderr into the two files. Returns its pid.
inline pid_t spawn_mdem(const std::vector<std::string>& args, const fs::path& out, const fs::path& err,
                        const std::vector<std::string>& wrapper = {}) {
  std::vector<std::string> argv = wrapper;
  argv.push_back(mdem_binary().string());
  argv.insert(argv.end(), args.begin(), args.end());
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    const int in = ::open("/dev/null", O_RDONLY);
    ::dup2(in, 0);
    std::vector<char*> a;
    for (auto& s : argv) a.push_back(s.data());
    a.push_back(nullptr);
    ::execvp(a[0], a.data());
    ::_exit(127);
  }
  return pid;
}

/// The exit code of a child, 128 + the signal if one ended it.
inline int wait_child(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

/// Whether the child has ended (then its exit code is in *code).
inline bool child_done(pid_t pid, int* code) {
  int status = 0;
  if (::waitpid(pid, &status, WNOHANG) != pid) return false;
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : WIFSIGNALED(status) ? 128 + WTERMSIG(status) : -1;
  return true;
}

struct Result {
  int code = -1;
  std::string out, err;
};

/// Runs mdem to the end in `dir` (its stdout and stderr files go there).
inline Result run_mdem(const std::vector<std::string>& args, const fs::path& dir,
                       const std::vector<std::string>& wrapper = {}) {
  const fs::path o = dir / "mdem.stdout", e = dir / "mdem.stderr";
  Result r;
  r.code = wait_child(spawn_mdem(args, o, e, wrapper));
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

/// Every file under `dir` with its content (small folders): two snapshots are equal when
/// nothing was written, renamed or removed.
inline std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? slurp(e.path()) : std::string("<dir>");
  return files;
}

/// Polls `ready` every few milliseconds for at most `seconds`.
template <class F>
bool wait_for(F&& ready, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  return ready();
}

}  // namespace mdem::test
