#include "ipc/iceoryx_setup.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <mutex>

#include "iceoryx_hoofs/cxx/generic_raii.hpp"
#include "iceoryx_hoofs/error_handling/error_handling.hpp"
#include "iceoryx_hoofs/log/logmanager.hpp"

namespace agi::ipc::detail {
namespace {

std::atomic<std::uint64_t> g_errors{0};

void handleError(const iox::Error error, const std::function<void()> callback, const iox::ErrorLevel level) {
  const char* name = iox::ErrorHandler::toString(error);
  if (callback) callback();
  switch (level) {
    case iox::ErrorLevel::FATAL:
      std::fprintf(stderr, "ipc: fatal iceoryx error %s: aborting\n", name);
      std::abort();
    case iox::ErrorLevel::SEVERE:
      g_errors.fetch_add(1, std::memory_order_relaxed);
      std::fprintf(stderr, "ipc: iceoryx error %s (severe; the call returns its error)\n", name);
      return;
    case iox::ErrorLevel::MODERATE:
      g_errors.fetch_add(1, std::memory_order_relaxed);
      std::fprintf(stderr, "ipc: iceoryx error %s\n", name);
      return;
  }
}

iox::log::LogLevel levelFromEnvironment() {
  const char* v = std::getenv("AGI_IOX_LOG_LEVEL");
  if (v == nullptr) return iox::log::LogLevel::kWarn;
  struct Named {
    const char* name;
    iox::log::LogLevel level;
  };
  static constexpr Named kLevels[] = {{"off", iox::log::LogLevel::kOff},     {"fatal", iox::log::LogLevel::kFatal},
                                      {"error", iox::log::LogLevel::kError}, {"warn", iox::log::LogLevel::kWarn},
                                      {"info", iox::log::LogLevel::kInfo},   {"debug", iox::log::LogLevel::kDebug},
                                      {"verbose", iox::log::LogLevel::kVerbose}};
  for (const Named& n : kLevels) {
    if (std::strcmp(v, n.name) == 0) return n.level;
  }
  std::fprintf(stderr, "ipc: AGI_IOX_LOG_LEVEL='%s' is not one of off|fatal|error|warn|info|debug|verbose; using warn\n",
               v);
  return iox::log::LogLevel::kWarn;
}

}  // namespace

void prepareIceoryx() {
  static std::once_flag once;
  std::call_once(once, [] {
    // The RAII object would restore iceoryx's handler when destroyed: it lives until the process exits.
    static iox::cxx::GenericRAII handler = iox::ErrorHandler::setTemporaryErrorHandler(&handleError);
    iox::log::LogManager::GetLogManager().SetDefaultLogLevel(levelFromEnvironment(),
                                                             iox::log::LogLevelOutput::kHideLogLevel);
  });
}

std::uint64_t iceoryxErrorCount() { return g_errors.load(std::memory_order_relaxed); }

}  // namespace agi::ipc::detail
