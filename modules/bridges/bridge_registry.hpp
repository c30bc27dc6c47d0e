#pragma once
// Registry of bridges by `type:`. Hardware bridges (serial, SBUS, wireless) come with their own issues.
#include <memory>

#include "modules/bridges/bridge.hpp"
#include "modules/core/params.hpp"

namespace agi {

class Simulator;

/// What a bridge may be connected to; a bridge whose target is absent is a ConfigError.
struct BridgeTargets {
  Simulator* simulator{nullptr};
};

std::unique_ptr<Bridge> makeBridge(const ParamNode& node, const BridgeTargets& targets);

}  // namespace agi
