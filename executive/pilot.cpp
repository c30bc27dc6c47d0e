#include "executive/pilot.hpp"

#include <cmath>

#include "executive/moves.hpp"

namespace agi {

const char* toString(PilotState s) {
  switch (s) {
    case PilotState::kOff: return "OFF";
    case PilotState::kArmed: return "ARMED";
    case PilotState::kTakeoff: return "TAKEOFF";
    case PilotState::kHover: return "HOVER";
    case PilotState::kTracking: return "TRACKING";
    case PilotState::kLand: return "LAND";
    case PilotState::kFailsafe: return "FAILSAFE";
  }
  return "?";
}

const char* toString(TaskType t) {
  switch (t) {
    case TaskType::kArm: return "arm";
    case TaskType::kTakeoff: return "takeoff";
    case TaskType::kGoTo: return "go_to";
    case TaskType::kFly: return "fly";
    case TaskType::kHover: return "hover";
    case TaskType::kLand: return "land";
    case TaskType::kOff: return "off";
  }
  return "?";
}

namespace {

// Which task each state accepts. A refusal names the state and what it would need.
constexpr bool kAllowed[kPilotStateCount][kTaskTypeCount] = {
    //            arm    takeoff go_to  fly    hover  land   off
    /* OFF      */ {true, false, false, false, false, false, true},
    /* ARMED    */ {false, true, false, false, false, false, true},
    /* TAKEOFF  */ {false, false, false, false, true, true, false},
    /* HOVER    */ {false, false, true, true, true, true, false},
    /* TRACKING */ {false, false, true, true, true, true, false},
    /* LAND     */ {false, false, false, false, true, false, false},
    /* FAILSAFE */ {false, false, false, false, false, false, true},
};

const char* refusalHint(PilotState s) {
  switch (s) {
    case PilotState::kOff: return "arm first";
    case PilotState::kArmed: return "take off first (or off)";
    case PilotState::kTakeoff: return "wait for take-off to finish (hover and land are accepted)";
    case PilotState::kLand: return "the vehicle is landing (hover is accepted to abort)";
    case PilotState::kFailsafe: return "only off is accepted after a failsafe";
    case PilotState::kHover:
    case PilotState::kTracking: return "off is refused in flight: land first";
  }
  return "";
}

}  // namespace

PilotParams PilotParams::fromParams(const ParamNode& node) {
  PilotParams p;
  p.takeoff_height = node.get<double>("takeoff_height", p.takeoff_height);
  node.require(p.takeoff_height > 0.1, "takeoff_height", "a height above 0.1 m");
  p.takeoff_speed = node.get<double>("takeoff_speed", p.takeoff_speed);
  node.require(p.takeoff_speed > 0.0, "takeoff_speed", "a positive speed [m/s]");
  p.land_speed = node.get<double>("land_speed", p.land_speed);
  node.require(p.land_speed > 0.0, "land_speed", "a positive speed [m/s]");
  p.go_to_speed = node.get<double>("go_to_speed", p.go_to_speed);
  node.require(p.go_to_speed > 0.0, "go_to_speed", "a positive speed [m/s]");
  p.max_start_distance = node.get<double>("max_start_distance", p.max_start_distance);
  node.require(p.max_start_distance > 0.0, "max_start_distance", "a positive distance [m]");
  p.landed_height = node.get<double>("landed_height", p.landed_height);
  node.require(p.landed_height > 0.0, "landed_height", "a positive height [m]");
  p.landed_speed = node.get<double>("landed_speed", p.landed_speed);
  node.require(p.landed_speed > 0.0, "landed_speed", "a positive speed [m/s]");
  p.landed_time = node.get<double>("landed_time", p.landed_time);
  node.require(p.landed_time >= 0.0, "landed_time", "a time >= 0 [s]");
  node.finish();
  return p;
}

Pilot::Pilot(PilotParams params, QuadrotorModel model, std::unique_ptr<Pipeline> pipeline)
    : params_(params), model_(std::move(model)), pipeline_(std::move(pipeline)) {}

bool Pilot::flying() const {
  return state_ == PilotState::kTakeoff || state_ == PilotState::kHover || state_ == PilotState::kTracking ||
         state_ == PilotState::kLand;
}

void Pilot::enter(PilotState next) {
  if (next != state_) ++transitions_;
  state_ = next;
}

void Pilot::failsafe(const char* reason) {
  failsafe_reason_ = reason;
  pipeline_->references().clear();
  enter(PilotState::kFailsafe);
}

Setpoint Pilot::holdPoint(double t) const {
  Setpoint s;
  if (!pipeline_->references().sample(t, &s)) s.state = QuadState::hoverAt(last_estimate_.p, yawOf(last_estimate_.q), t);
  return s;
}

std::shared_ptr<const Reference> Pilot::planMove(const Vector3& to, double yaw, double speed, double t) const {
  const Setpoint from = holdPoint(t);
  return planRestToRest(model_, from.state.p, yawOf(from.state.q), to, yaw, speed);
}

TaskResult Pilot::handle(const Task& task, double t) {
  const auto si = static_cast<std::size_t>(state_);
  const auto ti = static_cast<std::size_t>(task.type);
  if (!kAllowed[si][ti]) {
    return {false, std::string(toString(task.type)) + " refused in " + toString(state_) + ": " + refusalHint(state_)};
  }
  switch (task.type) {
    case TaskType::kArm: {
      if (!has_estimate_) return {false, "arm refused: no state estimate yet"};
      ground_height_ = last_estimate_.p.z();
      pipeline_->reset();
      pipeline_->references().clear();
      enter(PilotState::kArmed);
      return {true, ""};
    }
    case TaskType::kTakeoff: {
      if (!has_estimate_) return {false, "takeoff refused: no state estimate"};
      const Vector3 from = last_estimate_.p;
      const double yaw = yawOf(last_estimate_.q);
      const Vector3 to = from + Vector3(0.0, 0.0, params_.takeoff_height);
      pipeline_->references().replace(planRestToRest(model_, from, yaw, to, yaw, params_.takeoff_speed), t);
      enter(PilotState::kTakeoff);
      return {true, ""};
    }
    case TaskType::kGoTo: {
      if (!task.position.allFinite() || !std::isfinite(task.yaw) || !(task.speed >= 0.0))
        return {false, "go_to refused: non-finite target or negative speed"};
      const double speed = task.speed > 0.0 ? task.speed : params_.go_to_speed;
      pipeline_->references().replace(planMove(task.position, task.yaw, speed, t), t);
      enter(PilotState::kTracking);
      return {true, ""};
    }
    case TaskType::kFly: {
      if (!task.reference) return {false, "fly refused: no reference given"};
      // In HOVER the reference must start where the vehicle holds; in TRACKING it is appended after the last one.
      const double start_at = state_ == PilotState::kTracking ? pipeline_->references().endTime() : t;
      const Setpoint hold = holdPoint(start_at);
      const Setpoint first = task.reference->start();
      const double gap = (first.state.p - hold.state.p).norm();
      if (!(gap <= params_.max_start_distance)) {
        return {false, "fly refused: the reference starts " + std::to_string(gap) + " m from where the vehicle holds (" +
                           "at most " + std::to_string(params_.max_start_distance) + " m): go_to its start first"};
      }
      if (state_ == PilotState::kHover) pipeline_->references().clear();
      if (!pipeline_->references().push(task.reference, t)) return {false, "fly refused: the reference queue is full"};
      enter(PilotState::kTracking);
      return {true, ""};
    }
    case TaskType::kHover: {
      // Stop where the vehicle is asked to be now, with a short braking move from the estimate.
      const Setpoint hold = holdPoint(t);
      const Vector3 p = state_ == PilotState::kHover ? hold.state.p : last_estimate_.p;
      pipeline_->references().replace(planRestToRest(model_, p, yawOf(last_estimate_.q), p,
                                                     yawOf(last_estimate_.q), params_.go_to_speed), t);
      enter(PilotState::kHover);
      return {true, ""};
    }
    case TaskType::kLand: {
      const Setpoint hold = holdPoint(t);
      const Vector3 from = state_ == PilotState::kHover ? hold.state.p : last_estimate_.p;
      const Vector3 to(from.x(), from.y(), ground_height_);
      const double yaw = yawOf(hold.state.q);
      pipeline_->references().replace(planRestToRest(model_, from, yaw, to, yaw, params_.land_speed), t);
      landed_since_ = -1.0;
      enter(PilotState::kLand);
      return {true, ""};
    }
    case TaskType::kOff: {
      pipeline_->references().clear();
      failsafe_reason_ = "";
      enter(PilotState::kOff);
      return {true, ""};
    }
  }
  return {false, "unknown task"};
}

void Pilot::tick(double t) {
  pass_ = ForwardPass{};
  pass_.estimate_status = pipeline_->estimate(t, &pass_.estimate);
  const bool estimate_ok = usable(pass_.estimate_status) && pass_.estimate.valid();
  if (estimate_ok) {
    last_estimate_ = pass_.estimate;
    has_estimate_ = true;
  }

  if (flying() && !estimate_ok) failsafe("no usable state estimate");

  // Automatic transitions that follow from the state and the reference queue.
  if (estimate_ok) {
    const bool queue_done = !pipeline_->references().active(t);
    if ((state_ == PilotState::kTakeoff || state_ == PilotState::kTracking) && queue_done) {
      enter(PilotState::kHover);
    } else if (state_ == PilotState::kLand && queue_done) {
      const bool low = pass_.estimate.p.z() - ground_height_ < params_.landed_height;
      const bool still = pass_.estimate.v.norm() < params_.landed_speed;
      if (low && still) {
        if (landed_since_ < 0.0) landed_since_ = t;
        if (t - landed_since_ >= params_.landed_time) {
          pipeline_->references().clear();
          enter(PilotState::kOff);
        }
      } else {
        landed_since_ = -1.0;
      }
    }
  }

  // On the ground or after a failsafe nothing is tracked: the logged setpoint is where the vehicle is.
  if (!flying()) pass_.setpoint.state = QuadState::hoverAt(last_estimate_.p, yawOf(last_estimate_.q), t);

  switch (state_) {
    case PilotState::kOff:
      pass_.command = Command::off(t);
      pass_.bridge_status = pipeline_->send(pass_.command);
      break;
    case PilotState::kArmed: {
      // Armed on the ground: rotors idle at their minimum thrust.
      pass_.command = Command::rotorThrusts(t, Vector4::Constant(model_.thrust_min));
      pass_.bridge_status = pipeline_->send(pass_.command);
      break;
    }
    case PilotState::kTakeoff:
    case PilotState::kHover:
    case PilotState::kTracking:
    case PilotState::kLand:
      pipeline_->control(t, pass_.estimate, &pass_);
      if (!usable(pass_.control_status)) {
        failsafe("controller produced no usable command");
      } else if (!usable(pass_.bridge_status)) {
        failsafe("bridge could not send");
      }
      if (state_ == PilotState::kFailsafe) pass_.bridge_status = pipeline_->sendFailsafe(t);
      break;
    case PilotState::kFailsafe:
      pass_.command = Command::off(t);
      pass_.bridge_status = pipeline_->sendFailsafe(t);
      break;
  }
}

}  // namespace agi
