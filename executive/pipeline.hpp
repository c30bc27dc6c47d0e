#pragma once
// The pipeline: one configuration of the sequentially processed modules (paper, "Pipeline"), run as one
// forward pass per tick:
//   estimator -> (reference queue) sampler -> outer controller -> bridge
// It owns its modules and its reference queue; the pilot decides when it runs and what it tracks.
// forward() is the real-time part: no allocation, no locks, no exceptions.
#include <memory>

#include "modules/bridges/bridge.hpp"
#include "modules/controllers/controller.hpp"
#include "modules/core/params.hpp"
#include "modules/core/quadrotor.hpp"
#include "modules/estimators/estimator.hpp"
#include "modules/references/reference_queue.hpp"
#include "modules/samplers/sampler.hpp"

namespace agi {

class Simulator;

/// What one forward pass produced, for the pilot's decisions and for telemetry.
struct ForwardPass {
  Status estimate_status{Status::kNotReady};
  Status sample_status{Status::kNotReady};
  Status control_status{Status::kNotReady};
  Status bridge_status{Status::kNotReady};
  QuadState estimate;
  Setpoint setpoint;  ///< setpoints[0] of the horizon
  Command command;
};

class Pipeline {
 public:
  Pipeline(std::unique_ptr<Estimator> estimator, std::unique_ptr<Sampler> sampler,
           std::unique_ptr<Controller> controller, std::unique_ptr<Bridge> bridge);

  /// Builds the modules named in a `pipeline:` map (estimator, sampler, controller, bridge).
  static std::unique_ptr<Pipeline> fromParams(const ParamNode& node, const QuadrotorModel& model,
                                              Simulator* simulator);

  /// Estimate only (the pilot looks at the state before deciding whether to control).
  Status estimate(double t, QuadState* state) { return estimator_->estimate(t, state); }
  /// Sampler, controller and bridge for time t on `estimate`; fills `pass`. Multi-rate: on a tick that is not an
  /// outer tick the sampler and the outer controller do not run; the last outer command is re-stamped and sent
  /// (an inner controller, when the pipeline has one, will run every tick on it).
  void control(double t, const QuadState& estimate, ForwardPass* pass, bool outer_tick = true);
  /// Sends `command` through the bridge (idle or off commands decided by the pilot).
  Status send(const Command& command) { return bridge_->send(command); }
  Status sendFailsafe(double t) { return bridge_->sendFailsafe(t); }
  /// Forgets controller and sampler memory.
  void reset();

  Estimator& estimator() { return *estimator_; }
  ReferenceQueue& references() { return references_; }
  const ReferenceQueue& references() const { return references_; }
  const Controller& controller() const { return *controller_; }
  const Bridge& bridge() const { return *bridge_; }

 private:
  std::unique_ptr<Estimator> estimator_;
  std::unique_ptr<Sampler> sampler_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<Bridge> bridge_;
  ReferenceQueue references_;
  SetpointHorizon horizon_;
  ForwardPass last_outer_;       ///< the last outer tick's result (held between outer ticks)
  bool has_last_outer_{false};
};

}  // namespace agi
