#pragma once
// The executive owns time and order. Each tick of period T at t_k = k T:
//   1 sensors -> estimator (in simulation: the simulator's true state, stamped with simulated time)
//   2 pilot tick: one forward pass of the pipeline (estimator, sampler, controller, bridge)
//   3 in simulation: advance the simulator to t_{k+1} in lockstep (the bridge has latched the command)
// With the simulator the clock is simulated: ticks run as fast as the CPU allows, or paced to wall time
// (`realtime`) on an absolute timeline with clock_nanosleep(TIMER_ABSTIME), so that pacing never drifts.
// The real-time thread set-up (pinned core, SCHED_FIFO, lock-free task queues) is the next layer on this seam.
#include <memory>

#include "executive/pilot.hpp"
#include "modules/sim/simulator.hpp"

namespace agi {

struct ExecutiveParams {
  double rate_hz{500.0};  ///< forward passes per second
  bool realtime{false};   ///< pace simulated time to wall time

  static ExecutiveParams fromParams(const ParamNode& node);
};

class Executive {
 public:
  Executive(ExecutiveParams params, std::unique_ptr<Simulator> simulator, std::unique_ptr<Pilot> pilot);

  /// One tick (see above). Returns false once the simulator reports a crash.
  bool tick();
  /// Hands a task to the pilot at the current time (between ticks).
  TaskResult submit(const Task& task) { return pilot_->handle(task, time()); }

  double time() const { return static_cast<double>(ticks_) * period_; }
  double period() const { return period_; }
  unsigned long ticks() const { return ticks_; }
  Pilot& pilot() { return *pilot_; }
  const Pilot& pilot() const { return *pilot_; }
  Simulator* simulator() { return simulator_.get(); }
  const ExecutiveParams& params() const { return params_; }
  /// Switches wall-time pacing on or off (before the first tick).
  void setRealtime(bool realtime) { params_.realtime = realtime; }
  /// Ticks whose wall-clock start was later than one period behind the timeline (realtime pacing only).
  unsigned long lateTicks() const { return late_ticks_; }

 private:
  void pace();

  ExecutiveParams params_;
  std::unique_ptr<Simulator> simulator_;
  std::unique_ptr<Pilot> pilot_;
  double period_;
  unsigned long ticks_{0};
  long long wall_start_ns_{-1};
  unsigned long late_ticks_{0};
};

}  // namespace agi
