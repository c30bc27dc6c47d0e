#include "modules/controllers/controller_registry.hpp"

#include "modules/controllers/geometric_controller.hpp"

namespace agi {
namespace {

std::unique_ptr<Controller> makeGeometric(const ParamNode& node, const QuadrotorModel& model) {
  return std::make_unique<GeometricController>(GeometricControllerParams::fromParams(node), model);
}

}  // namespace

const std::array<ControllerRegistryEntry, 1>& controllerRegistry() {
  static const std::array<ControllerRegistryEntry, 1> registry{{
      {"geometric", "differential-flatness-based geometric controller (Sun et al. T-RO 2022), rotor thrusts or CTBR",
       &makeGeometric},
  }};
  return registry;
}

std::unique_ptr<Controller> makeController(const ParamNode& node, const QuadrotorModel& model) {
  return makeFromRegistry<Controller, const QuadrotorModel&>(controllerRegistry(), node, model);
}

}  // namespace agi
