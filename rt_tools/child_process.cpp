#include "rt_tools/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

extern char** environ;

namespace agi::rt {

// ---------------------------------------------------------------------------------------------------------- TempDir

TempDir::TempDir(const std::string& prefix) {
  const char* tmp = std::getenv("TMPDIR");
  std::string base = tmp != nullptr && *tmp != '\0' ? tmp : "/tmp";
  std::string templ = base;
  templ += '/';
  templ += prefix;
  templ += ".XXXXXX";
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  if (::mkdtemp(buf.data()) == nullptr) {
    error_ = "cannot create a temporary directory in ";
    error_ += base;
    error_ += ": ";
    error_ += std::strerror(errno);
    return;
  }
  path_ = buf.data();
}

TempDir::~TempDir() {
  if (path_.empty()) return;
  std::error_code ec;  // best effort: a leftover file in /tmp is no reason to throw from a destructor
  std::filesystem::remove_all(path_, ec);
}

std::string TempDir::file(const std::string& name) const {
  std::string p = path_;
  p += '/';
  p += name;
  return p;
}

std::string findExecutable(const std::string& name) {
  if (name.empty()) return "";
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path_env = std::getenv("PATH");
  // The default search path of execvp when PATH is unset.
  std::istringstream dirs(path_env != nullptr ? path_env : "/bin:/usr/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    // An empty entry means the current directory.
    std::string candidate = dir.empty() ? std::string(1, '.') : dir;
    candidate += '/';
    candidate += name;
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return "";
}

// ----------------------------------------------------------------------------------------------------- ChildProcess

ChildProcess::~ChildProcess() { terminate(); }

bool ChildProcess::start(const std::vector<std::string>& argv, const std::string& stdout_path,
                         const std::string& stderr_path, std::string& error) {
  if (running()) {
    error = "a child process is already running";
    return false;
  }
  if (argv.empty()) {
    error = "no program given";
    return false;
  }
  pid_ = -1;
  exited_ = false;
  exit_code_ = -1;
  term_signal_ = 0;

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const int flags = O_WRONLY | O_CREAT | O_APPEND;
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path.empty() ? "/dev/null" : stdout_path.c_str(),
                                   flags, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.empty() ? "/dev/null" : stderr_path.c_str(),
                                   flags, 0644);
  // The child starts with default signal handling and an empty mask, whatever the parent (an RT executive that
  // blocks signals in its threads) has set.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  sigset_t all;
  sigfillset(&all);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, args[0], &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    error = argv[0];
    error += rc == ENOENT ? ": not found" : ": cannot start: ";
    if (rc != ENOENT) error += std::strerror(rc);
    return false;
  }
  pid_ = pid;
  return true;
}

bool ChildProcess::reap(bool block) {
  if (pid_ <= 0 || exited_) return exited_;
  int status = 0;
  pid_t r = -1;
  do {
    r = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == 0) return false;
  exited_ = true;
  if (r < 0) return true;  // not our child any more (reaped elsewhere): nothing left to wait for
  if (WIFEXITED(status)) exit_code_ = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) term_signal_ = WTERMSIG(status);
  return true;
}

bool ChildProcess::running() { return pid_ > 0 && !reap(false); }

bool ChildProcess::waitFor(double timeout_s) {
  if (pid_ <= 0) return false;
  if (timeout_s < 0.0) return reap(true);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!reap(false)) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void ChildProcess::terminate(double grace_s) {
  if (!running()) return;
  ::kill(pid_, SIGTERM);
  if (waitFor(grace_s)) return;
  ::kill(pid_, SIGKILL);
  reap(true);
}

std::string ChildProcess::exitDescription() const {
  if (pid_ <= 0) return "not started";
  if (!exited_) return "running";
  if (term_signal_ != 0) {
    std::string s = "killed by signal ";
    s += std::to_string(term_signal_);
    s += " (";
    s += ::strsignal(term_signal_);
    s += ')';
    return s;
  }
  std::string s = "exit code ";
  s += std::to_string(exit_code_);
  return s;
}

}  // namespace agi::rt
