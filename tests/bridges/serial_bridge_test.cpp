// The serial bridge against bytes worked out here by hand (fixed point, CRC-16/ARC bit by bit, the 0x7C COBS
// variant for containers without 0x7C), and the reference's OFF frame (low-level-protocols.md, test vectors).
#include "modules/bridges/serial_bridge.hpp"
#include "modules/bridges/serial_feedback.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace agi {
namespace {

namespace proto = firmware::protocol;
using Bytes = std::vector<std::uint8_t>;

std::int64_t g_now_ns = 0;
std::int64_t fakeClock() noexcept { return g_now_ns; }

struct RecordingSink final : ByteSink {
  std::vector<Bytes> frames;
  std::size_t capacity{1000};
  bool write(std::span<const std::uint8_t> frame, std::uint64_t /*command_id*/) noexcept override {
    if (frames.size() >= capacity) return false;
    frames.emplace_back(frame.begin(), frame.end());
    return true;
  }
};

// CRC-16/ARC, one bit at a time (reflected 0xA001, init 0).
std::uint16_t crcArc(const Bytes& b) {
  std::uint16_t crc = 0;
  for (std::uint8_t byte : b) {
    crc ^= byte;
    for (int i = 0; i < 8; ++i) crc = (crc & 1) ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001) : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

// The frame of one message whose container holds no 0x7C: 0x7C, code = size + 1, container, 0x7C to 16k.
Bytes expectedFrame(std::uint8_t mode, const Bytes& payload, std::uint64_t time_ns = 0) {
  Bytes message;
  message.push_back(static_cast<std::uint8_t>(11 + payload.size()));
  message.push_back(mode);
  message.push_back(0x00);
  for (int i = 0; i < 8; ++i) message.push_back(static_cast<std::uint8_t>(time_ns >> (8 * i)));
  for (std::uint8_t b : payload) message.push_back(b);
  Bytes container;
  container.push_back(static_cast<std::uint8_t>(2 + message.size()));
  container.push_back(0x01);
  for (std::uint8_t b : message) container.push_back(b);
  const std::uint16_t crc = crcArc(container);
  container.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  container.push_back(static_cast<std::uint8_t>(crc >> 8));
  Bytes frame;
  frame.push_back(0x7C);
  frame.push_back(static_cast<std::uint8_t>(container.size() + 1));
  for (std::uint8_t b : container) frame.push_back(b);
  do frame.push_back(0x7C);
  while (frame.size() % 16 != 0);
  return frame;
}

Bytes le16(std::initializer_list<int> values) {
  Bytes b;
  for (int v : values) {
    const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
    b.push_back(static_cast<std::uint8_t>(u & 0xFF));
    b.push_back(static_cast<std::uint8_t>(u >> 8));
  }
  return b;
}

class SerialBridgeTest : public ::testing::Test {
 protected:
  void SetUp() override { g_now_ns = 0; }
  SerialBridge make(SerialBridgeParams::CommandKind kind = SerialBridgeParams::CommandKind::kAuto) {
    SerialBridgeParams p;
    p.command = kind;
    return SerialBridge(p, sink, &status, &fakeClock);
  }
  RecordingSink sink;
  SerialVehicleStatus status;
};

TEST_F(SerialBridgeTest, OffCommandAtTimeZeroIsTheReferenceFrame) {
  SerialBridge bridge = make();
  ASSERT_EQ(bridge.send(Command::off(0.0)), Status::kOk);
  ASSERT_GE(sink.frames.size(), 1u);
  Bytes reference{0x7C, 0x10, 0x0D, 0x01, 0x0B, 0x01, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x9A, 0x6F};
  while (reference.size() < 32) reference.push_back(0x7C);
  EXPECT_EQ(sink.frames[0], reference);
  EXPECT_EQ(bridge.arming(), SerialArming::kOff);
}

TEST_F(SerialBridgeTest, RotorThrustCommandOnceArmedIsByteExact) {
  SerialBridge bridge = make();
  status.control_mode = 6;  // the FC flies ROTOR_THRUST
  // 1 N -> round(1 * 32767 / 327.67) = 100; 2 N -> 200; 0.5 N -> 50; 8.5 N -> 850.
  ASSERT_EQ(bridge.send(Command::rotorThrusts(0.0, Vector4(1.0, 2.0, 0.5, 8.5))), Status::kOk);
  EXPECT_EQ(sink.frames[0], expectedFrame(6, le16({100, 200, 50, 850})));
  EXPECT_EQ(bridge.arming(), SerialArming::kArmed);
}

TEST_F(SerialBridgeTest, BodyRateCommandOnceArmedIsByteExact) {
  SerialBridge bridge = make();
  status.control_mode = 7;
  // rates 1, -0.5, 0.25 rad/s at 32.767 full scale -> 1000, -500, 250; 7.5 N -> 750.
  ASSERT_EQ(bridge.send(Command::collectiveThrustBodyRates(0.0, 7.5, Vector3(1.0, -0.5, 0.25))), Status::kOk);
  EXPECT_EQ(sink.frames[0], expectedFrame(7, le16({1000, -500, 250, 750})));
}

TEST_F(SerialBridgeTest, MessageTimeIsTheHostClock) {
  SerialBridge bridge = make();
  status.control_mode = 6;
  g_now_ns = 0x0102030405060708LL;
  ASSERT_EQ(bridge.send(Command::rotorThrusts(0.0, Vector4(1.0, 1.0, 1.0, 1.0))), Status::kOk);
  EXPECT_EQ(sink.frames[0], expectedFrame(6, le16({100, 100, 100, 100}), 0x0102030405060708ULL));
}

TEST_F(SerialBridgeTest, BodyRateConfigurationSendsTheIdleCommandAsCollectiveThrust) {
  SerialBridge bridge = make(SerialBridgeParams::CommandKind::kBodyRate);
  status.control_mode = 7;
  ASSERT_EQ(bridge.send(Command::rotorThrusts(0.0, Vector4::Constant(0.05))), Status::kOk);
  EXPECT_EQ(sink.frames[0], expectedFrame(7, le16({0, 0, 0, 20})));  // 0.2 N -> 20
}

TEST_F(SerialBridgeTest, RotorThrustConfigurationRefusesABodyRateCommand) {
  SerialBridge bridge = make(SerialBridgeParams::CommandKind::kRotorThrust);
  status.control_mode = 6;
  EXPECT_EQ(bridge.send(Command::collectiveThrustBodyRates(0.0, 7.0, Vector3::Zero())), Status::kInvalidInput);
  EXPECT_TRUE(sink.frames.empty());
}

TEST_F(SerialBridgeTest, ArmingSendsOffThenArmUntilTheFeedbackSaysArmedThenTheCommand) {
  SerialBridge bridge = make();
  const Command idle = Command::rotorThrusts(0.0, Vector4::Constant(0.05));
  // A frame: 7c, code, len, count, msg_len, MODE, ...
  bridge.send(Command::off(0.0));
  sink.frames.clear();  // drop the first time-sync request
  status.control_mode = 1;  // FC OFF
  bridge.send(idle);
  EXPECT_EQ(sink.frames.back()[5], 3) << "ARM while the FC is not armed";
  EXPECT_EQ(bridge.arming(), SerialArming::kArming);
  bridge.send(idle);
  EXPECT_EQ(sink.frames.back()[5], 3);
  status.control_mode = 3;  // FC armed
  bridge.send(idle);
  EXPECT_EQ(sink.frames.back()[5], 6) << "the configured mode once armed";
  EXPECT_EQ(bridge.arming(), SerialArming::kArmed);
  bridge.send(Command::off(0.0));
  EXPECT_EQ(sink.frames.back()[5], 1) << "OFF when the pilot disarms";
  EXPECT_EQ(bridge.counters().arm, 2u);
  EXPECT_EQ(bridge.counters().commands, 1u);
}

TEST_F(SerialBridgeTest, FailsafeSendsEmergencyLatchedUntilOff) {
  SerialBridge bridge = make();
  status.control_mode = 6;
  bridge.send(Command::rotorThrusts(0.0, Vector4::Constant(2.0)));
  sink.frames.clear();
  ASSERT_EQ(bridge.sendFailsafe(0.0), Status::kOk);
  EXPECT_EQ(sink.frames.back(), expectedFrame(10, {}));
  bridge.send(Command::rotorThrusts(0.0, Vector4::Constant(2.0)));
  EXPECT_EQ(sink.frames.back()[5], 10) << "still EMERGENCY";
  bridge.send(Command::off(0.0));
  EXPECT_EQ(sink.frames.back()[5], 1);
  EXPECT_EQ(bridge.arming(), SerialArming::kOff);
}

TEST_F(SerialBridgeTest, TimeSyncRequestsGoOutAtTheConfiguredRate) {
  SerialBridge bridge = make();  // 10 Hz
  for (int i = 0; i < 500; ++i) {  // 1 s at 500 Hz
    g_now_ns = static_cast<std::int64_t>(i) * 2'000'000;
    bridge.send(Command::off(0.0));
  }
  EXPECT_EQ(bridge.counters().timesync_requests, 10u);
  EXPECT_EQ(bridge.counters().off, 500u);
  // A request carries {tc1 = 0, ts1 = host ns}: the second one at 100 ms.
  std::size_t seen = 0;
  for (const Bytes& f : sink.frames) {
    if (f[5] != 254) continue;
    if (++seen == 2) {
      Bytes payload = le16({0, 0, 0, 0});
      const std::uint64_t ts1 = 100'000'000;
      for (int i = 0; i < 8; ++i) payload.push_back(static_cast<std::uint8_t>(ts1 >> (8 * i)));
      EXPECT_EQ(f, expectedFrame(254, payload, ts1));
    }
  }
}

TEST_F(SerialBridgeTest, AFullSinkIsCountedAndNeverAPilotFailsafe) {
  SerialBridge bridge = make();
  sink.capacity = 0;
  const Status s = bridge.send(Command::off(0.0));
  EXPECT_TRUE(usable(s));
  EXPECT_EQ(bridge.counters().refused_by_sink, 2u);  // the OFF and the first time-sync request
  EXPECT_EQ(bridge.counters().frames, 0u);
}

proto::Message feedbackMessage(std::uint64_t fc_ns) {
  proto::FeedbackPayload p{};
  p.gyro_rad_s = {0.1f, -0.2f, 0.3f};
  p.accel_m_s2 = {0.5f, -0.25f, 9.75f};
  p.rotor = {1000.0f, 1100.0f, 1200.0f, 1300.0f};
  p.rotor_type = 2;
  p.quaternion_wxyz = {1.0f, 0.0f, 0.0f, 0.0f};
  p.battery_voltage_v = 16.5f;
  p.battery_current_a = 12.25f;
  p.control_mode = 6;
  return proto::make_feedback_message(fc_ns, p);
}

TEST(SerialFeedback, FeedbackIsStampedInHostTimeThroughTheTimeSync) {
  SerialFeedbackDecoder decoder;
  // The FC's clock runs 5 s behind the host's; the echo comes back after 1 ms (0.5 ms each way).
  const std::int64_t offset = 5'000'000'000;
  const std::int64_t ts1 = 20'000'000'000;
  const proto::TimeSyncPayload echo = proto::make_timesync_echo(proto::make_timesync_request(ts1),
                                                                ts1 + 500'000 - offset);
  SerialFeedback fb;
  EXPECT_FALSE(decoder.read(proto::make_timesync_message(0, echo), ts1 + 1'000'000, &fb));
  EXPECT_TRUE(decoder.timesync().initialised());
  // Feedback measured at FC time 15.2 s = host 20.2 s; the executive's t = 0 is host 20 s.
  const auto fc = static_cast<std::uint64_t>(15'200'000'000);
  ASSERT_TRUE(decoder.read(feedbackMessage(fc), 20'201'000'000, &fb));
  EXPECT_TRUE(fb.synced);
  EXPECT_EQ(fb.host_ns, 20'200'000'000);
  const SerialFeedbackSamples s = toSamples(fb, 20'000'000'000);
  EXPECT_NEAR(s.imu.t, 0.2, 1e-9);
  EXPECT_FLOAT_EQ(static_cast<float>(s.imu.gyro.y()), -0.2f);
  EXPECT_FLOAT_EQ(static_cast<float>(s.imu.acc.z()), 9.75f);
  EXPECT_NEAR(s.speeds.t, 0.2, 1e-9);
  EXPECT_DOUBLE_EQ(s.speeds.speeds[3], 1300.0);
  EXPECT_DOUBLE_EQ(s.battery.voltage, 16.5);
  EXPECT_DOUBLE_EQ(s.battery.current, 12.25);
  EXPECT_EQ(s.control_mode, 6);
}

TEST(SerialFeedback, FeedbackBeforeTheFirstTimeSyncHasOnlyTheControlMode) {
  SerialFeedbackDecoder decoder;
  SerialFeedback fb;
  ASSERT_TRUE(decoder.read(feedbackMessage(123), 456, &fb));
  EXPECT_FALSE(fb.synced);
  const SerialFeedbackSamples s = toSamples(fb, 0);
  EXPECT_FALSE(s.imu.valid());
  EXPECT_FALSE(s.battery.valid());
  EXPECT_EQ(s.control_mode, 6);
  EXPECT_EQ(decoder.counters().unsynced, 1u);
}

TEST(SerialFeedback, ThrustFeedbackCarriesNoRotorSpeeds) {
  SerialFeedbackDecoder decoder;
  proto::Message m = feedbackMessage(0);
  m.payload.feedback.rotor_type = 3;
  SerialFeedback fb;
  ASSERT_TRUE(decoder.read(m, 0, &fb));
  fb.synced = true;
  EXPECT_FALSE(toSamples(fb, 0).speeds.valid());
}

TEST(SerialFeedback, TimeSyncOnASymmetricLinkFollowsTheFcClock) {
  // 10 Hz requests for 60 s, 0.4 ms each way, FC clock 3 s behind and 20 ppm fast.
  SerialFeedbackDecoder decoder;
  const auto fcAt = [](std::int64_t host) {
    return static_cast<std::int64_t>(static_cast<double>(host - 3'000'000'000) * (1.0 + 20e-6));
  };
  for (int i = 0; i < 600; ++i) {
    const std::int64_t sent = 10'000'000'000 + static_cast<std::int64_t>(i) * 100'000'000;
    const proto::TimeSyncPayload echo = proto::make_timesync_echo(proto::make_timesync_request(sent), fcAt(sent + 400'000));
    SerialFeedback fb;
    (void)decoder.read(proto::make_timesync_message(0, echo), sent + 800'000, &fb);
  }
  const std::int64_t host = 70'000'000'000;
  EXPECT_NEAR(static_cast<double>(decoder.timesync().remote_to_local_ns(fcAt(host)) - host), 0.0, 20'000.0);
  EXPECT_EQ(decoder.counters().timesync_echoes, 600u);
}

TEST(SerialBridgeParams, UnknownCommandKindNamesTheKey) {
  const ParamNode node = ParamNode::fromString("type: serial\ncommand: attitude\n", "bridge.yaml");
  try {
    (void)SerialBridgeParams::fromParams(node);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("command"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rotor_thrust"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace agi
