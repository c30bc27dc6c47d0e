// `agi roudi` as a user runs it: a daemon in its own process that clients register with, stopped by SIGTERM
// (clean) or killed with -9 (leftovers, which the next RouDi replaces).
#include <gtest/gtest.h>

#include <signal.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "forked_child.hpp"
#include "ipc/daemon.hpp"
#include "ipc/publisher.hpp"
#include "ipc/roudi.hpp"
#include "ipc/runtime.hpp"
#include "ipc/subscriber.hpp"
#include "ipc/topics.hpp"
#include "ipc_test_util.hpp"
#include "rt_tools/child_process.hpp"

namespace agi::ipc {
namespace {

using test::ForkedChild;
namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A client of an external RouDi: registers, publishes to itself, reports what it saw.
int loopbackClient() {
  const RuntimeStatus st = Runtime::init(Runtime::uniqueName("ipc-test-client"));
  if (!st.ok()) {
    ForkedChild::report(st.message);
    return 10;
  }
  if (Runtime::inProcess()) return 11;
  Publisher<StateEstimate> pub(topics::kStateEstimate);
  Subscriber<StateEstimate> sub(topics::kStateEstimate, {4, 0});
  if (!test::eventually([&] { return pub.hasSubscribers(); })) return 12;
  StateEstimate m;
  m.t = 42.0;
  if (!pub.publishCopy(m)) return 13;
  StateEstimate back;
  if (!test::eventually([&] { return sub.takeNewest(&back); }) || back.t != 42.0) return 14;
  return 0;
}

class AgiRouDi : public ::testing::Test {
 protected:
  void start() {
    std::string error;
    ASSERT_TRUE(roudi_.start({AGI_BINARY, "roudi", "--config", "configs/iceoryx/roudi.toml", "--wait",
                              std::to_string(test::kLockWaitS)},
                             dir_.file("stdout.txt"), dir_.file("stderr.txt"), error))
        << error;
    ASSERT_TRUE(test::eventually([] { return daemonRunning(); }, test::kLockWaitS + 10.0))
        << slurp(dir_.file("stderr.txt"));
  }
  rt::TempDir dir_{"agi_ipc_roudi"};
  rt::ChildProcess roudi_;
};

TEST_F(AgiRouDi, ServesClientsAndCleansUpOnSigterm) {
  ForkedChild client(loopbackClient);
  start();
  client.go();
  EXPECT_EQ(client.wait(30.0), 0) << client.output();
  EXPECT_TRUE(fs::exists(kManagementShmPath));
  ::kill(roudi_.pid(), SIGTERM);
  ASSERT_TRUE(roudi_.waitFor(20.0));
  EXPECT_EQ(roudi_.exitCode(), 0) << slurp(dir_.file("stderr.txt"));
  EXPECT_FALSE(fs::exists(kManagementShmPath));
  EXPECT_FALSE(fs::exists(kRouDiSocketPath));
  EXPECT_FALSE(daemonRunning());
  const std::string err = slurp(dir_.file("stderr.txt"));
  EXPECT_NE(err.find("SIGTERM: stopping"), std::string::npos) << err;
  EXPECT_NE(err.find("mempool   4198400 B x   32"), std::string::npos) << err;
}

TEST_F(AgiRouDi, AfterKillNineTheLeftoversAreSeenAndTheNextRouDiReplacesThem) {
  ForkedChild client(loopbackClient);
  start();
  ::kill(roudi_.pid(), SIGKILL);
  ASSERT_TRUE(roudi_.waitFor(20.0));
  EXPECT_EQ(roudi_.termSignal(), SIGKILL);
  // The kernel released the locks; the files stay.
  EXPECT_TRUE(fs::exists(kManagementShmPath));
  EXPECT_TRUE(fs::exists(kRouDiSocketPath));
  const DaemonStatus st = daemonStatus();
  EXPECT_FALSE(st.running);
  EXPECT_NE(st.detail.find("left over"), std::string::npos) << st.detail;
  start();  // over the leftovers
  client.go();
  EXPECT_EQ(client.wait(30.0), 0) << client.output();
  ::kill(roudi_.pid(), SIGINT);
  ASSERT_TRUE(roudi_.waitFor(20.0));
  EXPECT_EQ(roudi_.exitCode(), 0) << slurp(dir_.file("stderr.txt"));
  EXPECT_FALSE(fs::exists(kManagementShmPath));
}

TEST(AgiRouDiStatus, StatusSaysWhetherOneRuns) {
  DaemonLock lock(test::kLockWaitS);
  if (daemonRunning()) GTEST_SKIP() << "a RouDi not started by agi runs";
  rt::TempDir dir("agi_ipc_status");
  rt::ChildProcess status;
  std::string error;
  ASSERT_TRUE(status.start({AGI_BINARY, "roudi", "--status"}, dir.file("out.txt"), dir.file("err.txt"), error));
  ASSERT_TRUE(status.waitFor(20.0));
  EXPECT_EQ(status.exitCode(), 1);
  EXPECT_NE(slurp(dir.file("out.txt")).find("no RouDi"), std::string::npos);
}

}  // namespace
}  // namespace agi::ipc
