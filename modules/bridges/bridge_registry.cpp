#include "modules/bridges/bridge_registry.hpp"

#include "modules/bridges/sim_bridge.hpp"
#include "modules/core/registry.hpp"

namespace agi {
namespace {

using Entry = RegistryEntry<Bridge, const BridgeTargets&>;

std::unique_ptr<Bridge> makeSim(const ParamNode& node, const BridgeTargets& targets) {
  if (targets.simulator == nullptr) node.fail("type", "a bridge to real hardware: this configuration has no simulator");
  return std::make_unique<SimBridge>(*targets.simulator);
}

const std::array<Entry, 1> kBridges{{
    {"sim", "the built-in simulator's low-level controller", &makeSim},
}};

}  // namespace

std::unique_ptr<Bridge> makeBridge(const ParamNode& node, const BridgeTargets& targets) {
  return makeFromRegistry<Bridge, const BridgeTargets&>(kBridges, node, targets);
}

}  // namespace agi
