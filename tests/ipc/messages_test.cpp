// The messages, their conversions to and from modules/core types, and the memory configuration they need.
// No RouDi here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "ipc/convert.hpp"
#include "ipc/memory_config.hpp"
#include "ipc/messages.hpp"
#include "ipc/topics.hpp"

namespace agi::ipc {
namespace {

template <class T>
void expectLayout() {
  static_assert(std::is_trivially_copyable_v<T> && std::is_standard_layout_v<T>);
  EXPECT_EQ(offsetof(T, header), 0u);
  EXPECT_EQ(alignof(T), 8u);
}

TEST(IpcMessages, EveryMessageIsPlainDataStartingWithItsHeader) {
  expectLayout<StateEstimate>();
  expectLayout<ImuBatch>();
  expectLayout<PoseSample>();
  expectLayout<RotorSpeeds>();
  expectLayout<CommandMsg>();
  expectLayout<Telemetry>();
  expectLayout<CameraFrame>();
  expectLayout<DetectionList>();
}

TEST(IpcMessages, TypeIdsAreDistinct) {
  const std::uint32_t ids[] = {StateEstimate::kTypeId, ImuBatch::kTypeId,  PoseSample::kTypeId,
                               RotorSpeeds::kTypeId,   CommandMsg::kTypeId, Telemetry::kTypeId,
                               CameraFrame::kTypeId,   DetectionList::kTypeId};
  for (std::size_t i = 0; i < std::size(ids); ++i) {
    for (std::size_t j = i + 1; j < std::size(ids); ++j) EXPECT_NE(ids[i], ids[j]) << i << " " << j;
  }
}

TEST(IpcMessages, DefaultConstructedMessagesAreEmptyAndStampless) {
  const StateEstimate e;
  EXPECT_EQ(e.header.sequence, 0u);
  EXPECT_TRUE(std::isnan(e.t));
  EXPECT_EQ(e.q[0], 1.0);
  EXPECT_EQ(e.covariance_size, 0u);
  const DetectionList d;
  EXPECT_EQ(d.count, 0u);
}

TEST(IpcMessages, StateEstimateRoundTripsAQuadState) {
  QuadState x;
  x.t = 12.5;
  x.p = {1, 2, 3};
  x.q = Quaternion(Eigen::AngleAxisd(0.7, Vector3(0.2, -0.5, 1.0).normalized()));
  x.v = {-1, 0.5, 2};
  x.w = {0.1, -0.2, 0.3};
  x.a = {4, 5, 6};
  x.bw = {0.01, 0.02, 0.03};
  x.ba = {-0.1, -0.2, -0.3};
  x.fd = {0.5, 0, -0.5};
  x.tau = {9, 9, 9};  // not carried
  StateEstimate m;
  toIpc(x, m);
  EXPECT_EQ(m.q[0], x.q.w());  // w first in the message
  EXPECT_EQ(m.q[1], x.q.x());
  const QuadState y = fromIpc(m);
  EXPECT_EQ(y.t, x.t);
  EXPECT_EQ(y.p, x.p);
  EXPECT_EQ(y.q.coeffs(), x.q.coeffs());
  EXPECT_EQ(y.v, x.v);
  EXPECT_EQ(y.w, x.w);
  EXPECT_EQ(y.a, x.a);
  EXPECT_EQ(y.bw, x.bw);
  EXPECT_EQ(y.ba, x.ba);
  EXPECT_EQ(y.fd, x.fd);
  EXPECT_EQ(y.tau, Vector3::Zero());
  EXPECT_TRUE(y.valid());
}

TEST(IpcMessages, SensorsAndCommandsRoundTrip) {
  ImuSample imu;
  imu.t = 1.25;
  imu.acc = {0.1, 0.2, 9.8};
  imu.gyro = {-0.3, 0.2, 0.1};
  const ImuSample imu2 = fromIpc(toIpc(imu));
  EXPECT_EQ(imu2.t, imu.t);
  EXPECT_EQ(imu2.acc, imu.acc);
  EXPECT_EQ(imu2.gyro, imu.gyro);

  Pose pose;
  pose.t = 2.0;
  pose.p = {3, -4, 5};
  pose.q = quatFromWxyz(0.5, 0.5, -0.5, 0.5);
  PoseSample pm;
  toIpc(pose, pm);
  const Pose pose2 = fromIpc(pm);
  EXPECT_EQ(pose2.p, pose.p);
  EXPECT_EQ(pose2.q.coeffs(), pose.q.coeffs());

  RotorSpeedSample rs;
  rs.t = 3.0;
  rs.speeds = {100, 200, 300, 400};
  RotorSpeeds rm;
  toIpc(rs, rm);
  EXPECT_EQ(fromIpc(rm).speeds, rs.speeds);

  for (const Command& c : {Command::rotorThrusts(4.0, Vector4(1, 2, 3, 4)),
                           Command::collectiveThrustBodyRates(5.0, 7.5, Vector3(0.1, 0.2, 0.3))}) {
    CommandMsg cm;
    toIpc(c, cm);
    const Command c2 = fromIpc(cm);
    EXPECT_EQ(c2.t, c.t);
    EXPECT_EQ(c2.mode, c.mode);
    EXPECT_EQ(c2.thrusts, c.thrusts);
    EXPECT_EQ(c2.collective_thrust, c.collective_thrust);
    EXPECT_EQ(c2.body_rates, c.body_rates);
    EXPECT_TRUE(c2.valid());
  }
}

TEST(IpcMessages, AnUnknownCommandModeIsAnInvalidCommand) {
  CommandMsg cm;
  cm.t = 1.0;
  cm.mode = 7;
  EXPECT_EQ(fromIpc(cm).mode, CommandMode::kNone);
  EXPECT_FALSE(fromIpc(cm).valid());
}

TEST(IpcMessages, BatchesAndListsRefuseWhatDoesNotFit) {
  ImuBatch b;
  for (std::size_t i = 0; i < ImuBatch::kCapacity; ++i) EXPECT_TRUE(b.push(ImuReading{static_cast<double>(i)}));
  EXPECT_FALSE(b.push(ImuReading{99.0}));
  EXPECT_EQ(b.count, ImuBatch::kCapacity);
  EXPECT_EQ(b.overflow, 1u);
  DetectionList d;
  for (std::size_t i = 0; i < DetectionList::kCapacity; ++i) EXPECT_TRUE(d.push(Detection{}));
  EXPECT_FALSE(d.push(Detection{}));
}

TEST(IpcMessages, CameraFrameTakesImagesUpToItsPayload) {
  // A CameraFrame is big: keep it off the stack.
  auto frame = std::make_unique<CameraFrame>();
  EXPECT_TRUE(frame->setImage(1920, 1080, ImageEncoding::kGrey8));
  EXPECT_EQ(frame->step, 1920u);
  EXPECT_EQ(frame->payload_bytes, 1920u * 1080u);
  EXPECT_TRUE(frame->setImage(640, 480, ImageEncoding::kDepth32f));
  EXPECT_EQ(frame->payload_bytes, 640u * 480u * 4u);
  EXPECT_TRUE(frame->setImage(1024, 1024, ImageEncoding::kDepth32f));  // exactly 4 MiB
  EXPECT_FALSE(frame->setImage(1920, 1080, ImageEncoding::kDepth32f));  // 7.9 MB
  EXPECT_EQ(frame->width, 1024u);                                       // unchanged by the refusal
  EXPECT_FALSE(frame->setImage(0, 10, ImageEncoding::kGrey8));
  EXPECT_FALSE(frame->setImage(10, 10, ImageEncoding::kNone));
}

TEST(IpcMessages, TopicTableBindsNamesToTypes) {
  static_assert(std::is_same_v<decltype(topics::kCamera)::Message, CameraFrame>);
  EXPECT_STREQ(topics::kStateEstimate.event, "state_estimate");
  EXPECT_STREQ(topics::kStateEstimate.withInstance("drone2").instance, "drone2");
  EXPECT_STREQ(topics::kStateEstimate.withInstance("drone2").event, "state_estimate");
}

TEST(IpcMemoryConfig, EveryMessageFitsAPoolAndTheCameraFrameTheLargest) {
  const auto& pools = agiMemPools();
  for (std::size_t i = 1; i < pools.size(); ++i) EXPECT_LT(pools[i - 1].chunk_payload_bytes, pools[i].chunk_payload_bytes);
  for (std::size_t size : {sizeof(StateEstimate), sizeof(ImuBatch), sizeof(PoseSample), sizeof(RotorSpeeds),
                           sizeof(CommandMsg), sizeof(Telemetry), sizeof(DetectionList)}) {
    const MemPoolSpec* p = poolFor(pools, size);
    ASSERT_NE(p, nullptr) << size;
    EXPECT_LE(p->chunk_payload_bytes, 4096u) << size;
  }
  const MemPoolSpec* cam = poolFor(pools, sizeof(CameraFrame));
  ASSERT_NE(cam, nullptr);
  EXPECT_EQ(cam, &pools.back());
  EXPECT_EQ(cam->chunk_payload_bytes, sizeof(CameraFrame));
  EXPECT_EQ(poolFor(pools, sizeof(CameraFrame) + 1), nullptr);
  // The ipc-bench payloads (whole messages of 256 B .. 4 MiB).
  for (std::size_t size : {256u, 65536u, 1048576u, 4194304u}) EXPECT_NE(poolFor(pools, size), nullptr) << size;
}

TEST(IpcMemoryConfig, ShippedTomlIsTheBuiltInTableAndIceoryxReadsIt) {
  const std::string path = "configs/iceoryx/roudi.toml";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), toRouDiToml(agiMemPools())) << "regenerate it: build/bin/agi roudi --print-config > " << path;
  std::vector<MemPoolSpec> read;
  std::string error;
  ASSERT_TRUE(readRouDiToml(path, &read, &error)) << error;
  ASSERT_EQ(read.size(), agiMemPools().size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].chunk_payload_bytes, agiMemPools()[i].chunk_payload_bytes);
    EXPECT_EQ(read[i].chunk_count, agiMemPools()[i].chunk_count);
  }
}

TEST(IpcMemoryConfig, ABadTomlIsRefusedWithTheFileAndIceoryxsReason) {
  const std::string path = (std::filesystem::temp_directory_path() / "agi_ipc_bad_roudi.toml").string();
  {
    std::ofstream out(path);
    out << "[[segment]]\n[[segment.mempool]]\nsize = 128\ncount = 10\n";  // no [general]
  }
  std::vector<MemPoolSpec> pools;
  std::string error;
  EXPECT_FALSE(readRouDiToml(path, &pools, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("NO_GENERAL_SECTION"), std::string::npos) << error;
  EXPECT_FALSE(readRouDiToml(path + ".missing", &pools, &error));
  EXPECT_NE(error.find("no such file"), std::string::npos) << error;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace agi::ipc
