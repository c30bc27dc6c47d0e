// RouDi in this process (ScopedRouDi): start, serve, stop, and what it leaves behind (nothing).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "forked_child.hpp"
#include "ipc/daemon.hpp"
#include "ipc/ipc_error.hpp"
#include "ipc/messages.hpp"
#include "ipc/publisher.hpp"
#include "ipc/roudi.hpp"
#include "ipc/runtime.hpp"
#include "ipc/topics.hpp"
#include "ipc_test_util.hpp"

namespace agi::ipc {
namespace {

using test::ForkedChild;
namespace fs = std::filesystem;

TEST(IpcRouDi, StartAndStopLeaveNoSharedMemoryOrSocketsBehind) {
  std::vector<std::string> shm;
  {
    ScopedRouDi roudi(test::testRouDi());
    EXPECT_TRUE(daemonRunning());
    shm = roudi.sharedMemoryPaths();
    ASSERT_EQ(shm.size(), 2u);
    for (const std::string& p : shm) EXPECT_TRUE(fs::exists(p)) << p;
    EXPECT_TRUE(fs::exists(kRouDiSocketPath));
    EXPECT_GE(fs::file_size(shm[1]), poolBytes(agiMemPools()));
    // A client comes and goes.
    ASSERT_TRUE(Runtime::init("ipc-test-cleanup").ok());
    Publisher<PoseSample> pub(topics::kPose);
    EXPECT_TRUE(pub.publishCopy(PoseSample{}));
  }
  for (const std::string& p : shm) EXPECT_FALSE(fs::exists(p)) << p;
  EXPECT_FALSE(fs::exists(kRouDiSocketPath));
  EXPECT_FALSE(fs::exists(std::string(kRouDiSocketPath) + ".lock"));
  EXPECT_FALSE(fs::exists(kRouDiUniqueLockPath));
  EXPECT_FALSE(daemonRunning());
  EXPECT_FALSE(Runtime::initialized());  // the single-process runtime went with its RouDi
}

TEST(IpcRouDi, TheProcessMayRegisterAgainWithTheNextRouDi) {
  for (int i = 0; i < 2; ++i) {
    ScopedRouDi roudi(test::testRouDi());
    ASSERT_TRUE(Runtime::init("ipc-test-again").ok()) << i;
    Publisher<PoseSample> pub(topics::kPose);
    EXPECT_TRUE(pub.publishCopy(PoseSample{})) << i;
  }
}

TEST(IpcRouDi, ASecondRouDiInTheSameProcessIsRefused) {
  ScopedRouDi roudi(test::testRouDi());
  EXPECT_THROW(ScopedRouDi second(RouDiOptions{}), IpcError);
  EXPECT_TRUE(daemonRunning());  // the first one is untouched
}

TEST(IpcRouDi, AnotherProcessHoldingTheLockIsNamedNotWaitedForever) {
  ForkedChild holder([] {
    DaemonLock lock(test::kLockWaitS);
    ForkedChild::notify();
    return ForkedChild::awaitSignal(60.0) ? 0 : 1;
  });
  holder.go();
  ASSERT_TRUE(holder.awaitNotify(test::kLockWaitS + 10.0));
  try {
    RouDiOptions o;
    o.lock_wait_s = 0.2;
    ScopedRouDi roudi(o);
    ADD_FAILURE() << "started beside another RouDi's lock";
  } catch (const IpcError& e) {
    EXPECT_NE(std::string(e.what()).find("pid " + std::to_string(holder.pid())), std::string::npos) << e.what();
  }
  EXPECT_FALSE(daemonRunning());
  holder.signal();
  EXPECT_EQ(holder.wait(30.0), 0);
}

TEST(IpcRouDi, WithTheShippedTomlItServesCameraFramesUpToIceoryxsLoanLimit) {
  RouDiOptions o = test::testRouDi();
  o.config_path = "configs/iceoryx/roudi.toml";
  ScopedRouDi roudi(o);
  EXPECT_EQ(roudi.pools().back().chunk_payload_bytes, sizeof(CameraFrame));
  ASSERT_TRUE(Runtime::init("ipc-test-camera-loans").ok());
  Publisher<CameraFrame> pub(topics::kCamera, {0});
  // Eight loans at once (iceoryx's MAX_CHUNKS_ALLOCATED_PER_PUBLISHER_SIMULTANEOUSLY); the ninth is refused.
  std::vector<Publisher<CameraFrame>::Sample> loans;
  for (int i = 0; i < 8; ++i) {
    loans.push_back(pub.loan());
    ASSERT_TRUE(loans.back()) << i;
    ASSERT_TRUE(loans.back()->setImage(1920, 1080, ImageEncoding::kGrey8));
  }
  EXPECT_FALSE(pub.loan());
  EXPECT_EQ(pub.loanFailures(), 1u);
  loans.clear();  // returned unpublished
  EXPECT_TRUE(pub.loan());
}

TEST(IpcRouDi, ABadConfigurationFileStopsStartUpWithItsName) {
  RouDiOptions o = test::testRouDi();
  o.config_path = "configs/iceoryx/no_such_file.toml";
  try {
    ScopedRouDi roudi(o);
    ADD_FAILURE() << "started without its configuration";
  } catch (const IpcError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_file.toml"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(daemonRunning());
}

}  // namespace
}  // namespace agi::ipc
