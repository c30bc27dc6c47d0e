// No RouDi: Runtime::init fails at once with a message that says how to start one (iceoryx alone would wait 60 s
// and abort). Each check runs in a child process, so that a hang is killed at the deadline instead of stalling
// the suite, while the test holds the machine-wide lock so that no RouDi of ours starts meanwhile.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

#include "forked_child.hpp"
#include "ipc/daemon.hpp"
#include "ipc/ipc_error.hpp"
#include "ipc/roudi.hpp"
#include "ipc/runtime.hpp"
#include "ipc_test_util.hpp"

namespace agi::ipc {
namespace {

using test::ForkedChild;

TEST(IpcNoDaemon, RuntimeInitFailsFastAndNamesAgiRoudi) {
  ForkedChild child([] {
    const auto start = std::chrono::steady_clock::now();
    const RuntimeStatus st = Runtime::init("ipc-test-no-daemon");
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ForkedChild::report(std::to_string(elapsed));
    ForkedChild::report(st.message);
    if (st.error != RuntimeError::kNoDaemon) return 1;
    if (Runtime::initialized()) return 2;
    try {
      Runtime::initOrThrow("ipc-test-no-daemon");
      return 3;
    } catch (const IpcError&) {
    }
    return 0;
  });
  DaemonLock lock(test::kLockWaitS);  // none of ours starts while we look
  if (daemonRunning()) GTEST_SKIP() << "a RouDi not started by agi runs on this machine: " << daemonStatus().detail;
  child.go();
  const auto start = std::chrono::steady_clock::now();
  const int code = child.wait(20.0);  // iceoryx alone: 60 s, then SIGABRT (code 134)
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(code, 0) << child.output();
  const std::string out = child.output();
  const double elapsed = std::stod(out.substr(0, out.find('\n')));
  std::printf("Runtime::init without a RouDi returned after %.6f s: %s", elapsed, out.substr(out.find('\n') + 1).c_str());
  // "Well under a second"; the bound is generous for a loaded machine (measured: about 50 us).
  EXPECT_LT(elapsed, 5.0);
  EXPECT_LT(waited, 10.0);
  EXPECT_NE(out.find("agi roudi"), std::string::npos) << out;
  EXPECT_NE(out.find("ipc-test-no-daemon"), std::string::npos) << out;
}

TEST(IpcNoDaemon, ALeftOverSocketIsNotARunningDaemonAndANewRouDiReplacesIt) {
  {
    DaemonLock lock(test::kLockWaitS);
    if (daemonRunning()) GTEST_SKIP() << "a RouDi not started by agi runs: " << daemonStatus().detail;
    // What a RouDi killed with -9 leaves: a socket file nobody has bound.
    std::filesystem::remove(kRouDiSocketPath);
    const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, kRouDiSocketPath, sizeof(addr.sun_path) - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)), 0);
    EXPECT_TRUE(daemonRunning());  // bound: "answers"
    ::close(fd);
    ASSERT_TRUE(std::filesystem::exists(kRouDiSocketPath));
    const DaemonStatus st = daemonStatus();
    EXPECT_FALSE(st.running);
    EXPECT_NE(st.detail.find("left over"), std::string::npos) << st.detail;
  }
  {
    ScopedRouDi roudi(test::testRouDi());
    EXPECT_TRUE(daemonRunning()) << daemonStatus().detail;
  }
  EXPECT_FALSE(std::filesystem::exists(kRouDiSocketPath));
  EXPECT_FALSE(daemonRunning());
}

TEST(IpcNoDaemon, BadRuntimeNamesAreRefusedBeforeAnythingElse) {
  const std::vector<std::string> names = {"", "roudi", "has space", "a/b", ".hidden", std::string(91, 'x')};
  for (const std::string& name : names) {
    const RuntimeStatus st = Runtime::init(name);
    EXPECT_EQ(st.error, RuntimeError::kBadName) << name;
  }
  EXPECT_FALSE(Runtime::initialized());
}

}  // namespace
}  // namespace agi::ipc
