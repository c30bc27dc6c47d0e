#pragma once
// A child process for the ipc tests: forked at construction, before the test starts any iceoryx state (see
// ipc/roudi.hpp, "Forking"), it waits until go() and then runs its body; its exit code is the body's result.
// The child reports text through report() (a pipe the parent reads after the exit), so that a failed check in
// the child shows up in the parent's assertion message. A child still running at the deadline is killed (a hang
// becomes a failure, not a stuck test).
#include <sys/types.h>

#include <functional>
#include <string>

namespace agi::ipc::test {

class ForkedChild {
 public:
  /// Forks; the child blocks until go(), runs body, and exits with its return value (std::exit, so that iceoryx's
  /// runtime unregisters from RouDi and removes its socket).
  explicit ForkedChild(std::function<int()> body);
  ~ForkedChild();
  ForkedChild(const ForkedChild&) = delete;
  ForkedChild& operator=(const ForkedChild&) = delete;

  /// Lets the child run its body.
  void go();
  /// Waits up to timeout_s; the exit code, or -1 when it was killed at the deadline, or 128 + signal.
  int wait(double timeout_s);
  /// What the child report()ed (after wait()).
  const std::string& output() const { return output_; }
  pid_t pid() const { return pid_; }

  /// In the child: appends a line to the parent's output().
  static void report(const std::string& line);
  /// In the child: waits for the parent's next signal() (a byte on a second pipe); false after timeout_s.
  static bool awaitSignal(double timeout_s);
  /// In the parent: one byte for the child's awaitSignal().
  void signal();
  /// In the parent: waits for the child's next notify(); false after timeout_s.
  bool awaitNotify(double timeout_s);
  /// In the child: one byte for the parent's awaitNotify().
  static void notify();

 private:
  pid_t pid_{-1};
  int go_write_{-1};
  int report_read_{-1};
  int notify_read_{-1};
  bool reaped_{false};
  std::string output_;
};

}  // namespace agi::ipc::test
