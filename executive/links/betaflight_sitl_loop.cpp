// Our simulator against the Betaflight SITL in wall-clock time (see the header).
#include "executive/links/betaflight_sitl_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cmath>

#include "modules/core/params.hpp"

namespace agi {
namespace {

constexpr std::int64_t kNsPerS = 1000000000;

std::int64_t nowNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void sleepUntil(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerS);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

SensorSuiteParams BetaflightSitlLoopParams::defaultSensors() {
  SensorSuiteParams p;
  p.imu.rate = 1000.0;
  p.imu.latency = 0.0;
  p.mocap.enabled = false;
  p.rotor_speed.enabled = false;
  p.battery.enabled = false;
  return p;
}

BetaflightSitlLoop::BetaflightSitlLoop(BetaflightSitl& sitl, Simulator& sim, const betaflight::SitlMapping& mapping,
                                       const BetaflightSitlLoopParams& params)
    : sitl_(sitl), sim_(sim), mapping_(mapping), params_(params), sensors_(params.sensors, sim.params().dt) {
  if (std::abs(sim.params().dt - 0.001) > 1e-12) {
    throw ConfigError("betaflight SITL loop: the simulator must step 1 ms (the firmware's 1 kHz loop), got " +
                      std::to_string(sim.params().dt));
  }
  if (!(params.rc_period_s >= 0.001 && params.rc_period_s <= 0.05)) {
    throw ConfigError("betaflight SITL loop: rc_period_s must be within [0.001, 0.05] s");
  }
  sensors_.reset();
  imu_ = sim.imu();
  imu_.t = sim.time();
}

void BetaflightSitlLoop::applyMotors() {
  const Vector4 speeds = mapping_.rotorSpeeds(motors_);
  if ((speeds.array() <= 0.0).all()) {
    sim_.setCommand(Command::off(sim_.time()));
    return;
  }
  const QuadrotorModel& m = sim_.model();
  Vector4 thrusts;
  for (int i = 0; i < 4; ++i) thrusts(i) = m.thrustFromSpeed(speeds(i));
  sim_.setCommand(Command::rotorThrusts(sim_.time(), thrusts));
}

Status BetaflightSitlLoop::sendRc() {
  betaflight::RcPacket rc = rc_channels_;
  rc.timestamp = sim_.time();
  if (!rc_override_) {
    const Status s = mapping_.rc(sim_.time(), command_, armed_, &rc);
    if (s != Status::kOk) return s;
  }
  if (sitl_.sendRc(rc) == Status::kOk) ++stats_.rc_sent;
  return Status::kOk;
}

Status BetaflightSitlLoop::run(double duration_s,
                               const std::function<void(const BetaflightSitlLoopSample&)>& on_step) {
  // SCHED_FIFO for the run when asked and allowed; the thread's policy is restored afterwards.
  int old_policy = SCHED_OTHER;
  sched_param old_param{};
  pthread_getschedparam(pthread_self(), &old_policy, &old_param);
  stats_.realtime = false;
  if (params_.fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = params_.fifo_priority;
    stats_.realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  }
  const std::int64_t step_ns = 1000000;
  const long long total = std::llround(duration_s / 0.001);
  Status result = Status::kOk;
  const std::int64_t start = nowNs();
  std::int64_t deadline = start;
  if (std::isnan(constant_stamp_)) constant_stamp_ = sim_.time();
  auto stamp = [&] { return params_.constant_fdm_timestamp ? constant_stamp_ : sim_.time(); };
  // First packets at once: the firmware has a state before the first step.
  sitl_.sendFdm(mapping_.fdm(stamp(), imu_, sim_.state()));
  ++stats_.fdm_sent;
  next_rc_t_ = sim_.time();
  long long done = 0;
  while (done < total) {
    deadline += step_ns;
    sleepUntil(deadline);
    const std::int64_t late = nowNs() - deadline;
    stats_.max_lateness_s = std::max(stats_.max_lateness_s, static_cast<double>(late) * 1e-9);
    long long steps = 1;
    if (late >= step_ns) {
      ++stats_.late_ticks;
      steps += late / step_ns;  // catch up with wall time; one fdm packet for all of them
      deadline += (steps - 1) * step_ns;
    }
    steps = std::min(steps, total - done);

    const int received = sitl_.receiveMotors(&motors_);
    stats_.motor_packets += received;
    applyMotors();
    for (long long i = 0; i < steps; ++i) {
      if (sim_.step() == Status::kFailed) result = Status::kFailed;
      sensors_.step(sim_);
      bool have_pose = false;
      sensors_.drain(SensorSink{[&](const ImuSample& m) { imu_ = m; },
                                [&](const Pose& m) {
                                  pose_ = m;
                                  have_pose = true;
                                },
                                [](const RotorSpeedSample&) {}, [](const BatterySample&) {}});
      ++stats_.steps;
      if (on_step) {
        on_step(BetaflightSitlLoopSample{sim_.time(), sim_.state(), motors_, received > 0 && i == 0,
                                         have_pose ? &pose_ : nullptr});
      }
      if (result == Status::kFailed) break;
    }
    done += steps;
    if (result == Status::kFailed) break;
    if (sitl_.sendFdm(mapping_.fdm(stamp(), imu_, sim_.state())) == Status::kOk) ++stats_.fdm_sent;
    if (rc_streaming_ && sim_.time() + 1e-9 >= next_rc_t_) {
      const Status s = sendRc();
      if (s != Status::kOk) result = s;
      next_rc_t_ += params_.rc_period_s;
      if (next_rc_t_ < sim_.time()) next_rc_t_ = sim_.time() + params_.rc_period_s;  // after a stall: no burst
    }
    if (!rc_streaming_) next_rc_t_ = sim_.time();  // resumes at once
  }
  stats_.wall_s += static_cast<double>(nowNs() - start) * 1e-9;
  if (stats_.realtime) pthread_setschedparam(pthread_self(), old_policy, &old_param);
  return result;
}

}  // namespace agi
