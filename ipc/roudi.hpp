#pragma once
// RouDi, iceoryx's daemon, run by us: in a thread of this process (ScopedRouDi, for single-process runs, tests
// and `agi ipc-bench`) or as the foreground of `agi roudi` (runRouDiUntilSignal). Both run iceoryx's own RouDi
// (libiceoryx_posh_roudi: IceOryxRouDiComponents, which create the shared memory, and RouDi, whose threads serve
// registrations, discovery every 100 ms and process monitoring) with the memory of memory_config.hpp or a TOML file.
//
// Settings: monitoring on (a process that stops sending keep-alives for 1.5 s, e.g. after kill -9, is removed and
// its chunks return to the pools), and RouDi never kills its clients when it stops (iceoryx's default is to
// SIGTERM them: a flight must not die because its daemon was stopped; the clients keep their mappings and see no
// more samples).
//
// One RouDi per machine (its socket and shared-memory names are fixed in iceoryx 2.0). Ours take a machine-wide
// lock first, /tmp/agi-roudi.lock (flock, released by the kernel when the process dies, even by kill -9), and
// refuse to start beside another RouDi instead of letting iceoryx abort. Tests wait for the lock (lock_wait_s), so
// iceoryx tests of different ctest runs or work trees on one machine run one after another. ctest runs them
// serially within one run with the RESOURCE_LOCK "iceoryx" property (tests/ipc/CMakeLists.txt).
//
// Stopping (destructor, or SIGINT/SIGTERM for `agi roudi`): the single-process runtime if one was made, then
// RouDi, then its memory: /dev/shm/iceoryx_mgmt, /dev/shm/<group>, /tmp/roudi and its locks are gone afterwards.
// Ports of this process must be destroyed before (a warning names how many are still alive).
//
// Forking: fork() children before starting a ScopedRouDi (or start them with exec). A child forked later inherits
// RouDi's mappings without its threads, and the lock's file description (the lock is then held until the child
// exits too).
#include <memory>
#include <string>
#include <vector>

#include "ipc/memory_config.hpp"

namespace agi::ipc {

inline constexpr const char* kAgiRouDiLockPath = "/tmp/agi-roudi.lock";

/// The machine-wide lock our RouDis hold (and the no-daemon test, to be sure none of ours starts meanwhile).
class DaemonLock {
 public:
  /// Waits up to wait_s (0: one try) for the lock; throws IpcError naming the holder's pid when it stays taken.
  explicit DaemonLock(double wait_s);
  ~DaemonLock();
  DaemonLock(const DaemonLock&) = delete;
  DaemonLock& operator=(const DaemonLock&) = delete;

 private:
  int fd_{-1};
};

struct RouDiOptions {
  /// iceoryx TOML file; empty: agiMemPools().
  std::string config_path;
  /// How long to wait for another RouDi of ours to stop (DaemonLock) [s].
  double lock_wait_s{0.0};
  /// How long to wait for RouDi's socket to appear after start [s].
  double ready_timeout_s{5.0};
};

class ScopedRouDi {
 public:
  /// Starts RouDi in this process and returns once it accepts registrations. Throws IpcError when another RouDi
  /// runs, the lock stays taken, this process is already registered with another RouDi, or the configuration
  /// cannot be read.
  explicit ScopedRouDi(const RouDiOptions& options = {});
  ~ScopedRouDi();
  ScopedRouDi(const ScopedRouDi&) = delete;
  ScopedRouDi& operator=(const ScopedRouDi&) = delete;

  /// The pools it runs with.
  const std::vector<MemPoolSpec>& pools() const;
  /// The /dev/shm entries it made (full paths), for checks that they are gone after it stopped.
  std::vector<std::string> sharedMemoryPaths() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// `agi roudi`: starts RouDi like ScopedRouDi, prints what it runs with on stderr, and serves until SIGINT or
/// SIGTERM; then stops and cleans up. Returns the process exit code (0 after a signal, 1 when it cannot start).
int runRouDiUntilSignal(const RouDiOptions& options);

}  // namespace agi::ipc
