#include "ipc/roudi.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <thread>

#include "iceoryx_hoofs/posix_wrapper/posix_access_rights.hpp"
#include "iceoryx_posh/iceoryx_posh_config.hpp"
#include "iceoryx_posh/internal/roudi/roudi.hpp"
#include "iceoryx_posh/roudi/iceoryx_roudi_components.hpp"
#include "iceoryx_posh/runtime/posh_runtime_single_process.hpp"
#include "ipc/daemon.hpp"
#include "ipc/iceoryx_setup.hpp"
#include "ipc/ipc_error.hpp"
#include "ipc/runtime.hpp"

namespace agi::ipc {
namespace {

using Clock = std::chrono::steady_clock;

std::string errnoText() { return std::strerror(errno); }

/// Whether some process holds iceoryx's own RouDi lock (a RouDi not started by us, e.g. iox-roudi).
bool iceoryxLockHeld() {
  const int fd = ::open(kRouDiUniqueLockPath, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;  // no file: no RouDi ever ran, or it cleaned up
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // closing releases the probe's lock, if it got it
  return held;
}

std::string readHolder(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof(buf) - 1, 0);
  if (n <= 0) return "unknown";
  std::string s(buf, static_cast<std::size_t>(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "unknown" : s;
}

std::string groupName() { return iox::posix::PosixGroup::getGroupOfCurrentProcess().getName().c_str(); }

}  // namespace

DaemonLock::DaemonLock(double wait_s) {
  fd_ = ::open(kAgiRouDiLockPath, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) throw IpcError(std::string("cannot open ") + kAgiRouDiLockPath + ": " + errnoText());
  const auto deadline = Clock::now() + std::chrono::duration<double>(wait_s);
  while (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno != EWOULDBLOCK || Clock::now() >= deadline) {
      const std::string holder = readHolder(fd_);
      ::close(fd_);
      fd_ = -1;
      throw IpcError(std::string("another RouDi of agi runs (") + kAgiRouDiLockPath + " is locked by pid " + holder +
                     "): stop it, or use it instead of starting one");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    std::fprintf(stderr, "ipc: cannot write the pid into %s: %s\n", kAgiRouDiLockPath, errnoText().c_str());
  }
}

DaemonLock::~DaemonLock() {
  if (fd_ >= 0) {
    if (::ftruncate(fd_, 0) != 0) {
      // the pid stays in the file; harmless: only a locked file's content is ever reported
    }
    ::close(fd_);  // releases the flock
  }
}

struct ScopedRouDi::Impl final : detail::InProcessRouDi {
  explicit Impl(double lock_wait_s) : lock(lock_wait_s) {}

  void createRuntime(const std::string& name) override {
    runtime.emplace(iox::RuntimeName_t(iox::cxx::TruncateToCapacity, name.c_str()));
  }

  DaemonLock lock;
  std::vector<MemPoolSpec> pools;
  std::string segment;
  // Destroyed in reverse order: runtime, RouDi, then the components that own the shared memory.
  std::optional<iox::roudi::IceOryxRouDiComponents> components;
  std::optional<iox::roudi::RouDi> roudi;
  std::optional<iox::runtime::PoshRuntimeSingleProcess> runtime;
};

ScopedRouDi::ScopedRouDi(const RouDiOptions& options) {
  if (Runtime::initialized() && !Runtime::inProcess()) {
    throw IpcError("cannot start RouDi in this process: it is registered as '" + Runtime::name() +
                   "' with another RouDi");
  }
  if (detail::inProcessRouDiActive()) throw IpcError("a RouDi already runs in this process");
  std::vector<MemPoolSpec> pools = agiMemPools();
  if (!options.config_path.empty()) {
    std::string error;
    if (!readRouDiToml(options.config_path, &pools, &error)) throw IpcError(error);
  }
  auto impl = std::make_unique<Impl>(options.lock_wait_s);
  const DaemonStatus before = daemonStatus();
  if (before.running || iceoryxLockHeld()) {
    throw IpcError("a RouDi not started by agi runs (" +
                   (before.running ? before.detail : std::string(kRouDiUniqueLockPath) + " is locked") +
                   "): stop it first, or use it instead of starting one");
  }
  detail::prepareIceoryx();
  iox::mepoo::MePooConfig mepoo;
  for (const MemPoolSpec& p : pools) mepoo.addMemPool({p.chunk_payload_bytes, p.chunk_count});
  impl->segment = groupName();
  iox::RouDiConfig_t config;
  config.m_sharedMemorySegments.push_back(
      {iox::posix::PosixGroup::string_t(iox::cxx::TruncateToCapacity, impl->segment.c_str()),
       iox::posix::PosixGroup::string_t(iox::cxx::TruncateToCapacity, impl->segment.c_str()), mepoo});
  config.optimize();
  impl->pools = std::move(pools);
  impl->components.emplace(config);
  impl->roudi.emplace(impl->components->rouDiMemoryManager, impl->components->portManager,
                      iox::roudi::RouDi::RoudiStartupParameters{iox::roudi::MonitoringMode::ON,
                                                                /*killProcessesInDestructor=*/false});
  // RouDi's message thread makes the socket a moment after the constructor returns.
  const auto deadline = Clock::now() + std::chrono::duration<double>(options.ready_timeout_s);
  while (!daemonRunning()) {
    if (Clock::now() >= deadline) {
      throw IpcError("RouDi started but its socket " + std::string(kRouDiSocketPath) + " did not answer within " +
                     std::to_string(options.ready_timeout_s) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  impl_ = std::move(impl);
  detail::setInProcessRouDi(impl_.get());
}

ScopedRouDi::~ScopedRouDi() {
  if (!impl_) return;
  const int live = detail::livePorts();
  if (live > 0) {
    std::fprintf(stderr, "ipc: stopping RouDi while %d publisher/subscriber object(s) of this process are alive; "
                         "destroy them first\n", live);
  }
  impl_->runtime.reset();
  detail::setInProcessRouDi(nullptr);
  impl_->roudi.reset();
  impl_->components.reset();
  impl_.reset();
}

const std::vector<MemPoolSpec>& ScopedRouDi::pools() const { return impl_->pools; }

std::vector<std::string> ScopedRouDi::sharedMemoryPaths() const {
  return {kManagementShmPath, "/dev/shm/" + impl_->segment};
}

int runRouDiUntilSignal(const RouDiOptions& options) {
  // Block the stop signals before RouDi starts its threads (they inherit the mask), then wait for one here.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  sigset_t previous;
  pthread_sigmask(SIG_BLOCK, &stop, &previous);
  int code = 0;
  try {
    ScopedRouDi roudi(options);
    std::fprintf(stderr, "agi roudi: RouDi runs in pid %d with %s; stop it with Ctrl-C or kill -TERM %d\n",
                 static_cast<int>(::getpid()),
                 options.config_path.empty() ? "the built-in pools (ipc/memory_config.cpp)" : options.config_path.c_str(),
                 static_cast<int>(::getpid()));
    for (const MemPoolSpec& p : roudi.pools()) {
      std::fprintf(stderr, "  mempool %9u B x %4u\n", p.chunk_payload_bytes, p.chunk_count);
    }
    std::fprintf(stderr, "  chunks: %.1f MiB of shared memory in %s\n",
                 static_cast<double>(poolBytes(roudi.pools())) / (1024.0 * 1024.0),
                 roudi.sharedMemoryPaths().back().c_str());
    int sig = 0;
    while (sigwait(&stop, &sig) != 0) {
    }
    std::fprintf(stderr, "agi roudi: %s: stopping\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
  } catch (const IpcError& e) {
    std::fprintf(stderr, "agi roudi: %s\n", e.what());
    code = 1;
  }
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (code == 0) std::fprintf(stderr, "agi roudi: stopped; its shared memory and sockets are removed\n");
  return code;
}

}  // namespace agi::ipc
