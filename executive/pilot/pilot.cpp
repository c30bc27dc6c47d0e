#include "executive/pilot/pilot.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "modules/references/moves.hpp"
#include "rt_tools/trace/tracer.hpp"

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
    case PilotState::kBackup: return "BACKUP";
  }
  return "?";
}

PilotParams PilotParams::fromParams(const ParamNode& node) {
  PilotParams p;
  // Bounds a flight can fly (a height of 1e308 or a speed of 1e9 passed `agi check` and failed in flight): within
  // a flight area of 100 m and the speeds a quadrotor's moves are planned at.
  const auto within = [&node](const char* key, double value, double lo, double hi, const char* what) {
    char range[64];
    std::snprintf(range, sizeof range, " in [%g, %g]", lo, hi);
    node.require(std::isfinite(value) && value >= lo && value <= hi, key, std::string(what) + range);
  };
  p.takeoff_height = node.get<double>("takeoff_height", p.takeoff_height);
  within("takeoff_height", p.takeoff_height, 0.1, 100.0, "a height [m]");
  p.takeoff_speed = node.get<double>("takeoff_speed", p.takeoff_speed);
  within("takeoff_speed", p.takeoff_speed, 0.01, 20.0, "a speed [m/s]");
  p.land_speed = node.get<double>("land_speed", p.land_speed);
  within("land_speed", p.land_speed, 0.01, 20.0, "a speed [m/s]");
  p.go_to_speed = node.get<double>("go_to_speed", p.go_to_speed);
  within("go_to_speed", p.go_to_speed, 0.01, 50.0, "a speed [m/s]");
  p.max_start_distance = node.get<double>("max_start_distance", p.max_start_distance);
  within("max_start_distance", p.max_start_distance, 1e-3, 1000.0, "a distance [m]");
  p.landed_height = node.get<double>("landed_height", p.landed_height);
  within("landed_height", p.landed_height, 1e-3, 10.0, "a height [m]");
  p.landed_speed = node.get<double>("landed_speed", p.landed_speed);
  within("landed_speed", p.landed_speed, 1e-3, 10.0, "a speed [m/s]");
  p.landed_time = node.get<double>("landed_time", p.landed_time);
  within("landed_time", p.landed_time, 0.0, 60.0, "a time [s]");
  node.finish();
  return p;
}

Pilot::Pilot(PilotParams params, QuadrotorModel model, std::unique_ptr<Pipeline> pipeline,
             std::unique_ptr<Pipeline> backup, std::optional<GuardParams> guard)
    : params_(params), model_(std::move(model)), primary_(std::move(pipeline)), backup_(std::move(backup)) {
  if (!primary_) throw std::logic_error("Pilot: no pipeline");
  if (backup_) backup_->setTraceLane(1);
  if (guard) {
    if (guard->watch == PipelineId::kBackup && !backup_)
      throw std::logic_error("Pilot: the guard watches the backup estimate but there is no backup pipeline");
    guard_.emplace(*guard);
  }
  hold_primary_ = std::make_shared<HoverReference>(Vector3::Zero(), 0.0, model_);
  hold_backup_ = std::make_shared<HoverReference>(Vector3::Zero(), 0.0, model_);
  last_command_ = Command::off(0.0);
}

bool Pilot::flying() const {
  return state_ == PilotState::kTakeoff || state_ == PilotState::kHover || state_ == PilotState::kTracking ||
         state_ == PilotState::kLand || state_ == PilotState::kBackup;
}

void Pilot::count(Status primary, Status backup) {
  if (refused(primary)) {
    ++refused_.primary;
    refused_.last = primary;
  }
  if (refused(backup)) {
    ++refused_.backup;
    refused_.last = backup;
  }
}

void Pilot::addState(const QuadState& state) {
  count(primary_->estimator().addState(state), backup_ ? backup_->estimator().addState(state) : Status::kUnused);
}

void Pilot::addImu(const ImuSample& imu) {
  count(primary_->estimator().addImu(imu), backup_ ? backup_->estimator().addImu(imu) : Status::kUnused);
}

void Pilot::addPose(const Pose& pose) {
  count(primary_->estimator().addPose(pose), backup_ ? backup_->estimator().addPose(pose) : Status::kUnused);
}

void Pilot::addRotorSpeeds(const RotorSpeedSample& speeds) {
  count(primary_->estimator().addRotorSpeeds(speeds),
        backup_ ? backup_->estimator().addRotorSpeeds(speeds) : Status::kUnused);
}

const QuadState& Pilot::watchedEstimate() const {
  return guard_ && guard_->params().watch == PipelineId::kBackup ? backup_estimate_ : primary_estimate_;
}

void Pilot::switchTo(PipelineId to, double t, const QuadState& at) {
  pipeline().references().clear();
  active_ = to;
  Pipeline& next = pipeline();
  next.reset();  // its controller and sampler memory is from before (or from nothing)
  const std::shared_ptr<HoverReference>& hold = to == PipelineId::kBackup ? hold_backup_ : hold_primary_;
  // Set in place (fixed-size members, no allocation); `at` is a valid state, so the constructor cannot throw.
  *hold = HoverReference(at.p, yawOf(at.q), model_);
  next.references().replace(hold, t);
  last_estimate_ = at;
  has_estimate_ = true;
  ++switches_;
  enter(to == PipelineId::kBackup ? PilotState::kBackup : PilotState::kHover);
}

void Pilot::tripGuard(double t, const GuardVerdict& verdict) {
  trace::point(trace::Event::kGuardTrip, command_id_, trace::simNs(t), static_cast<std::uint32_t>(verdict.trip));
  guard_trip_ = verdict.trip;
  guard_reason_ = verdict.reason;
  if (!backup_) return failsafe(verdict.reason);
  if (!backup_ok_) return failsafe("guard tripped and the backup pipeline has no usable estimate");
  switchTo(PipelineId::kBackup, t, backup_estimate_);
}

void Pilot::enter(PilotState next) {
  if (next != state_) {
    ++transitions_;
    trace::point(trace::Event::kPilotState, command_id_, 0, static_cast<std::uint32_t>(next));
  }
  state_ = next;
}

void Pilot::failsafe(const char* reason) {
  failsafe_reason_ = reason;
  pipeline().references().clear();
  enter(PilotState::kFailsafe);
}

Setpoint Pilot::holdPoint(double t) const {
  Setpoint s;
  if (!pipeline().references().sample(t, &s)) s.state = QuadState::hoverAt(last_estimate_.p, yawOf(last_estimate_.q), t);
  return s;
}

void Pilot::tick(double t, bool outer_tick, std::uint64_t command_id) {
  pass_ = ForwardPass{};
  command_id_ = command_id;
  primary_->beginTick(command_id);
  if (backup_) backup_->beginTick(command_id);
  // Both estimators run every tick: the backup stays warm and is the guard's alternative estimate.
  const Status primary_status = primary_->estimate(t, &primary_estimate_);
  primary_ok_ = usable(primary_status) && primary_estimate_.valid();
  Status backup_status = Status::kNotReady;
  if (backup_) {
    backup_status = backup_->estimate(t, &backup_estimate_);
    backup_ok_ = usable(backup_status) && backup_estimate_.valid();
  }

  // The guard watches while the primary flies; a trip hands this very tick to the backup.
  if (guard_ && flying() && active_ == PipelineId::kPrimary) {
    const bool watch_backup = guard_->params().watch == PipelineId::kBackup;
    trace::point(trace::Event::kGuardBegin, command_id, trace::simNs(t));
    const GuardVerdict v = guard_->check(t, primary_ok_, watch_backup ? backup_ok_ : primary_ok_, watchedEstimate());
    trace::point(trace::Event::kGuardEnd, command_id, trace::simNs(t));
    if (v.tripped()) tripGuard(t, v);
  }

  const bool on_backup = active_ == PipelineId::kBackup;
  pass_.estimate_status = on_backup ? backup_status : primary_status;
  pass_.estimate = on_backup ? backup_estimate_ : primary_estimate_;
  const bool estimate_ok = on_backup ? backup_ok_ : primary_ok_;
  if (estimate_ok) {
    last_estimate_ = pass_.estimate;
    has_estimate_ = true;
  }

  // Without an estimate the controller cannot run. With a guard the primary coasts on its last command until
  // the guard's max_stale has passed (then the guard has tripped above); otherwise FAILSAFE at once.
  bool coasting = false;
  if (flying() && !estimate_ok) {
    if (guard_ && !on_backup) {
      coasting = true;
    } else {
      failsafe("no usable state estimate");
    }
  }

  // Automatic transitions that follow from the state and the reference queue.
  if (estimate_ok) {
    const bool queue_done = !pipeline().references().active(t);
    if ((state_ == PilotState::kTakeoff || state_ == PilotState::kTracking) && queue_done) {
      enter(PilotState::kHover);
    } else if (state_ == PilotState::kLand && queue_done) {
      const bool low = pass_.estimate.p.z() - ground_height_ < params_.landed_height;
      const bool still = pass_.estimate.v.norm() < params_.landed_speed;
      if (low && still) {
        if (landed_since_ < 0.0) landed_since_ = t;
        if (t - landed_since_ >= params_.landed_time) {
          pipeline().references().clear();
          enter(PilotState::kOff);
        }
      } else {
        landed_since_ = -1.0;
      }
    }
  }

  // On the ground or after a failsafe nothing is tracked: the logged setpoint is where the vehicle is.
  if (!flying()) pass_.setpoint.state = QuadState::hoverAt(last_estimate_.p, yawOf(last_estimate_.q), t);

  Pipeline& flown = pipeline();
  switch (state_) {
    case PilotState::kOff:
      pass_.command = Command::off(t);
      pass_.bridge_status = flown.send(pass_.command);
      break;
    case PilotState::kArmed: {
      // Armed on the ground: rotors idle at their minimum thrust.
      pass_.command = Command::rotorThrusts(t, Vector4::Constant(model_.thrust_min));
      pass_.bridge_status = flown.send(pass_.command);
      break;
    }
    case PilotState::kTakeoff:
    case PilotState::kHover:
    case PilotState::kTracking:
    case PilotState::kLand:
    case PilotState::kBackup:
      if (coasting) {
        pass_.setpoint = holdPoint(t);
        pass_.command = last_command_;
        pass_.command.t = t;
        pass_.control_status = Status::kNotReady;
        pass_.bridge_status = flown.send(pass_.command);
        if (!usable(pass_.bridge_status)) failsafe("bridge could not send");
      } else {
        flown.control(t, pass_.estimate, &pass_, outer_tick);
        if (!usable(pass_.control_status)) {
          failsafe("controller produced no usable command");
        } else if (!usable(pass_.bridge_status)) {
          failsafe("bridge could not send");
        }
      }
      if (state_ == PilotState::kFailsafe) pass_.bridge_status = flown.sendFailsafe(t);
      break;
    case PilotState::kFailsafe:
      pass_.command = Command::off(t);
      pass_.bridge_status = flown.sendFailsafe(t);
      break;
  }
  pass_.command.id = command_id;
  if (state_ != PilotState::kFailsafe) last_command_ = pass_.command;
  // Model-based estimators propagate with what was sent (both pipelines: the backup stays warm).
  if (pass_.command.valid()) {
    count(primary_->estimator().addCommand(pass_.command),
          backup_ ? backup_->estimator().addCommand(pass_.command) : Status::kUnused);
  }
}

}  // namespace agi
