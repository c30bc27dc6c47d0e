#include "modules/bridges/bridge_registry.hpp"

#include "modules/bridges/serial_bridge.hpp"
#include "modules/bridges/offboard_bridge.hpp"
#include "modules/bridges/offboard_serial_bridge.hpp"
#include "modules/bridges/sbus_bridge.hpp"
#include "modules/bridges/sim_bridge.hpp"
#include "modules/core/registry.hpp"
#include "modules/sim/simulator.hpp"

namespace agi {
namespace {

using Entry = RegistryEntry<Bridge, const BridgeTargets&>;

std::unique_ptr<Bridge> makeSim(const ParamNode& node, const BridgeTargets& targets) {
  if (targets.simulator == nullptr) node.fail("type", "a bridge to real hardware: this configuration has no simulator");
  return std::make_unique<SimBridge>(*targets.simulator);
}

std::unique_ptr<Bridge> makeSerial(const ParamNode& node, const BridgeTargets& targets) {
  if (targets.serial == nullptr) {
    node.fail("type", "a bridge this flight can reach: `serial` needs the flight's `vehicle:` section (a serial link)");
  }
  return std::make_unique<SerialBridge>(SerialBridgeParams::fromParams(node), *targets.serial, targets.serial_status);
}

/// The vehicle's model for a bridge's thrust map: the one given, else the simulator's.
const QuadrotorModel& modelOf(const ParamNode& node, const BridgeTargets& targets) {
  if (targets.quadrotor != nullptr) return *targets.quadrotor;
  if (targets.simulator != nullptr) return targets.simulator->model();
  node.fail("type", "a bridge with a quadrotor model (its thrust map): this configuration has none");
}

std::unique_ptr<Bridge> makeSbus(const ParamNode& node, const BridgeTargets& targets) {
  if (targets.byte_sink == nullptr) node.fail("type", "a bridge with a serial port: this configuration has none for sbus");
  sbus::ChannelMapParams p;
  p.rate_max_dps = node.get<Vector3>("rate_max_dps", p.rate_max_dps);
  for (int a = 0; a < 3; ++a) {
    node.require(std::isfinite(p.rate_max_dps(a)) && p.rate_max_dps(a) > 0.0, "rate_max_dps",
                 "three finite maximum body rates > 0 [deg/s]");
  }
  const double period = node.get<double>("frame_period", 0.007);
  node.require(std::isfinite(period) && period >= 0.003 && period <= 0.1, "frame_period",
               "a period in [0.003, 0.1] s (a 25-byte frame takes 3 ms at 100000 baud 8E2)");
  return std::make_unique<SbusBridge>(*targets.byte_sink, modelOf(node, targets), p, period);
}

std::unique_ptr<Bridge> makeOffboard(const ParamNode& node, const BridgeTargets& targets) {
  if (targets.byte_sink != nullptr) {
    // A real line (the flight's vehicle: section): the radio link and the vehicle side are beyond it.
    node.require(!node.has("link") && !node.has("link_loss_timeout_s"), node.has("link") ? "link" : "link_loss_timeout_s",
                 "no radio-link keys here: over a serial line the link is modelled by the vehicle process "
                 "(agi betaflight's input: {type: offboard, link: ...})");
    const double period = node.get<double>("period", 0.01);
    node.require(std::isfinite(period) && period >= 0.004 && period <= 0.1, "period",
                 "a period in [0.004, 0.1] s (a 43-byte packet takes 3.7 ms at 115200 baud)");
    return std::make_unique<OffboardSerialBridge>(*targets.byte_sink, modelOf(node, targets).mass, period);
  }
  if (targets.simulator == nullptr) {
    node.fail("type", "a simulated vehicle or a serial line (a vehicle: section) for the offboard bridge");
  }
  const RadioLinkParams link = node.has("link") ? RadioLinkParams::fromParams(node.child("link")) : RadioLinkParams{};
  OffboardVehicleParams vehicle;
  vehicle.link_loss_timeout_s = node.get<double>("link_loss_timeout_s", vehicle.link_loss_timeout_s);
  node.require(std::isfinite(vehicle.link_loss_timeout_s) && vehicle.link_loss_timeout_s > 0.0 &&
                   vehicle.link_loss_timeout_s < 10.0,
               "link_loss_timeout_s", "a time in (0, 10) s");
  return std::make_unique<OffboardBridge>(*targets.simulator, modelOf(node, targets).mass, link, vehicle);
}

const std::array<Entry, 4> kBridges{{
    {"sim", "the built-in simulator's low-level controller", &makeSim},
    {"serial", "the Agilicious serial protocol to a flight controller (the flight's vehicle: link)", &makeSerial},
    {"offboard", "commands over a modelled radio link (43-byte packets, delay, loss bursts) to the simulated vehicle",
     &makeOffboard},
    {"sbus", "SBUS frames (collective thrust, body rates, arm) to a flight controller such as Betaflight", &makeSbus},
}};

}  // namespace

std::unique_ptr<Bridge> makeBridge(const ParamNode& node, const BridgeTargets& targets) {
  return makeFromRegistry<Bridge, const BridgeTargets&>(kBridges, node, targets);
}

}  // namespace agi
