#include "ipc/runtime.hpp"

#include <unistd.h>

#include <atomic>
#include <mutex>

#include "iceoryx_posh/runtime/posh_runtime.hpp"
#include "ipc/daemon.hpp"
#include "ipc/iceoryx_setup.hpp"
#include "ipc/ipc_error.hpp"

namespace agi::ipc {
namespace {

constexpr std::size_t kMaxNameLength = 90;  // iceoryx allows 100; "/tmp/" + name + ".lock" must fit sun_path too

struct State {
  std::mutex mutex;
  bool initialized{false};
  bool in_process{false};
  std::string name;
  detail::InProcessRouDi* roudi{nullptr};
};

State& state() {
  static State s;
  return s;
}

std::atomic<int> g_live_ports{0};

bool validName(const std::string& name) {
  if (name.empty() || name.size() > kMaxNameLength || name == "roudi" || name[0] == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

RuntimeStatus Runtime::init(const std::string& name) {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!validName(name)) {
    return {RuntimeError::kBadName, "ipc runtime name '" + name + "': expected 1.." + std::to_string(kMaxNameLength) +
                                        " characters of [A-Za-z0-9._-], not 'roudi'"};
  }
  if (s.initialized) {
    if (s.name == name) return {};
    return {RuntimeError::kOtherName, "ipc runtime: this process is registered as '" + s.name +
                                          "' and iceoryx allows one runtime per process (asked for '" + name + "')"};
  }
  detail::prepareIceoryx();
  if (s.roudi != nullptr) {
    s.roudi->createRuntime(name);
    s.in_process = true;
  } else {
    const DaemonStatus daemon = daemonStatus();
    if (!daemon.running) {
      return {RuntimeError::kNoDaemon, "ipc runtime '" + name + "': " + daemon.detail + "; " + howToStartDaemon()};
    }
    iox::runtime::PoshRuntime::initRuntime(iox::RuntimeName_t(iox::cxx::TruncateToCapacity, name.c_str()));
    s.in_process = false;
  }
  s.initialized = true;
  s.name = name;
  return {};
}

void Runtime::initOrThrow(const std::string& name) {
  const RuntimeStatus st = init(name);
  if (!st.ok()) throw IpcError(st.message);
}

bool Runtime::initialized() {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  return s.initialized;
}

std::string Runtime::name() {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  return s.name;
}

bool Runtime::inProcess() {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  return s.initialized && s.in_process;
}

std::string Runtime::uniqueName(const std::string& base) { return base + "-" + std::to_string(::getpid()); }

namespace detail {

void setInProcessRouDi(InProcessRouDi* roudi) {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (roudi == nullptr && s.in_process) {
    // The single-process runtime dies with its RouDi: the process may register again with the next one.
    s.initialized = false;
    s.in_process = false;
    s.name.clear();
  }
  s.roudi = roudi;
}

bool inProcessRouDiActive() {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  return s.roudi != nullptr;
}

void portCreated() { g_live_ports.fetch_add(1, std::memory_order_relaxed); }
void portDestroyed() { g_live_ports.fetch_sub(1, std::memory_order_relaxed); }
int livePorts() { return g_live_ports.load(std::memory_order_relaxed); }

}  // namespace detail
}  // namespace agi::ipc
