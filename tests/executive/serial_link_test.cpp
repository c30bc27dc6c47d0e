// The serial link on a pty pair against a fake flight controller (fake_firmware.hpp): frames both ways, the
// arming sequence over the wire, feedback in host time through the time sync, garbage counted, and a tick that
// never blocks when the other side stops reading.
#include "executive/links/serial_link.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "hardware/serial_port.hpp"
#include "fake_firmware.hpp"

namespace agi {
namespace {

using namespace std::chrono_literals;

struct SerialLink : ::testing::Test {
  void SetUp() override {
    pty = hardware::openPtyPair();
    ASSERT_TRUE(pty.ok()) << pty.error;
    std::string error;
    links::SerialLinkParams p;
    p.port = pty.slave_path;
    link = std::make_unique<links::SerialLink>(p);
    ASSERT_TRUE(link->open(&error)) << error;
    ::close(pty.slave);  // the link holds the slave now
    pty.slave = -1;
    firmware = std::make_unique<test::FakeFirmware>(pty.master);
  }
  void TearDown() override {
    if (firmware) firmware->stop();
    if (link) link->close();
    if (pty.master >= 0) ::close(pty.master);
  }
  // Ticks at 500 Hz for `seconds`, sending `command` through the bridge and draining the feedback.
  void fly(SerialBridge& bridge, const Command& command, double seconds) {
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds)) {
      link->drain([&](const SerialFeedback& fb) {
        status.control_mode = fb.payload.control_mode;
        feedback.push_back(fb);
      });
      bridge.send(command);
      next += 2ms;
      std::this_thread::sleep_until(next);
    }
  }
  hardware::PtyPair pty;
  std::unique_ptr<links::SerialLink> link;
  std::unique_ptr<test::FakeFirmware> firmware;
  SerialVehicleStatus status;
  std::vector<SerialFeedback> feedback;
};

TEST_F(SerialLink, FramesCrossBothWaysAndTheFeedbackIsInHostTime) {
  firmware->start();
  SerialBridge bridge(SerialBridgeParams{}, *link, &status);
  fly(bridge, Command::off(0.0), 0.3);
  fly(bridge, Command::rotorThrusts(0.0, Vector4::Constant(0.05)), 0.5);
  std::this_thread::sleep_for(50ms);
  const links::SerialLinkCounters c = link->counters();
  EXPECT_EQ(c.tx_frames, bridge.counters().frames);
  EXPECT_EQ(firmware->frames_in.load(), bridge.counters().frames);
  EXPECT_EQ(c.tx_bytes, bridge.counters().bytes);
  EXPECT_EQ(c.tx_dropped, 0u);
  EXPECT_GT(firmware->by_mode[1].load(), 100u) << "OFF while the pilot is off";
  EXPECT_GE(firmware->by_mode[3].load(), 1u) << "ARM until the FC reports armed";
  EXPECT_GT(firmware->by_mode[6].load(), 100u) << "then ROTOR_THRUST";
  EXPECT_EQ(bridge.arming(), SerialArming::kArmed);
  EXPECT_GE(firmware->echoes_out.load(), 7u);
  EXPECT_GT(c.rx_frames, 300u);
  EXPECT_EQ(c.rx_corrupt, 0u);
  EXPECT_EQ(c.rx_dropped, 0u);
  // Feedback after the first echo is stamped in host time: within a few ms of when it was read.
  // (median: the shared VM stalls a thread for milliseconds now and then)
  std::vector<double> lag_ns;
  for (const SerialFeedback& fb : feedback) {
    if (fb.synced) lag_ns.push_back(static_cast<double>(fb.rx_ns - fb.host_ns));
  }
  ASSERT_GT(lag_ns.size(), 300u);
  std::sort(lag_ns.begin(), lag_ns.end());
  EXPECT_LT(std::abs(lag_ns[lag_ns.size() / 2]), 1e6) << "median read - measured";
}

TEST_F(SerialLink, GarbageOnTheLineIsCountedAndTheFramesAroundItSurvive) {
  firmware->garbage_bursts.store(5);
  firmware->start();
  SerialBridge bridge(SerialBridgeParams{}, *link, &status);
  fly(bridge, Command::off(0.0), 0.3);
  const links::SerialLinkCounters c = link->counters();
  EXPECT_EQ(c.rx_corrupt, 5u);
  EXPECT_EQ(c.rx_garbage_bytes, 5u * 37u);
  EXPECT_GE(c.rx_frames + 2, firmware->feedback_out.load() + firmware->echoes_out.load() - 2);
}

TEST_F(SerialLink, TheTickNeverBlocksWhenTheOtherSideStopsReading) {
  firmware->reading.store(false);
  firmware->start();
  SerialBridge bridge(SerialBridgeParams{}, *link, &status);
  // 20000 sends back to back: far more than the pty's buffer and the ring hold.
  std::vector<std::int64_t> ns;
  ns.reserve(20000);
  const auto begin = std::chrono::steady_clock::now();
  for (int i = 0; i < 20000; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    bridge.send(Command::off(0.0));
    ns.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count());
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  std::sort(ns.begin(), ns.end());
  const links::SerialLinkCounters c = link->counters();
  EXPECT_GT(c.tx_dropped, 0u);
  EXPECT_EQ(c.tx_dropped, bridge.counters().refused_by_sink);
  // A send that waited for the fd would take a frame's time on the wire at least; the VM's own stalls (ms, rare)
  // (and the load of parallel tests) show in the top percent only, so the bound is on the 99th percentile and the
  // total; a send that waited for the fd would never return here (the pty's buffer stays full).
  EXPECT_LT(ns[ns.size() * 99 / 100], 200'000) << "p99 of a send: " << ns[ns.size() * 99 / 100] << " ns";
  EXPECT_LT(total_s, 2.0);
}

TEST_F(SerialLink, ACutLinkCarriesNothingEitherWay) {
  firmware->start();
  SerialBridge bridge(SerialBridgeParams{}, *link, &status);
  fly(bridge, Command::off(0.0), 0.1);
  link->cut();
  std::this_thread::sleep_for(20ms);
  link->drain([](const SerialFeedback&) {});  // what was read before the cut
  feedback.clear();
  const std::uint64_t in_before = firmware->frames_in.load();
  fly(bridge, Command::off(0.0), 0.1);
  EXPECT_TRUE(feedback.empty());
  EXPECT_LE(firmware->frames_in.load(), in_before + 1);
}

TEST(SerialLinkOpen, AnUnknownPortIsAnErrorNamingThePath) {
  links::SerialLinkParams p;
  p.port = "/nonexistent/ttyAGI0";
  links::SerialLink link(p);
  std::string error;
  EXPECT_FALSE(link.open(&error));
  EXPECT_NE(error.find("/nonexistent/ttyAGI0"), std::string::npos) << error;
}

}  // namespace
}  // namespace agi
