#pragma once
// The process's registration with RouDi (iceoryx's PoshRuntime), done once before the first Publisher or
// Subscriber, and never left to block.
//
// Runtime::init(name):
//   - with a ScopedRouDi alive in this process: an iceoryx single-process runtime on that RouDi (iceoryx's
//     PoshRuntimeSingleProcess: a normal runtime would map RouDi's shared memory a second time into the process);
//   - otherwise: daemonStatus() first (daemon.hpp); no RouDi -> RuntimeError::kNoDaemon with a message that says
//     how to start one, in microseconds; a RouDi -> PoshRuntime::initRuntime(name), which registers over RouDi's
//     socket (a few ms) and starts iceoryx's keep-alive thread.
// The check and the registration are two steps: a RouDi that dies between them, or one that is alive but does
// not answer (stopped with SIGSTOP), still makes initRuntime wait its 60 s. That window is the only one left.
//
// Real-time note: initRuntime starts iceoryx's threads, which inherit the calling thread's scheduling policy and
// affinity. Call init() from a normal (SCHED_OTHER) thread and raise the RT thread to SCHED_FIFO afterwards.
//
// iceoryx allows one runtime per process and its name cannot change: a second init() with the same name is a
// no-op, with another name kOtherName. Names: 1..90 characters of [A-Za-z0-9._-], not "roudi"; each process on
// the machine needs its own (RouDi takes a second registration under a live name as a restart of a crashed
// process and drops the first one's ports). A process that restarts after a crash may reuse its name: RouDi then
// cleans up the dead one's ports at once instead of after its keep-alive timeout (1.5 s).
#include <cstdint>
#include <string>

namespace agi::ipc {

enum class RuntimeError : std::uint8_t {
  kNone = 0,
  kNoDaemon,   ///< no RouDi runs (daemon.hpp) and none in this process
  kBadName,    ///< name empty, too long, or with characters other than [A-Za-z0-9._-]
  kOtherName,  ///< this process already registered under another name
};

struct RuntimeStatus {
  RuntimeError error{RuntimeError::kNone};
  std::string message;  ///< empty when ok; else what happened and what to do
  bool ok() const { return error == RuntimeError::kNone; }
};

class Runtime {
 public:
  /// Registers this process (see above). Thread-safe. Never waits for an absent RouDi.
  static RuntimeStatus init(const std::string& name);
  /// init(), throwing IpcError(message) on failure: for set-up code that cannot go on without IPC.
  static void initOrThrow(const std::string& name);
  static bool initialized();
  /// The registered name; empty before init().
  static std::string name();
  /// True when the runtime is the single-process one of a ScopedRouDi in this process.
  static bool inProcess();
  /// name + "-" + getpid(): unique for processes that may run several times at once (tests, benches).
  static std::string uniqueName(const std::string& base);
};

namespace detail {
/// The in-process RouDi's side of Runtime::init (roudi.cpp).
class InProcessRouDi {
 public:
  virtual ~InProcessRouDi() = default;
  virtual void createRuntime(const std::string& name) = 0;
};
/// ScopedRouDi registers itself while it runs; nullptr when it stops (which also forgets the runtime).
void setInProcessRouDi(InProcessRouDi* roudi);
bool inProcessRouDiActive();
/// Live Publisher/Subscriber/Waiter objects of this process (checked when a ScopedRouDi stops).
void portCreated();
void portDestroyed();
int livePorts();
}  // namespace detail

}  // namespace agi::ipc
