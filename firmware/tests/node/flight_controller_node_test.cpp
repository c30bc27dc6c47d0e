// The firmware node as a host sees it: command frames in (any chunking, garbage between), feedback frames out.
#include "firmware/node/flight_controller_node.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "firmware/protocol/container.hpp"
#include "firmware/protocol/frame_decoder.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/protocol/timesync.hpp"
#include "firmware/tests/control/alloc_counter.hpp"

namespace agi::firmware::node {
namespace {

namespace pr = protocol;
using control::Mode;

constexpr float kHoverThrust = 0.75F * 9.81F / 4.0F;  // [N] per rotor, the Kingfisher

std::vector<std::uint8_t> frame_of(const pr::Message& m) {
  std::array<std::uint8_t, pr::kMaxFrameSize> buf{};
  const pr::ContainerResult r = pr::write_frame(pr::make_container(m), buf);
  EXPECT_EQ(r.status, pr::ContainerStatus::kOk);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.size)};
}

std::vector<std::uint8_t> thrust_frame(float f) {
  return frame_of(pr::make_rotor_message(pr::Mode::kRotorThrust, 1, pr::RotorCommandPayload{{f, f, f, f}}));
}
std::vector<std::uint8_t> mode_frame(pr::Mode mode) {
  if (mode == pr::Mode::kOff) return frame_of(pr::make_off_message(0));
  return frame_of(pr::make_opaque_message(mode, 0, {}));
}

// A host: decodes everything the node transmits.
struct Host {
  pr::FrameDecoder decoder;
  std::vector<pr::Message> received;

  void read(FlightControllerNode& node) {
    std::array<std::uint8_t, 2048> bytes{};
    const std::size_t n = node.tx_drain(bytes);
    std::array<pr::Container, 32> out{};
    std::span<const std::uint8_t> rest(bytes.data(), n);
    while (!rest.empty()) {
      const pr::FeedResult r = decoder.feed(rest, out);
      for (std::size_t c = 0; c < r.containers_written; ++c)
        for (std::size_t m = 0; m < out[c].count; ++m) received.push_back(out[c].messages[m]);
      rest = rest.subspan(r.bytes_consumed);
    }
  }
  std::size_t count(pr::Mode mode) const {
    std::size_t k = 0;
    for (const auto& m : received) k += m.mode == mode ? 1U : 0U;
    return k;
  }
  const pr::Message& last(pr::Mode mode) const {
    for (auto it = received.rbegin(); it != received.rend(); ++it)
      if (it->mode == mode) return *it;
    ADD_FAILURE() << "no message of that mode";
    return received.front();
  }
};

class FlightControllerNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(node.init(control::FirmwareParams{}, NodeParams{}).ok());
    in.imu.gyro = {0.1, -0.2, 0.3};
    in.imu.accel = {0.0, 0.0, 9.81};
    in.rpm.omega = {100.0, 110.0, 120.0, 130.0};
    in.rpm.valid = true;
    in.battery_voltage_v = 16.4F;
    in.battery_current_a = 2.5F;
  }
  control::LoopOutput step() {
    t_us += 1000;
    return node.step(t_us, in);
  }
  void send(const std::vector<std::uint8_t>& bytes) { node.receive(bytes, t_us); }
  void arm_and_hover() {
    send(mode_frame(pr::Mode::kOff));
    step();
    send(mode_frame(pr::Mode::kArm));
    step();
    send(thrust_frame(kHoverThrust));
    step();
  }

  FlightControllerNode node;
  NodeInputs in;
  Host host;
  std::uint64_t t_us = 0;
};

TEST_F(FlightControllerNodeTest, AnswersWithFeedbackAt500HzCarryingTheSensorsOfThePeriod) {
  for (int i = 0; i < 1000; ++i) {
    step();
    if (i % 10 == 0) host.read(node);
  }
  host.read(node);
  EXPECT_EQ(host.count(pr::Mode::kFeedback), 500U);
  EXPECT_EQ(node.counters().feedback_out, 500U);
  EXPECT_EQ(node.counters().tx_full, 0U);
  const pr::FeedbackPayload& f = host.last(pr::Mode::kFeedback).payload.feedback;
  EXPECT_FLOAT_EQ(f.gyro_rad_s[1], -0.2F);
  EXPECT_FLOAT_EQ(f.accel_m_s2[2], 9.81F);
  EXPECT_FLOAT_EQ(f.rotor[3], 130.0F);
  EXPECT_EQ(f.rotor_type, static_cast<std::uint8_t>(pr::RotorFeedbackType::kSpeedRadS));
  EXPECT_EQ(f.quaternion_wxyz[0], 1.0F);  // no attitude estimator on board: identity
  EXPECT_EQ(f.quaternion_wxyz[3], 0.0F);
  EXPECT_FLOAT_EQ(f.battery_voltage_v, 16.4F);
  EXPECT_FLOAT_EQ(f.battery_current_a, 2.5F);
  EXPECT_EQ(f.control_mode, static_cast<std::uint8_t>(pr::Mode::kOff));
  EXPECT_EQ(host.last(pr::Mode::kFeedback).time_ns, 1000U * 1000U * 1000U);  // node time [ns]
}

// A board that knows when its IMU sample was taken stamps the feedback with that time, not the period's.
TEST_F(FlightControllerNodeTest, FeedbackCarriesTheImuSampleTimeWhenTheBoardKnowsIt) {
  in.imu_time_known = true;
  for (int i = 0; i < 10; ++i) {
    in.imu_time_us = t_us - 1000;  // the sample of two periods ago (the next step advances t_us by 1 ms)
    step();
  }
  host.read(node);
  ASSERT_EQ(host.count(pr::Mode::kFeedback), 5U);
  EXPECT_EQ(host.last(pr::Mode::kFeedback).time_ns, (t_us - 2000U) * 1000U);
  in.imu_time_known = false;
  step();
  step();
  host.read(node);
  EXPECT_EQ(host.last(pr::Mode::kFeedback).time_ns, t_us * 1000U);
}

TEST_F(FlightControllerNodeTest, ArmingSequenceOffArmRotorThrustSpinsTheMotors) {
  send(mode_frame(pr::Mode::kOff));
  EXPECT_EQ(step().mode, Mode::kOff);
  send(mode_frame(pr::Mode::kArm));
  const control::LoopOutput armed = step();
  EXPECT_EQ(armed.mode, Mode::kArmed);
  EXPECT_DOUBLE_EQ(armed.motor[0], node.params().motor.idle);
  send(thrust_frame(kHoverThrust));
  const control::LoopOutput flying = step();
  EXPECT_EQ(flying.mode, Mode::kRotorThrust);
  for (double u : flying.motor) EXPECT_GT(u, node.params().motor.idle);
  step();
  host.read(node);
  EXPECT_EQ(host.last(pr::Mode::kFeedback).payload.feedback.control_mode,
            static_cast<std::uint8_t>(pr::Mode::kRotorThrust));
  EXPECT_EQ(node.counters().commands_in, 3U);
  EXPECT_EQ(node.counters().refusals, 0U);
}

TEST_F(FlightControllerNodeTest, ThrustWithoutArmingIsRefused) {
  send(thrust_frame(kHoverThrust));
  const control::LoopOutput out = step();
  EXPECT_EQ(out.mode, Mode::kOff);
  EXPECT_EQ(out.refusal, control::Refusal::kNotArmed);
  EXPECT_EQ(out.motor[0], 0.0);
  EXPECT_EQ(node.counters().refusals, 1U);
}

TEST_F(FlightControllerNodeTest, BurstOfOffArmThrustInOneChunkIsAppliedInOrderOnePerPeriod) {
  std::vector<std::uint8_t> burst;
  for (const auto& f : {mode_frame(pr::Mode::kOff), mode_frame(pr::Mode::kArm), thrust_frame(1.0F),
                        thrust_frame(kHoverThrust)})
    burst.insert(burst.end(), f.begin(), f.end());
  send(burst);
  EXPECT_EQ(step().mode, Mode::kOff);
  EXPECT_EQ(step().mode, Mode::kArmed);
  EXPECT_EQ(step().mode, Mode::kRotorThrust);
  EXPECT_EQ(node.counters().commands_replaced, 1U);  // the 1 N set-point was superseded before it was used
}

TEST_F(FlightControllerNodeTest, CommandTimeoutEntersFailsafeAndStopsTheMotors) {
  arm_and_hover();
  control::LoopOutput out;
  int periods = 0;
  do {
    out = step();
    ++periods;
  } while (out.mode == Mode::kRotorThrust && periods < 1000);
  EXPECT_EQ(out.mode, Mode::kFailsafe);
  EXPECT_NEAR(periods, 200, 2);  // 0.2 s watchdog at 1 kHz
  for (double u : out.motor) EXPECT_EQ(u, 0.0);
  EXPECT_EQ(node.counters().timeouts, 1U);
  // Latched: a thrust command does not resume the flight; only OFF leaves it.
  send(thrust_frame(kHoverThrust));
  EXPECT_EQ(step().mode, Mode::kFailsafe);
  send(mode_frame(pr::Mode::kOff));
  EXPECT_EQ(step().mode, Mode::kOff);
  step();
  host.read(node);
  EXPECT_EQ(host.count(pr::Mode::kFeedback) > 0, true);
}

TEST_F(FlightControllerNodeTest, RegularCommandsKeepTheWatchdogQuiet) {
  arm_and_hover();
  for (int i = 0; i < 2000; ++i) {
    if (i % 10 == 0) send(thrust_frame(kHoverThrust));  // 100 Hz
    ASSERT_EQ(step().mode, Mode::kRotorThrust) << i;
  }
  EXPECT_EQ(node.counters().timeouts, 0U);
}

TEST_F(FlightControllerNodeTest, EmergencyStopsTheMotorsInTheSamePeriodAndLatches) {
  arm_and_hover();
  send(mode_frame(pr::Mode::kEmergency));
  const control::LoopOutput out = step();
  EXPECT_EQ(out.mode, Mode::kEmergency);
  for (double u : out.motor) EXPECT_EQ(u, 0.0);
  send(mode_frame(pr::Mode::kArm));
  EXPECT_EQ(step().mode, Mode::kEmergency);
  host.read(node);
  EXPECT_EQ(host.last(pr::Mode::kFeedback).payload.feedback.control_mode,
            static_cast<std::uint8_t>(pr::Mode::kEmergency));
}

TEST_F(FlightControllerNodeTest, GarbageBetweenFramesIsDroppedAndCountedWhileEveryFrameGetsThrough) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> stream;
  auto garbage = [&] {
    for (int k = 0; k < 37; ++k) stream.push_back(static_cast<std::uint8_t>(byte(rng)));
  };
  garbage();
  for (const auto& f : {mode_frame(pr::Mode::kOff), mode_frame(pr::Mode::kArm), thrust_frame(kHoverThrust)}) {
    garbage();
    stream.insert(stream.end(), f.begin(), f.end());
  }
  // Feed in odd-sized chunks, stepping after each, as a UART interrupt would deliver them.
  control::LoopOutput out;
  for (std::size_t at = 0; at < stream.size(); at += 7) {
    const std::size_t n = std::min<std::size_t>(7, stream.size() - at);
    node.receive(std::span<const std::uint8_t>(stream.data() + at, n), t_us);
    out = step();
  }
  out = step();
  EXPECT_EQ(out.mode, Mode::kRotorThrust);
  EXPECT_EQ(node.counters().frames_in, 3U);
  EXPECT_GT(node.decoder_counters().bytes_dropped, 0U);
}

TEST_F(FlightControllerNodeTest, TimeSyncRequestIsEchoedWithTheNodeClock) {
  step();
  step();  // t = 2 ms
  send(frame_of(pr::make_timesync_message(0, pr::make_timesync_request(123456789))));
  host.read(node);
  ASSERT_EQ(host.count(pr::Mode::kTimeSync), 1U);
  const pr::TimeSyncPayload& echo = host.last(pr::Mode::kTimeSync).payload.timesync;
  EXPECT_EQ(echo.ts1_ns, 123456789);
  EXPECT_EQ(echo.tc1_ns, 2'000'000);
  EXPECT_EQ(node.counters().timesync_echoes, 1U);
}

TEST_F(FlightControllerNodeTest, SetParamAppliesOnlyWhileOffAndRefusesInvalidValues) {
  send(frame_of(pr::make_set_param_message(0, 0, {1, 30.0F})));
  EXPECT_EQ(node.last_set_param(), SetParamStatus::kOk);
  EXPECT_EQ(node.params().pid.kp.x, 30.0);
  send(frame_of(pr::make_set_param_message(0, 0, {15, -1.0F})));  // negative timeout
  EXPECT_EQ(node.last_set_param(), SetParamStatus::kInvalid);
  EXPECT_EQ(node.params().modes.command_timeout_s, 0.2);
  arm_and_hover();
  send(frame_of(pr::make_set_param_message(0, 0, {1, 20.0F})));
  EXPECT_EQ(node.last_set_param(), SetParamStatus::kNotOff);
  EXPECT_EQ(node.params().pid.kp.x, 30.0);
  EXPECT_EQ(node.mode(), Mode::kRotorThrust);
  EXPECT_EQ(node.counters().set_param_ok, 1U);
  EXPECT_EQ(node.counters().set_param_refused, 2U);
}

TEST_F(FlightControllerNodeTest, FullTxBufferIsCountedAndNeverBlocks) {
  for (int i = 0; i < 100; ++i) step();  // nobody drains: 50 feedback frames of 96 bytes into 1024
  EXPECT_LE(node.tx_size(), kTxCapacity);
  EXPECT_EQ(node.counters().feedback_out, kTxCapacity / 96U);
  EXPECT_EQ(node.counters().tx_full, 50U - kTxCapacity / 96U);
  host.read(node);
  EXPECT_EQ(host.count(pr::Mode::kFeedback), kTxCapacity / 96U);  // whole frames only
  EXPECT_EQ(host.decoder.counters().frames_rejected(), 0U);
}

TEST_F(FlightControllerNodeTest, ReceiveStepAndTransmitAllocateNothing) {
  const auto off = mode_frame(pr::Mode::kOff);
  const auto arm = mode_frame(pr::Mode::kArm);
  const auto thrust = thrust_frame(kHoverThrust);
  const auto sync = frame_of(pr::make_timesync_message(0, pr::make_timesync_request(5)));
  std::array<std::uint8_t, 2048> sink{};
  control::test::AllocationScope scope;
  node.receive(off, t_us);
  step();
  node.receive(arm, t_us);
  step();
  for (int i = 0; i < 500; ++i) {
    node.receive(thrust, t_us);
    node.receive(sync, t_us);
    step();
    (void)node.tx_drain(sink);
  }
  for (int i = 0; i < 300; ++i) step();  // timeout -> failsafe
  EXPECT_EQ(scope.count(), 0U);
  EXPECT_EQ(node.mode(), Mode::kFailsafe);
}

}  // namespace
}  // namespace agi::firmware::node
