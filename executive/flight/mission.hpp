#pragma once
// A mission: the sequence of pilot tasks of one flight, submitted as the pilot becomes ready for each:
//   arm -> takeoff -> go_to(reference start) -> hover `hover_before` s -> fly(reference) -> hover `hover_after` s
//   -> land -> (landed: OFF) done.
// It fails, with the reason, when a task is refused, the pilot enters FAILSAFE, the vehicle crashes, or the
// mission exceeds its timeout. When the backup pipeline takes over (the guard tripped: BACKUP), the remaining
// steps are dropped: after `hover_after` s in BACKUP it lands on the backup, and once landed the mission is done
// and failed with the guard's reason ("guard: ...; the backup pipeline held hover, then landed").
#include <cmath>
#include <memory>
#include <string>

#include "executive/runtime/executive.hpp"

namespace agi {

struct MissionParams {
  double hover_before{1.0};  ///< [s] hold at the reference start before flying it
  double hover_after{1.0};   ///< [s] hold at its end before landing
  double settle_time{0.5};   ///< [s] wait in HOVER after take-off and go_to
  /// [s] disarmed (OFF, with an estimate) before arming: a flight controller that must see its arm switch low
  /// and a live receiver first (Betaflight leaves RXLOSS only after a steady stream) needs about a second.
  double arm_after{0.0};
  /// [s] armed at idle before take-off (Betaflight arms a few loop cycles after the switch; 0.2 s is plenty).
  double armed_idle{0.2};
  bool land{true};
  double timeout{300.0};     ///< [s] of simulated time
  /// [m] the largest position error over the reference a completed flight may have (the verdict's bound; a
  /// flight beyond it is not completed, whatever else it did).
  double max_error{2.0};

  static MissionParams fromParams(const ParamNode& node);
};

class Mission {
 public:
  Mission(MissionParams params, std::shared_ptr<const Reference> reference);

  /// Called before every tick (lockstep), or every few milliseconds by a non-RT thread (real-time mode): submits
  /// the next task when the pilot is ready for it. Reads only executive.status() and calls executive.submit().
  void update(Executive& executive);
  bool done() const { return step_ == Step::kDone; }
  bool failed() const { return !failure_.empty(); }
  const std::string& failure() const { return failure_; }
  const MissionParams& params() const { return params_; }
  /// Time the reference started and its planned end [s]; NaN before it started.
  double referenceStart() const { return reference_start_; }
  double referenceEnd() const { return reference_start_ + reference_->duration(); }
  /// Time of take-off and of touchdown (motors off) [s].
  double takeoffTime() const { return takeoff_time_; }
  double landedTime() const { return landed_time_; }
  const Reference& reference() const { return *reference_; }

 private:
  enum class Step : unsigned char { kArm, kTakeoff, kGoTo, kFly, kLand, kWaitLanded, kDone };
  void submit(Executive& executive, const Task& task, Step next);
  void fail(std::string why);

  MissionParams params_;
  std::shared_ptr<const Reference> reference_;
  Step step_{Step::kArm};
  double since_{0.0};  ///< when the pilot entered the state the current step waits in
  double estimate_since_{NAN};  ///< the first tick with an estimate while waiting to arm
  PilotState last_state_{PilotState::kOff};
  double reference_start_{NAN};
  double takeoff_time_{NAN};
  double landed_time_{NAN};
  std::string failure_;
  std::string backup_note_;  ///< set once the backup pipeline flies: why, for the failure once landed
};

}  // namespace agi
