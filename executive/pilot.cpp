#include "executive/pilot.hpp"

#include <cmath>
#include <sstream>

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

PilotSnapshot Pilot::snapshot(double t) const {
  PilotSnapshot s;
  s.t = t;
  s.state = state_;
  s.has_estimate = has_estimate_;
  s.estimate_p = last_estimate_.p;
  s.estimate_yaw = yawOf(last_estimate_.q);
  const Setpoint hold = holdPoint(t);
  s.hold_p = hold.state.p;
  s.hold_yaw = yawOf(hold.state.q);
  s.ground_height = ground_height_;
  return s;
}

void Pilot::forceFailsafe(const char* reason) {
  if (state_ != PilotState::kOff) failsafe(reason);
}

PreparedTask Pilot::prepare(const Task& task, const PilotSnapshot& snap) const {
  PreparedTask p;
  p.task = task;
  p.planned_in = snap.state;
  const auto si = static_cast<std::size_t>(snap.state);
  const auto ti = static_cast<std::size_t>(task.type);
  // Nothing to plan for a task the state refuses (apply() says why) or one that needs no move.
  if (!kAllowed[si][ti]) return p;
  switch (task.type) {
    case TaskType::kTakeoff: {
      if (!snap.has_estimate) break;
      const Vector3 to = snap.estimate_p + Vector3(0.0, 0.0, params_.takeoff_height);
      p.task.reference =
          planRestToRest(model_, snap.estimate_p, snap.estimate_yaw, to, snap.estimate_yaw, params_.takeoff_speed);
      break;
    }
    case TaskType::kGoTo: {
      if (!task.position.allFinite() || !std::isfinite(task.yaw) || !(task.speed >= 0.0)) break;
      const double speed = task.speed > 0.0 ? task.speed : params_.go_to_speed;
      p.task.reference = planRestToRest(model_, snap.hold_p, snap.hold_yaw, task.position, task.yaw, speed);
      break;
    }
    case TaskType::kHover: {
      // Stop where the vehicle is asked to be now, with a short braking move from the estimate.
      const Vector3 at = snap.state == PilotState::kHover ? snap.hold_p : snap.estimate_p;
      p.task.reference = planRestToRest(model_, at, snap.estimate_yaw, at, snap.estimate_yaw, params_.go_to_speed);
      break;
    }
    case TaskType::kLand: {
      const Vector3 from = snap.state == PilotState::kHover ? snap.hold_p : snap.estimate_p;
      const Vector3 to(from.x(), from.y(), snap.ground_height);
      p.task.reference = planRestToRest(model_, from, snap.hold_yaw, to, snap.hold_yaw, params_.land_speed);
      break;
    }
    case TaskType::kArm:
    case TaskType::kFly:
    case TaskType::kOff: break;
  }
  return p;
}

TaskVerdict Pilot::apply(PreparedTask& prepared, double t) {
  Task& task = prepared.task;
  TaskVerdict v;
  v.type = task.type;
  v.state = state_;
  v.planned_in = prepared.planned_in;
  auto refuse = [&v](TaskRefusal why, double distance = 0.0) {
    v.why = why;
    v.distance = distance;
    return v;
  };
  const auto si = static_cast<std::size_t>(state_);
  const auto ti = static_cast<std::size_t>(task.type);
  if (!kAllowed[si][ti]) return refuse(TaskRefusal::kNotAllowed);
  const bool planned = task.type == TaskType::kTakeoff || task.type == TaskType::kGoTo ||
                       task.type == TaskType::kHover || task.type == TaskType::kLand;
  if (planned && prepared.planned_in != state_) return refuse(TaskRefusal::kStale);
  // A planned move starts where the vehicle was when it was planned; refuse it if the vehicle has gone on since.
  auto check_start = [&](const Vector3& now_at) {
    const double gap = (task.reference->start().state.p - now_at).norm();
    return gap <= params_.max_start_distance ? -1.0 : gap;
  };
  switch (task.type) {
    case TaskType::kArm: {
      if (!has_estimate_) return refuse(TaskRefusal::kNoEstimate);
      ground_height_ = last_estimate_.p.z();
      pipeline_->reset();
      pipeline_->references().clear();
      enter(PilotState::kArmed);
      break;
    }
    case TaskType::kTakeoff: {
      if (!has_estimate_ || !task.reference) return refuse(TaskRefusal::kNoEstimate);
      if (const double gap = check_start(last_estimate_.p); gap >= 0.0)
        return refuse(TaskRefusal::kMovedWhilePlanning, gap);
      pipeline_->references().replace(std::move(task.reference), t);
      enter(PilotState::kTakeoff);
      break;
    }
    case TaskType::kGoTo: {
      if (!task.reference) return refuse(TaskRefusal::kBadTarget);
      if (const double gap = check_start(holdPoint(t).state.p); gap >= 0.0)
        return refuse(TaskRefusal::kMovedWhilePlanning, gap);
      pipeline_->references().replace(std::move(task.reference), t);
      enter(PilotState::kTracking);
      break;
    }
    case TaskType::kFly: {
      if (!task.reference) return refuse(TaskRefusal::kNoReference);
      // In HOVER the reference must start where the vehicle holds; in TRACKING it is appended after the last one.
      const double start_at = state_ == PilotState::kTracking ? pipeline_->references().endTime() : t;
      const Setpoint hold = holdPoint(start_at);
      const double gap = (task.reference->start().state.p - hold.state.p).norm();
      if (!(gap <= params_.max_start_distance)) return refuse(TaskRefusal::kStartTooFar, gap);
      if (state_ == PilotState::kHover) pipeline_->references().clear();
      if (!pipeline_->references().push(std::move(task.reference), t)) return refuse(TaskRefusal::kReferenceQueueFull);
      enter(PilotState::kTracking);
      break;
    }
    case TaskType::kHover: {
      if (!task.reference) return refuse(TaskRefusal::kNoEstimate);
      const Vector3 at = state_ == PilotState::kHover ? holdPoint(t).state.p : last_estimate_.p;
      if (const double gap = check_start(at); gap >= 0.0) return refuse(TaskRefusal::kMovedWhilePlanning, gap);
      pipeline_->references().replace(std::move(task.reference), t);
      enter(PilotState::kHover);
      break;
    }
    case TaskType::kLand: {
      if (!task.reference) return refuse(TaskRefusal::kNoEstimate);
      const Vector3 from = state_ == PilotState::kHover ? holdPoint(t).state.p : last_estimate_.p;
      if (const double gap = check_start(from); gap >= 0.0) return refuse(TaskRefusal::kMovedWhilePlanning, gap);
      pipeline_->references().replace(std::move(task.reference), t);
      landed_since_ = -1.0;
      enter(PilotState::kLand);
      break;
    }
    case TaskType::kOff: {
      pipeline_->references().clear();
      failsafe_reason_ = "";
      enter(PilotState::kOff);
      break;
    }
  }
  v.accepted = true;
  v.state = state_;
  return v;
}

TaskResult Pilot::describe(const TaskVerdict& v) const {
  if (v.accepted) return {true, ""};
  const std::string type = toString(v.type);
  std::ostringstream os;
  switch (v.why) {
    case TaskRefusal::kNone:
    case TaskRefusal::kNotAllowed:
      os << type << " refused in " << toString(v.state) << ": " << refusalHint(v.state);
      break;
    case TaskRefusal::kNoEstimate:
      os << type << " refused: no state estimate" << (v.type == TaskType::kArm ? " yet" : "");
      break;
    case TaskRefusal::kBadTarget: os << "go_to refused: non-finite target or negative speed"; break;
    case TaskRefusal::kNoReference: os << "fly refused: no reference given"; break;
    case TaskRefusal::kStartTooFar:
      os << "fly refused: the reference starts " << v.distance << " m from where the vehicle holds (at most "
         << params_.max_start_distance << " m): go_to its start first";
      break;
    case TaskRefusal::kReferenceQueueFull: os << "fly refused: the reference queue is full"; break;
    case TaskRefusal::kStale:
      os << type << " refused: the pilot went from " << toString(v.planned_in) << " to " << toString(v.state)
         << " while the move was planned: submit again";
      break;
    case TaskRefusal::kMovedWhilePlanning:
      os << type << " refused: the vehicle moved " << v.distance << " m while the move was planned (at most "
         << params_.max_start_distance << " m): submit again";
      break;
    case TaskRefusal::kTaskQueueFull: os << type << " refused: the executive's task queue is full"; break;
    case TaskRefusal::kTimeout:
      os << type << ": no answer from the real-time loop in time (the task may still be applied)";
      break;
    case TaskRefusal::kNotRunning: os << type << " refused: the real-time loop is not running"; break;
  }
  return {false, os.str()};
}

TaskResult Pilot::handle(const Task& task, double t) {
  PreparedTask p = prepare(task, snapshot(t));
  return describe(apply(p, t));
}

void Pilot::tick(double t, bool outer_tick) {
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
      pipeline_->control(t, pass_.estimate, &pass_, outer_tick);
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
