// The measurements of a vehicle elsewhere (executive/flight/vehicle_source.hpp): a fake flight controller on a
// pty (fake_firmware.hpp) and motion-capture datagrams from this test over UDP; stamps on the executive's clock,
// truth interpolated to the tick, and the link loss detected link_timeout after the feedback stops.
#include "executive/flight/vehicle_source.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <thread>
#include <vector>

#include "hardware/serial_port.hpp"
#include "fake_firmware.hpp"
#include "modules/core/math.hpp"

namespace agi {
namespace {

using namespace std::chrono_literals;

constexpr double kYawRate = 20.0;  // [rad/s]

struct RecordingSink final : MeasurementSink {
  double now{0.0};
  std::vector<double> imu_lag, pose_lag;  // tick time - stamp [s]
  QuadState last_truth;
  std::size_t truths{0};
  void truth(const QuadState& t, const Vector4&) override {
    last_truth = t;
    ++truths;
  }
  void imu(const ImuSample& s) override { imu_lag.push_back(now - s.t); }
  void pose(const Pose& s) override { pose_lag.push_back(now - s.t); }
  void rotorSpeeds(const RotorSpeedSample&) override {}
  void battery(const BatterySample&) override {}
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

TEST(SerialLinkLoss, FeedbackAndPosesAreStampedAndTheLossIsDetectedAfterTheTimeout) {
  hardware::PtyPair pty = hardware::openPtyPair();
  ASSERT_TRUE(pty.ok()) << pty.error;
  std::string error;
  links::SerialLinkParams lp;
  lp.port = pty.slave_path;
  links::SerialLink link(lp);
  ASSERT_TRUE(link.open(&error)) << error;
  ::close(pty.slave);
  links::MocapReceiver mocap;
  ASSERT_TRUE(mocap.open(0, &error)) << error;
  test::FakeFirmware firmware(pty.master);
  firmware.start();

  // Mocap at 200 Hz: measured 5 ms before it is sent, on the FC's clock; the truth (at the sending moment) moving
  // at 1 m/s along x and turning at kYawRate about z.
  std::atomic<bool> stop{false};
  std::thread sender([&] {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(mocap.port());
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    std::uint64_t seq = 0;
    while (!stop.load()) {
      bridges::MocapPacket p;
      p.sequence = seq++;
      const std::int64_t fc_now_ns = hostMonotonicNs() - test::FakeFirmware::kClockOffsetNs;
      p.t_vehicle = static_cast<double>(fc_now_ns - 5'000'000) * 1e-9;
      p.sent_ns = hostMonotonicNs();
      p.measured_p = {p.t_vehicle, 0.0, 1.0};
      p.truth_t = static_cast<double>(fc_now_ns) * 1e-9;
      p.truth_p = {p.truth_t, 0.0, 1.0};
      p.truth_v = {1.0, 0.0, 0.0};
      const Quaternion q = quatFromYaw(kYawRate * std::fmod(p.truth_t, 2.0 * std::numbers::pi / kYawRate));
      p.truth_q = {q.w(), q.x(), q.y(), q.z()};
      p.truth_w = {0.0, 0.0, kYawRate};
      p.flags = bridges::kMocapFlagMeasuredValid;
      std::array<std::uint8_t, bridges::kMocapPacketSize> buf{};
      if (bridges::encode_mocap_packet(p, buf)) {
        ::sendto(fd, buf.data(), buf.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
      }
      std::this_thread::sleep_for(5ms);
    }
    ::close(fd);
  });

  SerialVehicleStatus status;
  VehicleSourceParams sp;
  sp.link_timeout = 0.1;
  VehicleSource source(sp, link, &mocap, status);
  SerialBridge bridge(SerialBridgeParams{}, link, &status);  // sends the TIMESYNC requests
  RecordingSink sink;
  const auto start = std::chrono::steady_clock::now();
  double stopped_at = NAN;
  double detected_at = NAN;
  double truth_x = NAN;
  double expected_x = NAN;
  std::vector<double> yaw_error;  // [rad] truth at the tick against the true yaw at the tick
  auto next = start;
  for (int k = 0; k < 750; ++k) {  // 1.5 s at 500 Hz
    const double t = k * 0.002;
    sink.now = t;
    source.poll(t, sink);
    bridge.send(Command::off(t));
    const double fc_t = static_cast<double>(source.epochNs() + static_cast<std::int64_t>(t * 1e9) -
                                            test::FakeFirmware::kClockOffsetNs) * 1e-9;
    if (k == 400) {
      truth_x = sink.last_truth.p.x();
      expected_x = fc_t;
    }
    if (k >= 300 && k < 500) {
      const double expected_yaw = kYawRate * std::fmod(fc_t, 2.0 * std::numbers::pi / kYawRate);
      const double e = yawOf(sink.last_truth.q) - expected_yaw;
      yaw_error.push_back(std::abs(std::atan2(std::sin(e), std::cos(e))));
    }
    if (k == 500) {
      firmware.serving.store(false);
      stopped_at = t;
    }
    if (std::isnan(detected_at) && source.linkLoss().lost) detected_at = t;
    next += 2ms;
    std::this_thread::sleep_until(next);
  }
  stop.store(true);
  sender.join();
  firmware.stop();

  EXPECT_GT(sink.imu_lag.size(), 300u);
  EXPECT_LT(std::abs(median(sink.imu_lag)), 0.004) << "IMU stamps: when measured, on the executive's clock";
  ASSERT_GT(sink.pose_lag.size(), 100u);
  EXPECT_NEAR(median(sink.pose_lag), 0.005, 0.003) << "poses keep the 5 ms before they were sent";
  EXPECT_GT(sink.truths, 500u);
  // The truth at the tick is where the vehicle is at the tick (x = FC time in s).
  EXPECT_NEAR(truth_x, expected_x, 0.003);
  // Between datagrams (5 ms apart here) the attitude turns on with w: held, it would lag by half a period on
  // average, kYawRate * 2.5 ms = 0.05 rad.
  std::printf("yaw error at the tick: median %.4f rad\n", median(yaw_error));
  EXPECT_LT(median(yaw_error), 0.015) << "the truth's attitude is extrapolated with the body rates";
  EXPECT_TRUE(status.link_lost);
  ASSERT_FALSE(std::isnan(detected_at));
  const double delay = detected_at - stopped_at;
  EXPECT_GE(delay, 0.09);
  EXPECT_LE(delay, 0.2) << "the loss is seen one link_timeout after the last feedback";
  const VehicleLinkLoss loss = source.linkLoss();
  EXPECT_NEAR(loss.detected_t, detected_at, 1e-9);
  EXPECT_LE(loss.last_feedback_t, stopped_at + 0.01);
}

}  // namespace
}  // namespace agi
