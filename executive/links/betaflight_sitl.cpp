// The Betaflight SITL process and its sockets (see the header).
#include "executive/links/betaflight_sitl.hpp"

#include "modules/core/bounded_file.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace agi {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kCliBannerTimeoutS = 5.0;  // '#' -> banner; normally within 0.1 s
constexpr int kStartAttempts = 3;
constexpr double kPortTimeoutS = 4.0;       // launch -> CLI port open; normally within 0.5 s

std::string errnoText() { return std::strerror(errno); }

void closeFd(int* fd) {
  if (*fd >= 0) ::close(*fd);
  *fd = -1;
}

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

int bindUdp(int port, std::string& error) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = "socket: " + errnoText();
    return -1;
  }
  const sockaddr_in a = loopback(port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) != 0) {
    error = "cannot bind UDP 127.0.0.1:" + std::to_string(port) + ": " + errnoText() +
            (errno == EADDRINUSE ? " (another Betaflight SITL user on this machine?)" : "");
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Whether pid runs a program whose name contains betaflight_SITL (a stale SITL of an owner that was killed).
bool isBetaflightSitl(pid_t pid) {
  if (pid <= 1) return false;
  std::ifstream f("/proc/" + std::to_string(pid) + "/cmdline");
  std::string argv0;
  if (!std::getline(f, argv0, '\0')) return false;
  return argv0.find("betaflight_SITL") != std::string::npos;
}

/// A connected TCP client of the CLI port with a line-oriented exchange.
class CliConnection {
 public:
  ~CliConnection() { closeFd(&fd_); }

  bool connect(double timeout_s, std::string& error) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
      if (fd_ < 0) {
        error = "socket: " + errnoText();
        return false;
      }
      const sockaddr_in a = loopback(betaflight::kPortCli);
      if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) == 0) return true;
      const std::string why = errnoText();
      closeFd(&fd_);
      if (Clock::now() >= deadline) {
        error = "no CLI on TCP 127.0.0.1:" + std::to_string(betaflight::kPortCli) + ": " + why;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  bool sendLine(const std::string& line) {
    const std::string s = line + "\r\n";
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) {
        if (n < 0 && errno == EINTR) continue;
        return false;
      }
      off += static_cast<std::size_t>(n);
    }
    return true;
  }

  /// Reads until the CLI's prompt ("\n# " at the end), the peer closes, or timeout. The text read so far.
  std::string readUntilPrompt(double timeout_s, bool* closed) {
    std::string text;
    *closed = false;
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      if (text.size() >= 3 && text.compare(text.size() - 3, 3, "\n# ") == 0) break;
      pollfd p{fd_, POLLIN, 0};
      const int left =
          static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count());
      const int r = ::poll(&p, 1, left > 0 ? left : 0);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      char buf[4096];
      const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
      if (n <= 0) {
        *closed = true;
        break;
      }
      text.append(buf, static_cast<std::size_t>(n));
    }
    return text;
  }

 private:
  int fd_{-1};
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

}  // namespace

bool readBetaflightSettings(const std::string& path, std::vector<std::string>* lines, std::string& error) {
  std::istringstream f;
  try {
    f.str(readBoundedFile(path, kConfigFileLimit, "the Betaflight settings file"));
  } catch (const FileReadError& e) {
    error = e.what();
    return false;
  }
  lines->clear();
  std::string line;
  while (std::getline(f, line)) {
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    lines->push_back(line);
  }
  return true;
}

BetaflightSitl::~BetaflightSitl() { stop(); }

const std::string& BetaflightSitl::workDir() const {
  static const std::string kNone;
  return dir_ ? dir_->path() : kNone;
}

bool BetaflightSitl::lock(const BetaflightSitlOptions& options, std::string& error) {
  lock_fd_ = ::open(options.lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (lock_fd_ < 0) {
    error = "cannot open " + options.lock_path + ": " + errnoText();
    return false;
  }
  const auto deadline = Clock::now() + std::chrono::duration<double>(options.lock_wait_s);
  while (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK || Clock::now() >= deadline) {
      error = options.lock_path + " stays locked by another user of the Betaflight SITL's fixed ports";
      closeFd(&lock_fd_);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // The file holds "<owner pid> <sitl pid>" of the last owner; its SITL outlives it only if the owner was killed.
  char buf[64] = {};
  const ssize_t n = ::pread(lock_fd_, buf, sizeof(buf) - 1, 0);
  if (n > 0) {
    long owner = 0, sitl = 0;
    if (std::sscanf(buf, "%ld %ld", &owner, &sitl) == 2 && isBetaflightSitl(static_cast<pid_t>(sitl))) {
      std::fprintf(stderr, "betaflight: stopping pid %ld, a SITL left running by killed owner %ld\n", sitl, owner);
      ::kill(static_cast<pid_t>(sitl), SIGKILL);
      for (int i = 0; i < 100 && ::kill(static_cast<pid_t>(sitl), 0) == 0 && isBetaflightSitl(static_cast<pid_t>(sitl)); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }
  writePidToLock();
  return true;
}

void BetaflightSitl::writePidToLock() {
  if (lock_fd_ < 0) return;
  const std::string s = std::to_string(::getpid()) + " " + std::to_string(process_.pid()) + "\n";
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, s.data(), s.size(), 0) != static_cast<ssize_t>(s.size())) {
    std::fprintf(stderr, "betaflight: cannot write the lock file: %s\n", errnoText().c_str());
  }
}

bool BetaflightSitl::openSockets(std::string& error) {
  tx_fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (tx_fd_ < 0) {
    error = "socket: " + errnoText();
    return false;
  }
  motors_fd_ = bindUdp(betaflight::kPortMotors, error);
  if (motors_fd_ < 0) return false;
  raw_fd_ = bindUdp(betaflight::kPortRawMotors, error);
  return raw_fd_ >= 0;
}

bool BetaflightSitl::launch(const BetaflightSitlOptions& options, std::string& error) {
  // The program writes eeprom.bin into its working directory: a shell enters the folder and execs it (the pid
  // stays the program's); stdbuf makes its output line-buffered, so that its log is current; chrt gives it and
  // every thread it creates SCHED_FIFO.
  std::string script = "cd \"$1\" && exec";
  std::vector<std::string> argv{"/bin/sh", "-c", "", "betaflight-sitl", dir_->path(), options.elf};
  // Appends an argument for the script and returns its reference ("$n"; argv[3] is the script's $0).
  auto addArg = [&argv](const std::string& a) {
    argv.push_back(a);
    std::string ref = "\"$";
    ref += std::to_string(argv.size() - 4);
    ref += '"';
    return ref;
  };
  realtime_ = false;
  const std::string chrt = rt::findExecutable("chrt");
  rlimit rl{};
  const bool may_fifo = ::geteuid() == 0 || (::getrlimit(RLIMIT_RTPRIO, &rl) == 0 &&
                                             rl.rlim_cur >= static_cast<rlim_t>(options.fifo_priority));
  if (options.fifo_priority > 0 && !chrt.empty() && may_fifo) {
    script += ' ';
    script += addArg(chrt);
    script += " -f ";
    script += addArg(std::to_string(options.fifo_priority));
    realtime_ = true;
  }
  const std::string stdbuf = rt::findExecutable("stdbuf");
  if (!stdbuf.empty()) {
    script += ' ';
    script += addArg(stdbuf);
    script += " -oL";
  }
  script += " \"$2\"";
  argv[2] = script;
  const std::string log = dir_->file("sitl.log");
  if (!process_.start(argv, log, log, error)) return false;
  writePidToLock();
  return true;
}

bool BetaflightSitl::waitForPort(double timeout_s, std::string& error) {
  CliConnection probe;
  if (probe.connect(timeout_s, error)) return true;
  error += process_.running() ? "" : " (the program ended: " + process_.exitDescription() + ")";
  return false;
}

bool BetaflightSitl::applySettings(const BetaflightSitlOptions& options, std::string& error) {
  std::vector<std::string> lines;
  if (!options.settings_file.empty() && !readBetaflightSettings(options.settings_file, &lines, error)) return false;
  CliConnection cli;
  if (!cli.connect(options.start_timeout_s, error)) return false;
  bool closed = false;
  // The port may accept (the kernel's backlog) before the program serves it: '#' is sent again every second for
  // kCliBannerTimeoutS. A program that never answers is restarted by start() (see the header).
  std::string banner;
  const auto deadline = Clock::now() + std::chrono::duration<double>(kCliBannerTimeoutS);
  do {
    if (!cli.sendLine("#")) {
      error = "cannot write to the CLI";
      return false;
    }
    banner += cli.readUntilPrompt(1.0, &closed);
  } while (banner.find("CLI") == std::string::npos && !closed && Clock::now() < deadline);
  if (banner.find("CLI") == std::string::npos) {
    error = "the CLI did not answer '#' within " + std::to_string(kCliBannerTimeoutS) + " s (got '" + banner + "')";
    return false;
  }
  cli.sendLine("version");
  const std::string v = cli.readUntilPrompt(3.0, &closed);
  std::istringstream vs(v);
  for (std::string line; std::getline(vs, line);) {
    line = trim(line);
    if (line.rfind("# Betaflight", 0) == 0) version_ = line.substr(2);
  }
  for (const std::string& line : lines) {
    if (!cli.sendLine(line)) {
      error = "the CLI closed before '" + line + "'";
      return false;
    }
    const std::string answer = cli.readUntilPrompt(3.0, &closed);
    if (answer.find("###ERROR") != std::string::npos || answer.find("Unknown command") != std::string::npos ||
        answer.find("Invalid") != std::string::npos || closed) {
      error = "Betaflight rejected the setting '" + line + "' of " + options.settings_file + ": " + trim(answer);
      return false;
    }
  }
  cli.sendLine("save");
  cli.readUntilPrompt(3.0, &closed);
  if (!process_.waitFor(options.start_timeout_s)) {
    error = "the SITL did not end after `save`";
    return false;
  }
  return true;
}

bool BetaflightSitl::start(const BetaflightSitlOptions& options, std::string& error) {
  stop();
  if (::access(options.elf.c_str(), X_OK) != 0) {
    error = "no Betaflight SITL program at '" + options.elf + "' (build it: tools/betaflight/build_sitl.sh)";
    return false;
  }
  bool ok = lock(options, error) && openSockets(error);
  if (ok) {
    dir_ = std::make_unique<rt::TempDir>("agi-betaflight");
    if (dir_->path().empty()) {
      error = dir_->error();
      ok = false;
    }
  }
  // The first run applies the settings over the CLI. About one start in fifteen (measured on a loaded 2-core
  // machine) the program accepts the TCP connection but never serves it (it reports the port bound and then no
  // "New connection"): it is stopped and started again, up to kStartAttempts times.
  for (int attempt = 1; ok; ++attempt) {
    if (launch(options, error) && applySettings(options, error)) break;
    const bool last = attempt >= kStartAttempts;
    std::fprintf(stderr, "betaflight: start attempt %d of %d failed: %s%s\n", attempt, kStartAttempts,
                 error.c_str(), last ? "" : "; starting it again");
    process_.terminate(2.0);
    if (last) ok = false;
  }
  // The second run (settings in eeprom.bin) now and then reports "bind port 5761 for UART1 failed" (measured once
  // in about 30 starts, the program's own doing: nothing else listens there) and never opens its CLI: it is
  // stopped and started again, up to kStartAttempts times.
  for (int attempt = 1; ok; ++attempt) {
    if (launch(options, error) && waitForPort(std::min(options.start_timeout_s, kPortTimeoutS), error)) break;
    const bool last = attempt >= kStartAttempts;
    std::fprintf(stderr, "betaflight: restart attempt %d of %d failed: %s%s\n", attempt, kStartAttempts,
                 error.c_str(), last ? "" : "; starting it again");
    process_.terminate(2.0);
    if (last) ok = false;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  if (!ok) {
    const std::string tail = outputTail(1500);
    if (!tail.empty()) error += "\n--- SITL output (end) ---\n" + tail;
    stop();
  }
  return ok;
}

void BetaflightSitl::stop() {
  process_.terminate(2.0);
  dir_.reset();
  closeFd(&tx_fd_);
  closeFd(&motors_fd_);
  closeFd(&raw_fd_);
  if (lock_fd_ >= 0) {
    if (::ftruncate(lock_fd_, 0) != 0) {
      // a stale pid stays: the next owner checks that it is a betaflight_SITL before stopping it
    }
    closeFd(&lock_fd_);  // releases the flock
  }
}

bool BetaflightSitl::running() { return process_.running(); }

Status BetaflightSitl::send(const std::uint8_t* data, std::size_t size, int port) {
  if (tx_fd_ < 0) return Status::kFailed;
  const sockaddr_in a = loopback(port);
  const ssize_t n = ::sendto(tx_fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  if (n == static_cast<ssize_t>(size)) return Status::kOk;
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return Status::kNotReady;
  return Status::kFailed;
}

Status BetaflightSitl::sendFdm(const betaflight::FdmPacket& packet) {
  std::array<std::uint8_t, betaflight::kFdmPacketSize> buf{};
  std::size_t n = 0;
  const Status s = betaflight::encodeFdm(packet, buf, &n);
  return s == Status::kOk ? send(buf.data(), n, betaflight::kPortFdm) : s;
}

Status BetaflightSitl::sendRc(const betaflight::RcPacket& packet) {
  std::array<std::uint8_t, betaflight::kRcPacketSize> buf{};
  std::size_t n = 0;
  const Status s = betaflight::encodeRc(packet, buf, &n);
  return s == Status::kOk ? send(buf.data(), n, betaflight::kPortRc) : s;
}

int BetaflightSitl::receiveMotors(betaflight::MotorPacket* newest) {
  if (motors_fd_ < 0) return 0;
  int count = 0;
  std::array<std::uint8_t, 256> buf{};
  for (;;) {
    const ssize_t n = ::recv(motors_fd_, buf.data(), buf.size(), 0);
    if (n < 0) break;  // EAGAIN: drained
    if (betaflight::decodeMotors(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)), newest) ==
        Status::kOk) {
      ++count;
    }
  }
  return count;
}

int BetaflightSitl::receiveRawMotors(betaflight::RawMotorPacket* newest) {
  if (raw_fd_ < 0) return 0;
  int count = 0;
  std::array<std::uint8_t, 256> buf{};
  for (;;) {
    const ssize_t n = ::recv(raw_fd_, buf.data(), buf.size(), 0);
    if (n < 0) break;
    if (betaflight::decodeRawMotors(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)),
                                    newest) == Status::kOk) {
      ++count;
    }
  }
  return count;
}

std::vector<double> BetaflightSitl::firmwareClockSamples() const {
  std::vector<double> t;
  if (!dir_ || dir_->path().empty()) return t;
  std::ifstream f(dir_->file("sitl.log"));
  const std::string tag = "[SITL] t=";
  for (std::string line; std::getline(f, line);) {
    // One status line per wall second carries "spd=" (others at the same stamp list arming flags).
    if (line.rfind(tag, 0) != 0 || line.find("spd=") == std::string::npos) continue;
    char* end = nullptr;
    const double ms = std::strtod(line.c_str() + tag.size(), &end);
    if (end != nullptr && std::strncmp(end, "ms", 2) == 0) t.push_back(1e-3 * ms);
  }
  return t;
}

std::vector<std::array<double, 3>> BetaflightSitl::firmwareAttitudeSamples() const {
  std::vector<std::array<double, 3>> att;
  if (!dir_ || dir_->path().empty()) return att;
  std::ifstream f(dir_->file("sitl.log"));
  for (std::string line; std::getline(f, line);) {
    const auto at = line.find("att=(");
    if (line.rfind("[SITL] t=", 0) != 0 || at == std::string::npos) continue;
    std::array<double, 3> a{};
    if (std::sscanf(line.c_str() + at, "att=(%lf,%lf,%lf)", &a[0], &a[1], &a[2]) == 3) att.push_back(a);
  }
  return att;
}

std::string BetaflightSitl::outputTail(std::size_t max_bytes) const {
  if (!dir_ || dir_->path().empty()) return "";
  std::ifstream f(dir_->file("sitl.log"), std::ios::binary);
  if (!f) return "";
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  const std::streamoff from = size > static_cast<std::streamoff>(max_bytes) ? size - static_cast<std::streamoff>(max_bytes) : 0;
  f.seekg(from);
  std::string s(static_cast<std::size_t>(size - from), '\0');
  f.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

}  // namespace agi
