#pragma once
// Is an iceoryx RouDi daemon running, and how to start one.
//
// iceoryx's runtime (PoshRuntime::initRuntime) does not check: without a RouDi it waits 60 s (its
// PROCESS_WAITING_FOR_ROUDI_TIMEOUT) and then aborts the process (measured here: "Timeout registering at RouDi",
// SIGABRT after 60.1 s). Runtime::init (runtime.hpp) asks daemonStatus() first and fails at once instead.
//
// What iceoryx 2.0.3 (Debian) creates, verified on this machine rather than taken from its documentation:
//   /tmp/roudi                  RouDi's UNIX domain datagram socket (its IPC channel), made by RouDi's message
//                               thread a moment after RouDi's constructor returns; removed on a clean exit
//   /tmp/roudi.lock             lock file of that channel name
//   /tmp/iox-unique-roudi.lock  flock()ed by the RouDi that owns the shared memory (a second RouDi aborts on it)
//   /dev/shm/iceoryx_mgmt       the management segment (66 MB: port and queue pools sized at iceoryx's build)
//   /dev/shm/<group>            the payload segment, named after the writer group (the process's group, e.g. root)
//   /tmp/<runtime name>, .lock  each client runtime's own socket
// A RouDi killed with -9 leaves all of them behind; the next RouDi removes and recreates them.
//
// The check: connect() a datagram socket to /tmp/roudi. It succeeds only while a process has it bound (a
// left-over socket file answers ECONNREFUSED). No message is sent and nothing is locked, so the probe can run
// while a RouDi starts or stops without disturbing it. It takes microseconds.
#include <string>

namespace agi::ipc {

inline constexpr const char* kRouDiSocketPath = "/tmp/roudi";
inline constexpr const char* kRouDiUniqueLockPath = "/tmp/iox-unique-roudi.lock";
inline constexpr const char* kManagementShmPath = "/dev/shm/iceoryx_mgmt";

struct DaemonStatus {
  bool running{false};
  /// What was found, e.g. "RouDi answers on /tmp/roudi", "no RouDi: /tmp/roudi does not exist",
  /// "no RouDi: /tmp/roudi is left over from a RouDi that died (connection refused)".
  std::string detail;
};

/// Probes RouDi's socket (see above). Never blocks.
DaemonStatus daemonStatus();
inline bool daemonRunning() { return daemonStatus().running; }

/// The sentence that tells a user how to start the daemon (part of every "no RouDi" error).
std::string howToStartDaemon();

}  // namespace agi::ipc
