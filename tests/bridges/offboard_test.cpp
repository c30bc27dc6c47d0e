// The wireless offboard packet, the radio link model, the vehicle side's link-loss detection and the offboard
// bridge, in simulation.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "firmware/protocol/crc.hpp"
#include "modules/bridges/bridge_registry.hpp"
#include "modules/bridges/offboard_bridge.hpp"
#include "modules/bridges/offboard_packet.hpp"
#include "modules/bridges/offboard_serial_bridge.hpp"
#include "modules/bridges/offboard_vehicle.hpp"
#include "modules/bridges/radio_link_model.hpp"
#include "modules/core/params.hpp"
#include "modules/sim/simulator.hpp"
#include "tests/support/allocation_counter.hpp"

namespace agi {
namespace {

QuadrotorModel kingfisher() {
  const char* dir = std::getenv("AGI_SOURCE_DIR");
  return QuadrotorModel::fromFile(std::string(dir != nullptr ? dir : AGI_SOURCE_DIR_DEFAULT) +
                                  "/hardware/quads/kingfisher.yaml");
}

using Bytes = std::array<std::uint8_t, offboard::kPacketSize>;

Bytes encoded(const offboard::Packet& p) {
  Bytes b{};
  EXPECT_EQ(offboard::encode(p, b), Status::kOk);
  return b;
}

// ------------------------------------------------------------------------------------------------------- packet

TEST(OffboardPacket, RoundTripsAndLaysOutLittleEndianFields) {
  offboard::Packet p;
  p.t = 12.345;
  p.arm = true;
  p.single_rotor = false;
  p.values = {9.81, -1.5, 2.25, 0.125};
  const Bytes b = encoded(p);
  // t: the double's bit pattern, least significant byte first.
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(12.345);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(b[i], static_cast<std::uint8_t>(bits >> (8 * i))) << i;
  EXPECT_EQ(b[8], 0x01);  // arm
  const std::uint64_t v3 = std::bit_cast<std::uint64_t>(0.125);
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(b[33 + i], static_cast<std::uint8_t>(v3 >> (8 * i))) << i;
  const std::uint16_t crc = firmware::protocol::crc16_arc(std::span<const std::uint8_t>(b.data(), 41));
  EXPECT_EQ(b[41], crc & 0xFF);
  EXPECT_EQ(b[42], crc >> 8);
  offboard::Packet back;
  ASSERT_EQ(offboard::decode(b, &back), offboard::DecodeStatus::kOk);
  EXPECT_EQ(back.t, p.t);
  EXPECT_EQ(back.arm, true);
  EXPECT_EQ(back.single_rotor, false);
  EXPECT_EQ(back.values, p.values);
  p.arm = false;
  p.single_rotor = true;
  EXPECT_EQ(encoded(p)[8], 0x02);
}

TEST(OffboardPacket, AFlippedByteOrBitIsABadCrcAndAShortPacketIsShort) {
  offboard::Packet p;
  p.t = 3.0;
  p.arm = true;
  p.values = {10.0, 0.1, 0.2, 0.3};
  const Bytes good = encoded(p);
  for (std::size_t i = 0; i < offboard::kPacketSize; ++i) {
    Bytes b = good;
    b[i] ^= 0xFF;
    offboard::Packet out;
    out.t = -1.0;
    EXPECT_EQ(offboard::decode(b, &out), offboard::DecodeStatus::kBadCrc) << "byte " << i;
    EXPECT_EQ(out.t, -1.0);  // untouched
    for (int bit = 0; bit < 8; ++bit) {
      Bytes c = good;
      c[i] ^= static_cast<std::uint8_t>(1U << bit);
      EXPECT_EQ(offboard::decode(c, nullptr), offboard::DecodeStatus::kBadCrc) << "byte " << i << " bit " << bit;
    }
  }
  EXPECT_EQ(offboard::decode(std::span<const std::uint8_t>(good.data(), 42), nullptr), offboard::DecodeStatus::kShort);
  EXPECT_EQ(offboard::encode(p, std::span<std::uint8_t>(Bytes{}.data(), 42)), Status::kInvalidInput);
  EXPECT_STREQ(offboard::toString(offboard::DecodeStatus::kBadCrc), "bad_crc");
}

TEST(OffboardPacket, CommandsTravelAsMassNormalisedThrustOrRotorThrusts) {
  const double mass = 0.75;
  offboard::Packet p;
  ASSERT_EQ(offboard::packetFromCommand(Command::collectiveThrustBodyRates(1.0, 7.5, Vector3(1, 2, 3)), true, mass, &p),
            Status::kOk);
  EXPECT_DOUBLE_EQ(p.values[0], 10.0);  // [m/s^2]
  EXPECT_FALSE(p.single_rotor);
  Command c;
  ASSERT_EQ(offboard::commandFromPacket(p, mass, &c), Status::kOk);
  EXPECT_EQ(c.mode, CommandMode::kCollectiveThrustBodyRates);
  EXPECT_DOUBLE_EQ(c.collective_thrust, 7.5);
  EXPECT_EQ(c.body_rates, Vector3(1, 2, 3));
  ASSERT_EQ(offboard::packetFromCommand(Command::rotorThrusts(2.0, Vector4(1, 2, 3, 4)), true, mass, &p), Status::kOk);
  EXPECT_TRUE(p.single_rotor);
  ASSERT_EQ(offboard::commandFromPacket(p, mass, &c), Status::kOk);
  EXPECT_EQ(c.thrusts, Vector4(1, 2, 3, 4));
  EXPECT_EQ(offboard::packetFromCommand(Command{}, true, mass, &p), Status::kInvalidInput);
  p.values[2] = NAN;
  EXPECT_EQ(offboard::commandFromPacket(p, mass, &c), Status::kInvalidInput);
}

// --------------------------------------------------------------------------------------------------- link model

RadioLinkParams noJitterNoLoss() {
  RadioLinkParams p;
  p.jitter = JitterDistribution::kNone;
  p.constant_delay_s = 0.0;
  p.p_good_to_bad = 0.0;
  return p;
}

TEST(OffboardLink, SerialisesAt115200BaudOnePacketAfterAnother) {
  RadioLinkModel link(noJitterNoLoss());
  const Bytes b = encoded(offboard::Packet{});
  const double s = 43.0 * 10.0 / 115200.0;  // 3.733 ms
  for (int i = 0; i < 3; ++i) ASSERT_EQ(link.send(0.0, b), Status::kOk);
  std::vector<double> arrivals;
  auto keep = [&](double t, std::span<const std::uint8_t> bytes) {
    EXPECT_EQ(bytes.size(), 43U);
    arrivals.push_back(t);
  };
  EXPECT_EQ(link.deliver(s - 1e-9, keep), 0);
  EXPECT_EQ(link.deliver(1.0, keep), 3);
  ASSERT_EQ(arrivals.size(), 3U);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(arrivals[static_cast<std::size_t>(i)], (i + 1) * s, 1e-12);
}

TEST(OffboardLink, AFullTransmitterRefusesAndCounts) {
  RadioLinkParams p = noJitterNoLoss();
  p.capacity = 4;
  RadioLinkModel link(p);
  const Bytes b = encoded(offboard::Packet{});
  for (int i = 0; i < 4; ++i) EXPECT_EQ(link.send(0.0, b), Status::kOk);
  EXPECT_EQ(link.send(0.0, b), Status::kNotReady);
  EXPECT_EQ(link.stats().overflowed, 1);
  link.deliver(1.0, [](double, std::span<const std::uint8_t>) {});
  EXPECT_EQ(link.send(1.0, b), Status::kOk);
}

struct LinkRun {
  RadioLinkStats stats;
  std::vector<int> bursts;  // lengths of runs of missing packets, from the sequence numbers that arrived
  bool in_order{true};
};

/// n packets at 100 Hz through the link; each carries its index in t.
LinkRun runLink(const RadioLinkParams& params, int n) {
  RadioLinkModel link(params);
  LinkRun run;
  int expected = 0;
  double last_arrival = -1.0;
  auto on = [&](double t, std::span<const std::uint8_t> bytes) {
    offboard::Packet p;
    ASSERT_EQ(offboard::decode(bytes, &p), offboard::DecodeStatus::kOk);
    const int index = static_cast<int>(std::lround(p.t * 100.0));
    if (index < expected) run.in_order = false;
    if (index > expected) run.bursts.push_back(index - expected);
    expected = index + 1;
    run.in_order = run.in_order && t >= last_arrival;
    last_arrival = t;
  };
  for (int i = 0; i < n; ++i) {
    offboard::Packet p;
    p.t = 0.01 * i;
    EXPECT_EQ(link.send(p.t, encoded(p)), Status::kOk);
    link.deliver(p.t, on);
  }
  link.deliver(1e9, on);
  run.stats = link.stats();
  return run;
}

TEST(OffboardLink, MeanDelayLossRateAndBurstLengthsMatchTheModel) {
  RadioLinkParams p;  // defaults: 2 ms + gamma jitter (mean 1 ms, std 0.5 ms); GE 0.01 / 0.3, loss 0 / 1
  p.seed = 7;
  const int n = 100000;
  const LinkRun run = runLink(p, n);
  const double expected_delay = 43.0 * 10.0 / 115200.0 + 0.002 + 0.001;  // 6.733 ms
  std::printf("[measured] %d packets: mean delay %.4f ms (model %.4f), max %.3f ms; loss %.4f (model %.4f); "
              "%lld bursts, mean length %.3f (model %.3f)\n",
              n, 1e3 * run.stats.meanDelay(), 1e3 * expected_delay, 1e3 * run.stats.delay_max_s,
              static_cast<double>(run.stats.lost) / n, p.stationaryLossRate(), run.stats.bursts,
              static_cast<double>(run.stats.lost) / static_cast<double>(run.stats.bursts), 1.0 / p.p_bad_to_good);
  EXPECT_TRUE(run.in_order);
  EXPECT_EQ(run.stats.delivered + run.stats.lost, n);
  // Mean of 1e5 gamma draws with std 0.5 ms: standard error 1.6 us.
  EXPECT_NEAR(run.stats.meanDelay(), expected_delay, 10e-6);
  EXPECT_GT(run.stats.delay_max_s, expected_delay + 0.001);  // the jitter has a tail
  // Stationary loss rate 0.01 / 0.31 = 3.23 %; about 970 bursts of mean 3.3: standard error about 0.1 %.
  EXPECT_NEAR(static_cast<double>(run.stats.lost) / n, p.stationaryLossRate(), 0.004);
  // Bursts are geometric with mean 1 / p_bad_to_good = 3.33 (standard error about 0.09), seen from the receiver.
  double sum = 0.0;
  for (int b : run.bursts) sum += b;
  const double mean_burst = sum / static_cast<double>(run.bursts.size());
  EXPECT_NEAR(mean_burst, 1.0 / p.p_bad_to_good, 0.4);
  EXPECT_EQ(static_cast<long long>(run.bursts.size()), run.stats.bursts);
  // Geometric: P(length 1) = p_bad_to_good.
  const double ones = static_cast<double>(std::count(run.bursts.begin(), run.bursts.end(), 1));
  EXPECT_NEAR(ones / static_cast<double>(run.bursts.size()), p.p_bad_to_good, 0.05);
}

TEST(OffboardLink, LogNormalJitterHasTheConfiguredMeanAndTheSameSeedRepeats) {
  RadioLinkParams p;
  p.jitter = JitterDistribution::kLogNormal;
  p.jitter_mean_s = 0.003;
  p.jitter_std_s = 0.002;
  p.p_good_to_bad = 0.0;
  const LinkRun a = runLink(p, 50000);
  const LinkRun b = runLink(p, 50000);
  const double expected = 43.0 * 10.0 / 115200.0 + 0.002 + 0.003;
  // Standard error of the mean 2 ms / sqrt(5e4) = 9 us; in-order delivery adds a little when jitter exceeds the
  // 10 ms spacing (rare here).
  EXPECT_NEAR(a.stats.meanDelay(), expected, 40e-6);
  EXPECT_EQ(a.stats.lost, 0);
  EXPECT_EQ(a.stats.delay_sum_s, b.stats.delay_sum_s);  // seeded: bit for bit
}

TEST(OffboardLink, SendAndDeliverAllocateNothing) {
  RadioLinkModel link(RadioLinkParams{});
  const Bytes b = encoded(offboard::Packet{});
  int n = 0;
  test::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) {
    link.send(0.01 * i, b);
    n += link.deliver(0.01 * i, [](double, std::span<const std::uint8_t>) {});
  }
  EXPECT_EQ(scope.count(), 0U);
  EXPECT_GT(n, 900);
}

TEST(OffboardLink, ParametersAreValidatedNamingFileAndKey) {
  const RadioLinkParams p = RadioLinkParams::fromParams(ParamNode::fromString(
      "baud: 57600\njitter: {distribution: lognormal, mean_s: 0.002, std_s: 0.001}\n"
      "loss: {p_good_to_bad: 0.05, p_bad_to_good: 0.5}\nseed: 3\n",
      "link.yaml"));
  EXPECT_EQ(p.baud, 57600.0);
  EXPECT_EQ(p.jitter, JitterDistribution::kLogNormal);
  EXPECT_EQ(p.seed, 3U);
  const std::vector<std::pair<std::string, std::string>> bad{
      {"jitter: {distribution: gamma, std_s: -0.001}\n", "std_s"},
      {"jitter: {distribution: weibull}\n", "distribution"},
      {"loss: {p_bad_to_good: 0}\n", "p_bad_to_good"},
      {"loss: {loss_bad: 1.5}\n", "loss_bad"},
      {"baud: 0\n", "baud"},
      {"capacity: 0\n", "capacity"},
      {"jitter: {mean_s: 0.001, shape: 2}\n", "shape"},
  };
  for (const auto& [yaml, key] : bad) {
    try {
      RadioLinkParams::fromParams(ParamNode::fromString(yaml, "link.yaml"));
      ADD_FAILURE() << "accepted " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("link.yaml"), std::string::npos) << e.what();
    }
  }
}

// ------------------------------------------------------------------------------------ vehicle side and bridge

TEST(OffboardVehicle, DetectsLinkLossAfterTheTimeoutAndLatchesUntilDisarmed) {
  OffboardVehicle v(0.75, OffboardVehicleParams{0.1});
  Command c;
  EXPECT_EQ(v.update(0.0, &c), Status::kOk);
  EXPECT_EQ(v.state(), OffboardVehicleState::kWaiting);
  EXPECT_TRUE((c.thrusts.array() == 0.0).all());
  offboard::Packet p;
  p.arm = true;
  p.values = {9.81, 0, 0, 0};
  for (int i = 0; i <= 10; ++i) {
    p.t = 0.01 * i;
    ASSERT_EQ(v.receive(p.t + 0.005, encoded(p)), offboard::DecodeStatus::kOk);
    ASSERT_EQ(v.update(p.t + 0.005, &c), Status::kOk);
  }
  EXPECT_EQ(v.state(), OffboardVehicleState::kActive);
  EXPECT_EQ(c.mode, CommandMode::kCollectiveThrustBodyRates);
  EXPECT_NEAR(c.collective_thrust, 0.75 * 9.81, 1e-12);
  // Last packet arrived at 0.105 s: still active at 0.205 s, failsafe after.
  EXPECT_EQ(v.update(0.205, &c), Status::kOk);
  EXPECT_EQ(v.update(0.2051, &c), Status::kFailed);
  EXPECT_EQ(v.state(), OffboardVehicleState::kFailsafe);
  EXPECT_EQ(c.mode, CommandMode::kRotorThrusts);
  EXPECT_TRUE((c.thrusts.array() == 0.0).all());
  EXPECT_EQ(v.stats().failsafes, 1);
  // The link comes back armed: stays off. A disarmed packet clears it; then armed flies again.
  p.t = 0.5;
  v.receive(0.5, encoded(p));
  EXPECT_EQ(v.update(0.5, &c), Status::kFailed);
  p.t = 0.51;
  p.arm = false;
  v.receive(0.51, encoded(p));
  EXPECT_EQ(v.update(0.51, &c), Status::kOk);
  EXPECT_TRUE((c.thrusts.array() == 0.0).all());
  p.t = 0.52;
  p.arm = true;
  v.receive(0.52, encoded(p));
  EXPECT_EQ(v.update(0.52, &c), Status::kOk);
  EXPECT_EQ(c.mode, CommandMode::kCollectiveThrustBodyRates);
  // A corrupted packet does not count as a sign of life.
  Bytes bad = encoded(p);
  bad[10] ^= 0x40;
  EXPECT_EQ(v.receive(0.6, bad), offboard::DecodeStatus::kBadCrc);
  EXPECT_EQ(v.update(0.63, &c), Status::kFailed);
  EXPECT_EQ(v.stats().bad_crc, 1);
}

class OffboardFlight : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = kingfisher();
    SimulatorParams sp;
    sp.ground = false;
    sim_ = std::make_unique<Simulator>(model_, sp);
    sim_->reset(QuadState::hoverAt(Vector3(0, 0, 10)), RotorStart::kHover);
  }
  /// Sends hover commands every 10 ms for `seconds`, stepping the simulator between them.
  void fly(OffboardBridge& bridge, double seconds, bool send = true) {
    const double end = sim_->time() + seconds;
    while (sim_->time() < end - 1e-9) {
      const double t = sim_->time();
      if (std::lround(t * 1000.0) % 10 == 0) {
        if (send) {
          bridge.send(Command::collectiveThrustBodyRates(t, model_.mass * kGravity, Vector3::Zero()));
        } else {
          bridge.advance(t);
        }
        if (bridge.vehicle().state() == OffboardVehicleState::kFailsafe && t_failsafe_ < 0.0) t_failsafe_ = t;
      }
      ASSERT_NE(sim_->step(), Status::kFailed);
    }
  }
  QuadrotorModel model_;
  std::unique_ptr<Simulator> sim_;
  double t_failsafe_{-1.0};
};

TEST_F(OffboardFlight, AGoodLinkHoldsHoverWithoutFailsafe) {
  RadioLinkParams link;
  link.p_good_to_bad = 0.001;
  link.p_bad_to_good = 0.5;  // bursts of 2 packets (20 ms) on average: far from the 0.1 s timeout
  OffboardBridge bridge(*sim_, model_.mass, link);
  fly(bridge, 10.0);
  EXPECT_EQ(bridge.vehicle().stats().failsafes, 0);
  EXPECT_EQ(bridge.vehicle().state(), OffboardVehicleState::kActive);
  EXPECT_EQ(sim_->command().mode, CommandMode::kCollectiveThrustBodyRates);
  EXPECT_NEAR(sim_->state().p.z(), 10.0, 0.5);  // open-loop hover thrust, no position loop
  std::printf("[measured] 10 s over a good link: %lld sent, %lld lost, mean delay %.2f ms\n", bridge.link().stats().sent,
              bridge.link().stats().lost, 1e3 * bridge.link().stats().meanDelay());
}

TEST_F(OffboardFlight, LinkLossStopsTheMotorsWithinTheTimeout) {
  RadioLinkParams link;
  link.p_good_to_bad = 0.0;
  OffboardBridge bridge(*sim_, model_.mass, link, OffboardVehicleParams{0.1});
  fly(bridge, 1.0);
  ASSERT_EQ(bridge.vehicle().state(), OffboardVehicleState::kActive);
  // The ground goes silent (the radio dies): the last packet sent at t_silent - 10 ms arrives about 7 ms later.
  const double t_silent = sim_->time();
  fly(bridge, 0.5, false);
  ASSERT_GT(t_failsafe_, 0.0) << "no failsafe 0.5 s after the link died";
  const double after = t_failsafe_ - t_silent;
  std::printf("[measured] link silent -> failsafe after %.0f ms (timeout 100 ms)\n", 1e3 * after);
  EXPECT_GT(after, 0.09);
  EXPECT_LT(after, 0.1 + 0.02);  // timeout + the last packet's delay + one 10 ms tick
  EXPECT_EQ(sim_->command().mode, CommandMode::kRotorThrusts);
  EXPECT_TRUE((sim_->command().thrusts.array() == 0.0).all());
  EXPECT_LT(sim_->rotorSpeeds().maxCoeff(), 0.5 * model_.rotor_speed_max);  // spinning down
}

TEST_F(OffboardFlight, LongLossBurstsTripTheFailsafe) {
  RadioLinkParams link;
  link.p_good_to_bad = 0.01;
  link.p_bad_to_good = 0.05;  // bursts of 20 packets (0.2 s) on average
  link.seed = 11;
  OffboardBridge bridge(*sim_, model_.mass, link, OffboardVehicleParams{0.1});
  fly(bridge, 20.0);
  EXPECT_GE(bridge.vehicle().stats().failsafes, 1);
  EXPECT_EQ(bridge.vehicle().state(), OffboardVehicleState::kFailsafe);  // latched: the ground never disarmed
}

TEST(OffboardBridgeRegistry, BuildsFromYamlAndNeedsASimulator) {
  const QuadrotorModel m = kingfisher();
  Simulator sim(m, SimulatorParams{});
  BridgeTargets targets;
  targets.simulator = &sim;
  const auto bridge = makeBridge(
      ParamNode::fromString("type: offboard\nlink_loss_timeout_s: 0.2\nlink: {baud: 115200, loss: {p_good_to_bad: 0}}\n",
                            "b.yaml"),
      targets);
  EXPECT_STREQ(bridge->name(), "offboard");
  EXPECT_THROW(makeBridge(ParamNode::fromString("type: offboard\n", "b.yaml"), BridgeTargets{}), ConfigError);
  EXPECT_THROW(makeBridge(ParamNode::fromString("type: offboard\nlink_loss_timeout_s: 0\n", "b.yaml"), targets),
               ConfigError);
  EXPECT_THROW(makeBridge(ParamNode::fromString("type: offboard\nlink: {baud: 115200, parity: even}\n", "b.yaml"),
                          targets),
               ConfigError);
}

// Over a real line (a flight with a vehicle process): packets into a ByteSink, one per period, armed unless off.
TEST(OffboardSerialBridge, WritesOnePacketPerPeriodArmedUnlessOffAndCountsRefusals) {
  struct Sink final : ByteSink {
    bool write(std::span<const std::uint8_t> frame, std::uint64_t /*command_id*/) noexcept override {
      if (refuse) return false;
      packets.emplace_back(frame.begin(), frame.end());
      return true;
    }
    std::vector<std::vector<std::uint8_t>> packets;
    bool refuse{false};
  } sink;
  const QuadrotorModel m = kingfisher();
  OffboardSerialBridge bridge(sink, m.mass, 0.01);
  for (int k = 0; k < 10; ++k) {  // 500 Hz ticks for 20 ms: two packets at 100 Hz
    ASSERT_EQ(bridge.send(Command::collectiveThrustBodyRates(0.002 * k, 9.0, Vector3(0.1, 0.0, 0.0))), Status::kOk);
  }
  ASSERT_EQ(sink.packets.size(), 2U);
  EXPECT_EQ(bridge.held(), 8U);
  offboard::Packet p;
  ASSERT_EQ(offboard::decode(sink.packets[1], &p), offboard::DecodeStatus::kOk);
  EXPECT_TRUE(p.arm);
  EXPECT_NEAR(p.values[0], 9.0 / m.mass, 1e-12);
  EXPECT_DOUBLE_EQ(p.t, 0.010);
  ASSERT_EQ(bridge.sendFailsafe(0.020), Status::kOk);
  ASSERT_EQ(offboard::decode(sink.packets.back(), &p), offboard::DecodeStatus::kOk);
  EXPECT_FALSE(p.arm);
  sink.refuse = true;
  EXPECT_EQ(bridge.send(Command::collectiveThrustBodyRates(0.030, 9.0, Vector3::Zero())), Status::kNotReady);
  EXPECT_EQ(bridge.refused(), 1U);
  EXPECT_THROW(OffboardSerialBridge(sink, 0.0), ConfigError);
  EXPECT_THROW(OffboardSerialBridge(sink, m.mass, 0.5), ConfigError);
}

TEST(OffboardBridgeRegistry, WithASerialLineItWritesPacketsAndRefusesRadioKeys) {
  struct Sink final : ByteSink {
    bool write(std::span<const std::uint8_t>, std::uint64_t) noexcept override { return true; }
  } sink;
  const QuadrotorModel m = kingfisher();
  BridgeTargets targets;
  targets.byte_sink = &sink;
  targets.quadrotor = &m;
  EXPECT_STREQ(makeBridge(ParamNode::fromString("type: offboard\nperiod: 0.01\n", "b.yaml"), targets)->name(),
               "offboard");
  EXPECT_THROW(makeBridge(ParamNode::fromString("type: offboard\nlink: {baud: 115200}\n", "b.yaml"), targets),
               ConfigError);
  EXPECT_THROW(makeBridge(ParamNode::fromString("type: offboard\nperiod: 0.001\n", "b.yaml"), targets), ConfigError);
}

}  // namespace
}  // namespace agi
