#include "modules/estimators/estimator_registry.hpp"

#include "modules/core/registry.hpp"
#include "modules/estimators/feedthrough_estimator.hpp"

namespace agi {
namespace {

using Entry = RegistryEntry<Estimator, const QuadrotorModel&>;

std::unique_ptr<Estimator> makeFeedthrough(const ParamNode& node, const QuadrotorModel& /*model: not needed*/) {
  return std::make_unique<FeedthroughEstimator>(FeedthroughParams::fromParams(node));
}

const std::array<Entry, 1> kEstimators{{
    {"feedthrough", "passes on the newest full state (simulator truth or external)", &makeFeedthrough},
}};

}  // namespace

std::unique_ptr<Estimator> makeEstimator(const ParamNode& node, const QuadrotorModel& model) {
  return makeFromRegistry<Estimator, const QuadrotorModel&>(kEstimators, node, model);
}

}  // namespace agi
