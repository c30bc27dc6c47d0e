#include "forked_child.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace agi::ipc::test {
namespace {

// The child's ends of the pipes (a forked child is single-threaded: plain globals are fine).
int g_go_read = -1;
int g_report_write = -1;
int g_notify_write = -1;

bool readByte(int fd, double timeout_s) {
  pollfd p{fd, POLLIN, 0};
  const int ms = timeout_s < 0 ? -1 : static_cast<int>(timeout_s * 1000.0);
  if (::poll(&p, 1, ms) <= 0) return false;
  char c = 0;
  return ::read(fd, &c, 1) == 1;
}

void writeAll(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w <= 0) return;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
}

}  // namespace

ForkedChild::ForkedChild(std::function<int()> body) {
  int go[2], report[2], notify[2];
  if (::pipe(go) != 0 || ::pipe(report) != 0 || ::pipe(notify) != 0) std::abort();
  std::fflush(nullptr);
  pid_ = ::fork();
  if (pid_ < 0) std::abort();
  if (pid_ == 0) {
    ::close(go[1]);
    ::close(report[0]);
    ::close(notify[0]);
    g_go_read = go[0];
    g_report_write = report[1];
    g_notify_write = notify[1];
    int code = 99;  // the parent never said go
    if (readByte(g_go_read, 120.0)) code = body();
    ::close(g_report_write);
    std::exit(code);
  }
  ::close(go[0]);
  ::close(report[1]);
  ::close(notify[1]);
  go_write_ = go[1];
  report_read_ = report[0];
  notify_read_ = notify[0];
}

ForkedChild::~ForkedChild() {
  if (!reaped_ && pid_ > 0) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  for (int fd : {go_write_, report_read_, notify_read_}) {
    if (fd >= 0) ::close(fd);
  }
}

void ForkedChild::go() { writeAll(go_write_, "g", 1); }
void ForkedChild::signal() { writeAll(go_write_, "s", 1); }
bool ForkedChild::awaitNotify(double timeout_s) { return readByte(notify_read_, timeout_s); }

int ForkedChild::wait(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  int code = -1;
  for (;;) {
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
      output_ += "[killed at the deadline]\n";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  reaped_ = true;
  char buf[4096];
  for (;;) {
    pollfd p{report_read_, POLLIN, 0};
    if (::poll(&p, 1, 0) <= 0) break;
    const ssize_t n = ::read(report_read_, buf, sizeof(buf));
    if (n <= 0) break;
    output_.append(buf, static_cast<std::size_t>(n));
  }
  return code;
}

void ForkedChild::report(const std::string& line) {
  const std::string l = line + "\n";
  writeAll(g_report_write, l.data(), l.size());
}

bool ForkedChild::awaitSignal(double timeout_s) { return readByte(g_go_read, timeout_s); }
void ForkedChild::notify() { writeAll(g_notify_write, "n", 1); }

}  // namespace agi::ipc::test
