#pragma once
// The pilot: the flight logic around a pipeline (paper, "Pilot"). It owns an explicit state machine and a task
// API; every tick it runs one forward pass of its pipeline.
//
//   OFF --arm--> ARMED --takeoff--> TAKEOFF --(reference done)--> HOVER --go_to/fly--> TRACKING
//    ^             |off                                            ^  |land              |(queue done)
//    |             v                                               |  v                  v
//    +--------- (landed) ------------------------------------ LAND <--+---- land ---- HOVER
//   any flying state --(no usable estimate, controller failure, crash)--> FAILSAFE --off--> OFF
//
// Illegal transitions are refused with a reason, never ignored. In FAILSAFE the bridge's failsafe command is sent
// (motors off in the simulator); the guard's backup pipeline (a later issue) is the graceful alternative.
//
// A task goes through three steps, so that nothing allocates on the real-time thread:
//   prepare(task, snapshot)  any thread: plans the move of takeoff/go_to/hover/land (a polynomial: allocates)
//                            from a PilotSnapshot the RT thread published; touches only the pilot's constant
//                            parameters and model, so it may run while the RT thread ticks
//   apply(prepared, t)       the ticking thread, between forward passes: checks the transition, checks that the
//                            vehicle is still where the move was planned from (else refuses: submit again), moves
//                            the reference into the queue. No allocation, no strings: returns a TaskVerdict
//   describe(verdict)        any thread: the TaskResult with its reason text
// handle(task, t) does the three in a row on the ticking thread (lockstep simulation, tests).
// References leave the reference queue by dropping a shared_ptr on the RT thread: whoever submits them must keep
// a copy until the pilot has let go, so that the last release (and the free) happens off the RT thread
// (the executive's reference keeper does this).
#include <array>
#include <memory>
#include <string>

#include "executive/pipeline.hpp"
#include "modules/core/quadrotor.hpp"

namespace agi {

enum class PilotState : unsigned char { kOff, kArmed, kTakeoff, kHover, kTracking, kLand, kFailsafe };
inline constexpr std::size_t kPilotStateCount = 7;
const char* toString(PilotState s);

enum class TaskType : unsigned char { kArm, kTakeoff, kGoTo, kFly, kHover, kLand, kOff };
inline constexpr std::size_t kTaskTypeCount = 7;
const char* toString(TaskType t);

/// A request to the pilot. Fields beyond `type` are used by the tasks that need them.
struct Task {
  TaskType type{TaskType::kOff};
  Vector3 position{Vector3::Zero()};  ///< kGoTo target [m, world]
  double yaw{0.0};                    ///< kGoTo heading [rad]
  double speed{0.0};                  ///< kGoTo peak speed [m/s]; 0: the pilot's default
  std::shared_ptr<const Reference> reference;  ///< kFly

  static Task of(TaskType type) {
    Task t;
    t.type = type;
    return t;
  }
  static Task arm() { return of(TaskType::kArm); }
  static Task takeoff() { return of(TaskType::kTakeoff); }
  static Task goTo(const Vector3& p, double yaw_rad, double speed_mps = 0.0) {
    Task t = of(TaskType::kGoTo);
    t.position = p;
    t.yaw = yaw_rad;
    t.speed = speed_mps;
    return t;
  }
  static Task fly(std::shared_ptr<const Reference> r) {
    Task t = of(TaskType::kFly);
    t.reference = std::move(r);
    return t;
  }
  static Task hover() { return of(TaskType::kHover); }
  static Task land() { return of(TaskType::kLand); }
  static Task off() { return of(TaskType::kOff); }
};

struct TaskResult {
  bool accepted{false};
  std::string reason;  ///< why a task was refused (empty when accepted)
};

/// Why apply() refused a task (kNone: accepted). The last three are the executive's (the task never reached apply).
enum class TaskRefusal : unsigned char {
  kNone,
  kNotAllowed,     ///< the current state does not accept this task
  kNoEstimate,
  kBadTarget,      ///< non-finite go_to target or negative speed
  kNoReference,    ///< fly without a reference
  kStartTooFar,    ///< fly: the reference starts too far from the hold point
  kReferenceQueueFull,
  kStale,          ///< the state changed between prepare() and apply()
  kMovedWhilePlanning,  ///< the vehicle moved more than max_start_distance between prepare() and apply()
  kTaskQueueFull,  ///< task_queue_capacity tasks were already waiting
  kTimeout,        ///< no answer from the RT thread in time (the task may still be applied)
  kNotRunning,     ///< the real-time loop has stopped
};

/// apply()'s answer: plain data, no strings (built on the RT thread).
struct TaskVerdict {
  bool accepted{false};
  TaskType type{TaskType::kOff};
  TaskRefusal why{TaskRefusal::kNone};
  PilotState state{PilotState::kOff};    ///< the state the task was applied (or refused) in
  PilotState planned_in{PilotState::kOff};  ///< the state prepare() saw
  double distance{0.0};                   ///< kStartTooFar, kMovedWhilePlanning: the gap [m]
};

/// What prepare() needs to know of the pilot, published by the ticking thread.
struct PilotSnapshot {
  double t{0.0};
  PilotState state{PilotState::kOff};
  bool has_estimate{false};
  Vector3 estimate_p{Vector3::Zero()};
  double estimate_yaw{0.0};
  Vector3 hold_p{Vector3::Zero()};  ///< where the vehicle is asked to hold at t
  double hold_yaw{0.0};
  double ground_height{0.0};
};

/// A task with its move planned (reference set for takeoff, go_to, hover, land and fly).
struct PreparedTask {
  Task task;
  PilotState planned_in{PilotState::kOff};
};

struct PilotParams {
  double takeoff_height{1.0};        ///< [m] above the point where the vehicle was armed
  double takeoff_speed{1.0};         ///< [m/s] peak vertical speed of take-off
  double land_speed{0.6};            ///< [m/s] peak descent speed
  double go_to_speed{2.0};           ///< [m/s] default peak speed of go_to
  double max_start_distance{0.3};    ///< [m] a reference must start this close to where the vehicle holds
  double landed_height{0.05};        ///< [m] above the arming height counts as touched down
  double landed_speed{0.15};         ///< [m/s] and slower than this
  double landed_time{0.3};           ///< [s] for this long

  static PilotParams fromParams(const ParamNode& node);
};

class Pilot {
 public:
  Pilot(PilotParams params, QuadrotorModel model, std::unique_ptr<Pipeline> pipeline);

  /// Applies a task at time t (between ticks): prepare + apply + describe. Refused tasks change nothing and say why.
  TaskResult handle(const Task& task, double t);
  /// See the header comment. prepare() is const and reads only constant members: safe beside a ticking thread.
  PreparedTask prepare(const Task& task, const PilotSnapshot& snapshot) const;
  /// RT-safe. Moves the reference out of `task` when accepted.
  TaskVerdict apply(PreparedTask& task, double t);
  TaskResult describe(const TaskVerdict& verdict) const;
  /// RT-safe: what prepare() needs, at time t.
  PilotSnapshot snapshot(double t) const;
  /// RT-safe: enters FAILSAFE with `reason` (a string literal) unless OFF (the motors are off already).
  void forceFailsafe(const char* reason);
  /// One forward pass at time t: estimate, automatic transitions, sampler, controller, bridge.
  void tick(double t, bool outer_tick = true);

  PilotState state() const { return state_; }
  const ForwardPass& lastPass() const { return pass_; }
  Pipeline& pipeline() { return *pipeline_; }
  const Pipeline& pipeline() const { return *pipeline_; }
  /// Why the pilot entered FAILSAFE (empty otherwise).
  const char* failsafeReason() const { return failsafe_reason_; }
  /// True while the pipeline is tracking something the user asked for (TRACKING state).
  bool tracking() const { return state_ == PilotState::kTracking; }
  /// Number of state changes so far (tests and logs).
  unsigned transitions() const { return transitions_; }

 private:
  bool flying() const;
  void enter(PilotState next);
  void failsafe(const char* reason);
  /// Where the vehicle is asked to hold now (end of the reference queue, or the estimate).
  Setpoint holdPoint(double t) const;

  PilotParams params_;
  QuadrotorModel model_;
  std::unique_ptr<Pipeline> pipeline_;
  PilotState state_{PilotState::kOff};
  ForwardPass pass_;
  QuadState last_estimate_;
  bool has_estimate_{false};
  double ground_height_{0.0};
  double landed_since_{-1.0};
  const char* failsafe_reason_{""};
  unsigned transitions_{0};
};

}  // namespace agi
