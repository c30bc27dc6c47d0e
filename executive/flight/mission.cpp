#include "executive/flight/mission.hpp"

#include <cmath>

namespace agi {

MissionParams MissionParams::fromParams(const ParamNode& node) {
  MissionParams p;
  p.hover_before = node.get<double>("hover_before", p.hover_before);
  node.require(p.hover_before >= 0.0, "hover_before", "a time >= 0 [s]");
  p.hover_after = node.get<double>("hover_after", p.hover_after);
  node.require(p.hover_after >= 0.0, "hover_after", "a time >= 0 [s]");
  p.settle_time = node.get<double>("settle_time", p.settle_time);
  node.require(p.settle_time >= 0.0, "settle_time", "a time >= 0 [s]");
  p.arm_after = node.get<double>("arm_after", p.arm_after);
  node.require(p.arm_after >= 0.0 && p.arm_after <= 30.0, "arm_after", "a time in [0, 30] s");
  p.armed_idle = node.get<double>("armed_idle", p.armed_idle);
  node.require(p.armed_idle >= 0.0 && p.armed_idle <= 30.0, "armed_idle", "a time in [0, 30] s");
  p.land = node.get<bool>("land", p.land);
  p.timeout = node.get<double>("timeout", p.timeout);
  // The flight log is sized for the whole timeout at set-up (no allocation in flight): bounded, so that a typo
  // (1e12) is an error naming the key rather than an allocation failure.
  node.require(std::isfinite(p.timeout) && p.timeout > 0.0 && p.timeout <= 1200.0, "timeout",
               "a time in (0, 1200] s (the flight log is sized for it)");
  p.max_error = node.get<double>("max_error", p.max_error);
  node.require(std::isfinite(p.max_error) && p.max_error > 0.0, "max_error",
               "a positive bound [m] on the position error over the reference");
  return p;
}

Mission::Mission(MissionParams params, std::shared_ptr<const Reference> reference)
    : params_(params), reference_(std::move(reference)) {}

void Mission::fail(std::string why) {
  if (failure_.empty()) failure_ = std::move(why);
  step_ = Step::kDone;
}

void Mission::submit(Executive& executive, const Task& task, Step next) {
  const TaskResult r = executive.submit(task);
  if (!r.accepted) {
    fail("task " + std::string(toString(task.type)) + " refused: " + r.reason);
    return;
  }
  step_ = next;
}

void Mission::update(Executive& executive) {
  if (step_ == Step::kDone) return;
  // status(): read directly in lockstep, the newest snapshot of the RT thread in real-time mode.
  const ExecutiveStatus status = executive.status();
  const double t = status.t;
  const PilotState s = status.pilot;
  if (s != last_state_) {
    since_ = t;
    last_state_ = s;
  }
  if (s == PilotState::kFailsafe) return fail(std::string("pilot entered FAILSAFE: ") + status.failsafe_reason);
  // The backup pipeline took over (a guard trip): the mission is over, whatever step it was at. Hold hover
  // `hover_after` s on the backup, land on it, and say why the flight did not complete.
  if (status.pipeline == PipelineId::kBackup && backup_note_.empty()) {
    backup_note_ = status.guard == GuardTrip::kNone ? std::string("switched to the backup pipeline")
                                                    : std::string(status.guard_reason);
    backup_note_ += "; the backup pipeline held hover";
  }
  if (status.crashed) return fail("the vehicle crashed into the ground");
  if (t > params_.timeout) return fail("mission timeout after " + std::to_string(params_.timeout) + " s");
  const double in_state = t - since_;

  if (s == PilotState::kBackup) {
    if (in_state >= params_.hover_after && step_ != Step::kWaitLanded) submit(executive, Task::land(), Step::kWaitLanded);
    return;
  }

  switch (step_) {
    case Step::kArm:
      // Arm once the pilot has a state estimate (one tick on the true state; an EKF needs its first sensor
      // samples). The mission timeout bounds the wait.
      if (s == PilotState::kOff && status.ticks > 0 && status.snapshot.has_estimate) {
        if (std::isnan(estimate_since_)) estimate_since_ = t;
        if (t - estimate_since_ >= params_.arm_after) submit(executive, Task::arm(), Step::kTakeoff);
      }
      break;
    case Step::kTakeoff:
      if (s == PilotState::kArmed && in_state >= params_.armed_idle) {
        takeoff_time_ = t;
        submit(executive, Task::takeoff(), Step::kGoTo);
      }
      break;
    case Step::kGoTo:
      if (s == PilotState::kHover && in_state >= params_.settle_time) {
        const Setpoint start = reference_->start();
        submit(executive, Task::goTo(start.state.p, yawOf(start.state.q)), Step::kFly);
      }
      break;
    case Step::kFly:
      if (s == PilotState::kHover && in_state >= params_.settle_time + params_.hover_before) {
        reference_start_ = t;
        submit(executive, Task::fly(reference_), params_.land ? Step::kLand : Step::kDone);
      }
      break;
    case Step::kLand:
      if (s == PilotState::kHover && in_state >= params_.hover_after) submit(executive, Task::land(), Step::kWaitLanded);
      break;
    case Step::kWaitLanded:
      if (s == PilotState::kOff) {
        landed_time_ = t;
        step_ = Step::kDone;
        if (!backup_note_.empty()) fail(backup_note_ + ", then landed");
      }
      break;
    case Step::kDone: break;
  }
}

}  // namespace agi
