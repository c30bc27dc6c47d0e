#pragma once
// A child process for the system benchmarks (cyclictest, stress-ng), with its stdout and stderr in files.
//
// Started with posix_spawnp, not fork: fork marks every page of the parent copy-on-write, so a real-time thread
// running in the parent would take page faults on its next writes; posix_spawn (vfork-like on glibc) does not touch
// the parent's memory. A start failure of the program itself (not found, not executable) is reported by
// posix_spawnp's return value on glibc >= 2.24. Not for the RT thread: start, wait and stop block.
#include <sys/types.h>

#include <string>
#include <vector>

namespace agi::rt {

/// A private directory under $TMPDIR (or /tmp), removed with its contents on destruction.
class TempDir {
 public:
  /// Creates the directory; path() is empty and error() says why when that failed.
  explicit TempDir(const std::string& prefix = "agi_rt");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  const std::string& error() const { return error_; }
  /// path() + "/" + name.
  std::string file(const std::string& name) const;

 private:
  std::string path_;
  std::string error_;
};

/// Full path of `name` searched in $PATH (or `name` itself when it contains a '/' and is executable); empty when
/// not found.
std::string findExecutable(const std::string& name);

class ChildProcess {
 public:
  ChildProcess() = default;
  /// Terminates the child if it still runs (SIGTERM, then SIGKILL), so that no process outlives its owner object.
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Starts argv[0] (searched in $PATH) with stdout and stderr appended to the files (empty: /dev/null).
  /// False, with `error`, when it cannot start; "not found" when the program is missing.
  bool start(const std::vector<std::string>& argv, const std::string& stdout_path, const std::string& stderr_path,
             std::string& error);
  /// True while started and not yet reaped.
  bool running();
  /// Waits for the exit up to timeout_s (< 0: forever). True when it exited (then exitDescription() is set).
  bool waitFor(double timeout_s);
  /// SIGTERM, up to grace_s for the exit, then SIGKILL and reap. Nothing when not running.
  void terminate(double grace_s = 2.0);

  pid_t pid() const { return pid_; }
  bool exited() const { return exited_; }
  /// Exit code after a normal exit; -1 after a signal or before the exit.
  int exitCode() const { return exit_code_; }
  /// Signal that ended it, 0 otherwise.
  int termSignal() const { return term_signal_; }
  /// "exit code 0", "killed by signal 9 (Killed)", or "running".
  std::string exitDescription() const;

 private:
  bool reap(bool block);

  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
  int term_signal_ = 0;
};

}  // namespace agi::rt
