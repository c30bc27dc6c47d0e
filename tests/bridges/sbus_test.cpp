// SBUS frames, the Agilicious channel map and the SBUS bridge, without a port (the genuine Betaflight flying these
// frames: tests/executive/links/betaflight_sitl_test.cpp, SbusFramesArmBetaflightAndTurnTheRightWay).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "modules/bridges/betaflight_sitl_packets.hpp"
#include "modules/bridges/bridge_registry.hpp"
#include "modules/bridges/fixed_frame_stream.hpp"
#include "modules/bridges/sbus_bridge.hpp"
#include "modules/bridges/sbus_codec.hpp"
#include "modules/core/params.hpp"
#include "tests/support/allocation_counter.hpp"

namespace agi {
namespace {

QuadrotorModel kingfisher() {
  const char* dir = std::getenv("AGI_SOURCE_DIR");
  return QuadrotorModel::fromFile(std::string(dir != nullptr ? dir : AGI_SOURCE_DIR_DEFAULT) +
                                  "/hardware/quads/kingfisher.yaml");
}

constexpr double kDegToRad = M_PI / 180.0;

/// Keeps every frame written; refuses all when full.
class RecordingSink final : public ByteSink {
 public:
  bool write(std::span<const std::uint8_t> frame, std::uint64_t /*command_id*/) noexcept override {
    if (refuse) return false;
    last.assign(frame.begin(), frame.end());
    ++frames;
    return true;
  }
  std::vector<std::uint8_t> last;
  int frames{0};
  bool refuse{false};
};

sbus::Frame decoded(const std::vector<std::uint8_t>& bytes) {
  sbus::Frame f;
  EXPECT_EQ(sbus::decode(bytes, &f), sbus::DecodeStatus::kOk);
  return f;
}

TEST(SbusCodec, EveryChannelValueSurvivesARoundTripOnEveryChannel) {
  std::array<std::uint8_t, sbus::kFrameSize> bytes{};
  for (int v = 0; v <= sbus::kRawMax; ++v) {
    sbus::Frame f;
    // Each channel a different value, so that a bit leaking into a neighbour shows.
    for (int k = 0; k < sbus::kChannelCount; ++k) {
      f.channels[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>((v + 131 * k) % (sbus::kRawMax + 1));
    }
    f.ch17 = (v & 1) != 0;
    f.failsafe = (v & 2) != 0;
    ASSERT_EQ(sbus::encode(f, bytes), Status::kOk);
    sbus::Frame back;
    ASSERT_EQ(sbus::decode(bytes, &back), sbus::DecodeStatus::kOk);
    ASSERT_EQ(back.channels, f.channels) << "value " << v;
    ASSERT_EQ(back.ch17, f.ch17);
    ASSERT_EQ(back.failsafe, f.failsafe);
    ASSERT_FALSE(back.ch18 || back.frame_lost);
  }
}

TEST(SbusCodec, AFrameFromKnownChannelsMatchesByteByByte) {
  sbus::Frame f;
  f.channels[0] = 0x123;  // 001 0010 0011
  f.channels[1] = 0x456;  // 100 0101 0110
  f.channels[15] = 0x7FF;
  f.frame_lost = true;
  f.failsafe = true;
  std::array<std::uint8_t, sbus::kFrameSize> bytes{};
  ASSERT_EQ(sbus::encode(f, bytes), Status::kOk);
  std::array<std::uint8_t, sbus::kFrameSize> expected{};
  expected[0] = 0x0F;
  expected[1] = 0x23;                 // ch0[7:0]
  expected[2] = 0x01 | (0x16 << 3);   // ch0[10:8] | ch1[4:0] << 3 = 0xB1
  expected[3] = 0x22;                 // ch1[10:5], ch2[1:0] = 0
  expected[21] = 0xE0;                // ch15 starts at bit 165 = byte 21 bit 5
  expected[22] = 0xFF;
  expected[23] = 0x0C;                // frame lost (bit 2) | failsafe (bit 3)
  expected[24] = 0x00;
  EXPECT_EQ(bytes, expected);
  EXPECT_EQ(bytes[2], 0xB1);
}

TEST(SbusCodec, FlagsHaveTheirOwnBits) {
  std::array<std::uint8_t, sbus::kFrameSize> bytes{};
  const std::array<std::uint8_t, 4> bit{0x01, 0x02, 0x04, 0x08};
  for (int i = 0; i < 4; ++i) {
    sbus::Frame f;
    f.ch17 = i == 0;
    f.ch18 = i == 1;
    f.frame_lost = i == 2;
    f.failsafe = i == 3;
    ASSERT_EQ(sbus::encode(f, bytes), Status::kOk);
    EXPECT_EQ(bytes[23], bit[static_cast<std::size_t>(i)]);
    const sbus::Frame back = decoded(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
    EXPECT_EQ(back.ch17, f.ch17);
    EXPECT_EQ(back.ch18, f.ch18);
    EXPECT_EQ(back.frame_lost, f.frame_lost);
    EXPECT_EQ(back.failsafe, f.failsafe);
  }
}

TEST(SbusCodec, DecoderNamesBadStartEndAndShortFrames) {
  std::array<std::uint8_t, sbus::kFrameSize> bytes{};
  ASSERT_EQ(sbus::encode(sbus::Frame{}, bytes), Status::kOk);
  sbus::Frame f;
  f.channels[3] = 77;
  const sbus::Frame before = f;
  EXPECT_EQ(sbus::decode(std::span<const std::uint8_t>(bytes.data(), 24), &f), sbus::DecodeStatus::kShort);
  bytes[0] = 0x0E;
  EXPECT_EQ(sbus::decode(bytes, &f), sbus::DecodeStatus::kBadStart);
  bytes[0] = 0x0F;
  bytes[24] = 0x04;  // an SBUS2 telemetry slot byte
  EXPECT_EQ(sbus::decode(bytes, &f), sbus::DecodeStatus::kBadEnd);
  EXPECT_EQ(f.channels, before.channels);  // untouched
  EXPECT_STREQ(sbus::toString(sbus::DecodeStatus::kBadEnd), "bad_end");
  // The encoder refuses a value above 11 bits and a short buffer.
  sbus::Frame wide;
  wide.channels[0] = 2048;
  EXPECT_EQ(sbus::encode(wide, bytes), Status::kInvalidInput);
  EXPECT_EQ(sbus::encode(sbus::Frame{}, std::span<std::uint8_t>(bytes.data(), 24)), Status::kInvalidInput);
}

TEST(SbusCodec, BetaflightReadsTheReferenceMicroseconds) {
  EXPECT_EQ(sbus::betaflightUs(173), 988);
  EXPECT_EQ(sbus::betaflightUs(192), 1000);
  EXPECT_EQ(sbus::betaflightUs(992), 1500);
  EXPECT_EQ(sbus::betaflightUs(1792), 2000);
  EXPECT_EQ(sbus::betaflightUs(1812), 2012);
  EXPECT_EQ(sbus::rawFromUs(1000.0), 192);
  EXPECT_EQ(sbus::rawFromUs(1500.0), 992);
  EXPECT_EQ(sbus::rawFromUs(2000.0), 1792);
  EXPECT_EQ(sbus::rawFromUs(900.0), 192);  // clamped to full stick
  // Every whole microsecond of 1000..2000 maps to a raw value that Betaflight reads back within 1 us.
  for (int us = 1000; us <= 2000; ++us) EXPECT_NEAR(sbus::betaflightUs(sbus::rawFromUs(us)), us, 1);
}

TEST(SbusChannelMap, RatesScaleLinearlyToTheMaximaAndYawIsMirrored) {
  const sbus::ChannelMap map(kingfisher());
  const Vector3 max = map.params().rate_max_dps * kDegToRad;  // [rad/s]
  EXPECT_DOUBLE_EQ(map.rateRaw(0, 0.0), 992.0);
  EXPECT_NEAR(map.rateRaw(0, max.x()), 1792.0, 1e-9);
  EXPECT_NEAR(map.rateRaw(1, -max.y()), 192.0, 1e-9);
  EXPECT_NEAR(map.rateRaw(0, -0.5 * max.x()), 592.0, 1e-9);
  EXPECT_NEAR(map.rateRaw(2, max.z()), 192.0, 1e-9);  // +wz (counter-clockwise) is yaw stick left
  EXPECT_NEAR(map.rateRaw(2, -max.z()), 1792.0, 1e-9);
  sbus::Frame f;
  const double hover = kingfisher().mass * kGravity;
  ASSERT_EQ(map.channels(Command::collectiveThrustBodyRates(0.0, hover, Vector3(2.0 * max.x(), 0.25 * max.y(), 1.0)),
                         true, &f),
            Status::kOk);
  EXPECT_EQ(f.channels[sbus::kRollChannel], 1792);  // beyond the maximum: clamped
  EXPECT_EQ(f.channels[sbus::kPitchChannel], 1192);  // 992 + 800 / 4
  EXPECT_EQ(f.channels[sbus::kYawChannel], std::lround(992.0 - 800.0 / max.z()));
  EXPECT_EQ(f.channels[sbus::kArmChannel], 1792);
  EXPECT_EQ(f.channels[sbus::kAux2Channel], 1792);
  ASSERT_EQ(map.channels(Command::off(0.0), false, &f), Status::kOk);
  EXPECT_EQ(f.channels[sbus::kThrottleChannel], 192);
  EXPECT_EQ(f.channels[sbus::kRollChannel], 992);
  EXPECT_EQ(f.channels[sbus::kArmChannel], 192);
  EXPECT_EQ(f.channels[sbus::kAux2Channel], 1792);
  // Rotor thrusts: only the pilot's armed idle (four equal) passes, as throttle low; any other split is refused.
  EXPECT_EQ(map.channels(Command::rotorThrusts(0.0, Vector4(1.0, 1.0, 1.0, 1.2)), true, &f), Status::kInvalidInput);
  ASSERT_EQ(map.channels(Command::rotorThrusts(0.0, Vector4::Constant(0.05)), true, &f), Status::kOk);
  EXPECT_EQ(f.channels[sbus::kThrottleChannel], 192);
  EXPECT_EQ(f.channels[sbus::kArmChannel], 1792);
}

TEST(SbusBridge, ThePilotsArmedIdleIsSentArmedWithTheThrottleLow) {
  RecordingSink sink;
  SbusBridge bridge(sink, kingfisher());
  ASSERT_EQ(bridge.send(Command::rotorThrusts(0.0, Vector4::Constant(0.05))), Status::kOk);
  const sbus::Frame f = decoded(sink.last);
  EXPECT_EQ(f.channels[sbus::kArmChannel], 1792);
  EXPECT_EQ(f.channels[sbus::kThrottleChannel], 192);
  EXPECT_EQ(bridge.send(Command::rotorThrusts(0.0, Vector4(0.05, 0.05, 0.05, 0.5))), Status::kInvalidInput);
}

TEST(SbusChannelMap, ThrottleFollowsTheThrustMap) {
  const QuadrotorModel m = kingfisher();
  const sbus::ChannelMap map(m);
  // Rotor speed halfway between idle and full: ch0 halfway between 192 and 1792.
  const double mid = 0.5 * (m.rotor_speed_min + m.rotor_speed_max);
  EXPECT_NEAR(map.throttleRaw(4.0 * m.thrustFromSpeed(mid)), 992.0, 1e-6);
  EXPECT_NEAR(map.throttleRaw(4.0 * m.thrustFromSpeed(m.rotor_speed_max)), 1792.0, 1e-6);
  EXPECT_DOUBLE_EQ(map.throttleRaw(0.0), 192.0);
  EXPECT_DOUBLE_EQ(map.throttleRaw(1e6), 1792.0);
  const double quarter = m.rotor_speed_min + 0.25 * (m.rotor_speed_max - m.rotor_speed_min);
  EXPECT_NEAR(map.throttleRaw(4.0 * m.thrustFromSpeed(quarter)), 592.0, 1e-6);
}

TEST(SbusChannelMap, UsesTheSameMaximaAsTheBetaflightSettings) {
  // One set of maxima: what Betaflight's linear curve can be set to (configs/betaflight/sitl_settings.txt).
  EXPECT_EQ(sbus::ChannelMapParams{}.rate_max_dps, betaflight::SitlMappingParams{}.rate_max_dps);
  EXPECT_THROW(sbus::ChannelMap(kingfisher(), sbus::ChannelMapParams{Vector3(1020.0, 0.0, 520.0)}), ConfigError);
}

TEST(SbusBridge, FramesReachTheSitlAsTheSameMicrosecondsAsItsRcPacket) {
  const QuadrotorModel m = kingfisher();
  const betaflight::SitlMapping sitl(m);
  RecordingSink sink;
  SbusBridge bridge(sink, m);
  const double hover = m.mass * kGravity;
  for (const Vector3& w : {Vector3(0, 0, 0), Vector3(3.0, -2.0, 1.5), Vector3(-10.0, 5.0, -4.0)}) {
    for (double thrust : {0.0, 0.5 * hover, hover, 3.0 * hover}) {
      const Command c = Command::collectiveThrustBodyRates(1.0, thrust, w);
      ASSERT_EQ(bridge.send(c), Status::kOk);
      ASSERT_EQ(sink.last.size(), sbus::kFrameSize);
      const betaflight::RcPacket from_sbus = rcPacketFromSbus(decoded(sink.last), 1.0);
      betaflight::RcPacket direct;
      ASSERT_EQ(sitl.rc(1.0, c, true, &direct), Status::kOk);
      for (int k = 0; k < 5; ++k) {
        // One raw step is 0.625 us; both round to their own grid.
        EXPECT_NEAR(from_sbus.channels[static_cast<std::size_t>(k)], direct.channels[static_cast<std::size_t>(k)], 1)
            << "channel " << k << " thrust " << thrust << " rates " << w.transpose();
      }
    }
  }
  ASSERT_EQ(bridge.sendFailsafe(2.0), Status::kOk);
  const sbus::Frame off = decoded(sink.last);
  EXPECT_EQ(off.channels[sbus::kArmChannel], 192);
  EXPECT_EQ(off.channels[sbus::kThrottleChannel], 192);
  EXPECT_EQ(bridge.written(), 13U);
}

TEST(SbusBridge, ARefusedFrameIsNotReadyAndSendingAllocatesNothing) {
  const QuadrotorModel m = kingfisher();
  RecordingSink sink;
  sink.last.reserve(64);
  SbusBridge bridge(sink, m);
  const Command c = Command::collectiveThrustBodyRates(0.0, 5.0, Vector3(0.1, 0.2, 0.3));
  {
    test::AllocationScope scope;
    for (int i = 0; i < 100; ++i) ASSERT_EQ(bridge.send(c), Status::kOk);
    EXPECT_EQ(scope.count(), 0U);
  }
  sink.refuse = true;
  EXPECT_EQ(bridge.send(c), Status::kNotReady);
  EXPECT_EQ(bridge.refused(), 1U);
  sink.refuse = false;
  EXPECT_EQ(bridge.send(Command{}), Status::kOk);  // kNone: the disarmed frame
  EXPECT_EQ(decoded(sink.last).channels[sbus::kArmChannel], 192);
  EXPECT_EQ(bridge.send(Command::collectiveThrustBodyRates(0.0, NAN, Vector3::Zero())), Status::kInvalidInput);
}

TEST(SbusBridge, RegistryBuildsItWithAByteSinkAndRejectsBadMaxima) {
  const QuadrotorModel m = kingfisher();
  RecordingSink sink;
  BridgeTargets targets;
  targets.byte_sink = &sink;
  targets.quadrotor = &m;
  const auto bridge = makeBridge(ParamNode::fromString("type: sbus\nrate_max_dps: [1020, 1020, 520]\n", "b.yaml"),
                                 targets);
  EXPECT_STREQ(bridge->name(), "sbus");
  EXPECT_THROW(makeBridge(ParamNode::fromString("type: sbus\n", "b.yaml"), BridgeTargets{}), ConfigError);
  try {
    makeBridge(ParamNode::fromString("type: sbus\nrate_max_dps: [1020, -1, 520]\n", "b.yaml"), targets);
    FAIL() << "accepted a negative rate";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rate_max_dps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("b.yaml"), std::string::npos) << e.what();
  }
}

TEST(SbusStream, FramesAreFoundAgainAfterGarbageAndEveryDroppedByteIsCounted) {
  sbus::Frame a;
  a.channels.fill(992);
  a.channels[0] = 192;
  std::array<std::uint8_t, sbus::kFrameSize> bytes{};
  ASSERT_EQ(sbus::encode(a, bytes), Status::kOk);
  std::vector<std::uint8_t> line{0x55, 0x0F, 0x12};  // a receiver joining mid-frame: three stray bytes
  auto frames_of = [&](int n) {
    for (int i = 0; i < n; ++i) {
      for (std::uint8_t b : bytes) line.push_back(b);
    }
  };
  frames_of(5);
  for (std::uint8_t b : {0x0F, 0x00, 0x00, 0x07}) line.push_back(b);  // a line glitch between frames
  frames_of(3);
  FixedFrameStream<sbus::kFrameSize> stream;
  int frames = 0;
  auto valid = [](std::span<const std::uint8_t, sbus::kFrameSize> f) {
    return sbus::decode(f, nullptr) == sbus::DecodeStatus::kOk;
  };
  // Byte by byte, as a UART hands them over.
  for (std::uint8_t b : line) {
    stream.push(std::span<const std::uint8_t>(&b, 1), valid, [&](std::span<const std::uint8_t, sbus::kFrameSize> f) {
      sbus::Frame got;
      ASSERT_EQ(sbus::decode(f, &got), sbus::DecodeStatus::kOk);
      EXPECT_EQ(got.channels, a.channels);
      ++frames;
    });
  }
  EXPECT_EQ(frames, 8);
  EXPECT_EQ(stream.counters().garbage_bytes, 7U);
  EXPECT_EQ(stream.counters().bytes, line.size());
  EXPECT_EQ(stream.buffered(), 0U);
}

}  // namespace
}  // namespace agi
