#include "executive/pipeline.hpp"

#include "modules/bridges/bridge_registry.hpp"
#include "modules/controllers/controller_registry.hpp"
#include "modules/estimators/estimator_registry.hpp"
#include "modules/samplers/sampler_registry.hpp"

namespace agi {

Pipeline::Pipeline(std::unique_ptr<Estimator> estimator, std::unique_ptr<Sampler> sampler,
                   std::unique_ptr<Controller> controller, std::unique_ptr<Bridge> bridge)
    : estimator_(std::move(estimator)),
      sampler_(std::move(sampler)),
      controller_(std::move(controller)),
      bridge_(std::move(bridge)) {}

std::unique_ptr<Pipeline> Pipeline::fromParams(const ParamNode& node, const QuadrotorModel& model,
                                               Simulator* simulator) {
  auto estimator = makeEstimator(node.child("estimator"), model);
  auto sampler = makeSampler(node.child("sampler"));
  auto controller = makeController(node.child("controller"), model);
  auto bridge = makeBridge(node.child("bridge"), BridgeTargets{simulator});
  const HorizonSpec spec = controller->horizon();
  if (spec.points == 0 || spec.points > SetpointHorizon::kCapacity) {
    node.child("controller").fail("type", "a controller whose horizon has 1.." +
                                              std::to_string(SetpointHorizon::kCapacity) + " points");
  }
  node.finish();
  return std::make_unique<Pipeline>(std::move(estimator), std::move(sampler), std::move(controller),
                                    std::move(bridge));
}

void Pipeline::control(double t, const QuadState& estimate, ForwardPass* pass, bool outer_tick) {
  pass->estimate = estimate;
  if (!outer_tick && has_last_outer_) {
    pass->sample_status = last_outer_.sample_status;
    pass->control_status = last_outer_.control_status;
    pass->setpoint = last_outer_.setpoint;
    pass->command = last_outer_.command;
    pass->command.t = t;
    pass->bridge_status = bridge_->send(pass->command);
    return;
  }
  has_last_outer_ = false;
  pass->sample_status = sampler_->sample(references_, estimate, t, controller_->horizon(), &horizon_);
  if (!usable(pass->sample_status)) {
    pass->control_status = Status::kNotReady;
    return;
  }
  pass->setpoint = horizon_.front();
  pass->control_status = controller_->compute(estimate, horizon_, &pass->command);
  if (!usable(pass->control_status) || !pass->command.valid()) {
    if (usable(pass->control_status)) pass->control_status = Status::kFailed;
    return;
  }
  pass->command.t = t;
  last_outer_ = *pass;
  has_last_outer_ = true;
  pass->bridge_status = bridge_->send(pass->command);
}

void Pipeline::reset() {
  has_last_outer_ = false;
  controller_->reset();
  sampler_->reset();
}

}  // namespace agi
