#pragma once
// Our simulator closed around the genuine Betaflight SITL, in wall-clock time.
//
// Why: Betaflight runs in wall-clock time only (no lockstep), so the plant must too. Every tick of dt = the
// simulator's step (1 ms), on an absolute deadline (clock_nanosleep TIMER_ABSTIME on CLOCK_MONOTONIC):
//   1. take the newest motor packet (if any arrived) -> rotor-speed commands through the ESC curve of
//      betaflight::SitlMapping::rotorSpeeds (normalised output u: all <= 0 stopped, else
//      omega = omega_min + u (omega_max - omega_min)), handed to the simulator as the rotor thrusts of those
//      speeds (its pass-through low-level controller maps them back to speeds; Command::off when stopped);
//   2. step the simulator (rigid body, motors, rotors) and its sensor suite (an IMU at 1 kHz, no latency by
//      default: Betaflight's own gyro filters and loop delay are the flight controller's);
//   3. send the fdm packet built from the newest IMU sample and the simulator's attitude, velocity and position,
//      stamped with the simulator's time (exactly dt per step), or, by default, with one constant stamp (below);
//   4. every rc_period_s send the RC packet of the current command and arm switch (unless streaming is off).
// Timing (shared/reference/betaflight-sitl.md): the SITL's clock rate follows timestamp spacing over arrival
// spacing of fdm packets. On time, each packet is one step later than the last, in stamp and in wall time. When the
// loop wakes a whole step late or more (the machine stalled), it steps the simulator through every missed step at
// once (the simulator stays on wall time) but sends one fdm packet for them, stamped with the newest time: the
// stamp gap then equals the arrival gap and the firmware's clock keeps real speed instead of racing through a burst.
// That is not enough: the firmware's receiving thread itself handles packets in bursts, and each burst makes it run
// its clock fast until the next packet. By default (constant_fdm_timestamp) every packet has one stamp, which it
// reads as "no time passed" and then keeps its clock at exactly wall time; the simulator still steps 1 ms per
// packet on wall-clock deadlines. Measured per run: motor packets per second of wall time (the firmware's loop speed), late wake-ups, the worst
// lateness.
// run() blocks the calling thread for the duration (under SCHED_FIFO when fifo_priority > 0 and allowed).
#include <cstdint>
#include <functional>

#include "executive/links/betaflight_sitl.hpp"
#include "modules/bridges/betaflight_sitl_packets.hpp"
#include "modules/core/command.hpp"
#include "modules/sim/sensors/sensor_suite.hpp"
#include "modules/sim/simulator.hpp"

namespace agi {

struct BetaflightSitlLoopParams {
  double rc_period_s{0.005};  ///< RC packet every 5 ms (200 Hz: between SBUS's 7 ms and CRSF's 2-4 ms)
  SensorSuiteParams sensors{defaultSensors()};
  /// true (default): every fdm packet carries the same stamp (the simulator's time at the first run), which the
  /// firmware reads as "no time passed": it never rescales its clock and keeps wall time (measured 1.000).
  /// false: each packet is stamped with the simulator's time, dt apart, as a simulator would; measured here, bursts
  /// on the firmware's receiving side then run its clock 1.2-1.5x fast even with SCHED_FIFO on both sides and our
  /// sends within 3 ms of their deadlines (betaflight_sitl_test RunsAtRealSpeed prints both).
  bool constant_fdm_timestamp{true};
  /// > 0: run() puts its thread under SCHED_FIFO at this priority when allowed (and restores it afterwards).
  int fifo_priority{0};

  /// The IMU at 1 kHz without latency, seed 1; mocap, rotor-speed and battery models off (Betaflight reads none;
  /// a vehicle process turns mocap on for its host: each pose reaches on_step).
  static SensorSuiteParams defaultSensors();
};

struct BetaflightSitlLoopStats {
  long long steps{0};          ///< simulator steps
  long long fdm_sent{0};       ///< fdm packets sent
  long long rc_sent{0};
  long long motor_packets{0};  ///< motor packets received
  long long late_ticks{0};     ///< wake-ups one step or more after their deadline
  double max_lateness_s{0.0};  ///< worst wake-up lateness
  double wall_s{0.0};          ///< wall-clock duration of the runs
  bool realtime{false};        ///< the last run() ran under SCHED_FIFO
  /// Motor packets per second of wall time: the firmware's loop rate as we see it (0 before a run).
  double motorRate() const { return wall_s > 0.0 ? static_cast<double>(motor_packets) / wall_s : 0.0; }
};

/// What on_step sees after each simulator step.
struct BetaflightSitlLoopSample {
  double t;                               ///< simulator time [s]
  const QuadState& state;                 ///< ground truth
  const betaflight::MotorPacket& motors;  ///< the motor outputs acting in this step
  bool motors_received;                   ///< a new motor packet arrived before this step
  const Pose* pose;                       ///< a motion-capture pose measured in this step (sensors.mocap), or null
};

class BetaflightSitlLoop {
 public:
  /// Holds references: sitl (started) and sim outlive the loop. Throws ConfigError for bad sensor params or a
  /// simulator step other than 1 ms.
  BetaflightSitlLoop(BetaflightSitl& sitl, Simulator& sim, const betaflight::SitlMapping& mapping,
                     const BetaflightSitlLoopParams& params = {});

  /// The command sent as RC (collective thrust and body rates, or kNone / Command::off: throttle low).
  void setCommand(const Command& command) { command_ = command; }
  void setArmed(bool armed) { armed_ = armed; }
  /// Sends these channels as RC from now on instead of the mapped command (e.g. the channels of the SBUS frames a
  /// bridge wrote: rcPacketFromSbus); its stamp is replaced by the simulator's time. clearRcChannels() reverts.
  void setRcChannels(const betaflight::RcPacket& channels) {
    rc_channels_ = channels;
    rc_override_ = true;
  }
  void clearRcChannels() { rc_override_ = false; }
  /// Stops (false) or resumes the RC stream (receiver failsafe tests).
  void setRcStreaming(bool on) { rc_streaming_ = on; }
  /// Sends the RC packet after this step instead of at the next rc_period slot (then every rc_period again):
  /// a receiver that forwards each frame as it arrives, so that the firmware sees the frames' own rate.
  void sendRcNow() { next_rc_t_ = -1e300; }

  /// Runs duration_s of wall-clock (and simulated) time, calling on_step after each simulator step (it may call
  /// the setters above). kFailed if the simulator failed (non-finite state), kInvalidInput if a command could not
  /// be sent as RC (a per-rotor thrust command); kOk otherwise.
  Status run(double duration_s, const std::function<void(const BetaflightSitlLoopSample&)>& on_step = {});

  const BetaflightSitlLoopStats& stats() const { return stats_; }
  void resetStats() { stats_ = {}; }
  const betaflight::MotorPacket& motors() const { return motors_; }
  const SensorSuite& sensors() const { return sensors_; }

 private:
  void applyMotors();
  Status sendRc();

  BetaflightSitl& sitl_;
  Simulator& sim_;
  const betaflight::SitlMapping& mapping_;
  BetaflightSitlLoopParams params_;
  SensorSuite sensors_;
  ImuSample imu_;
  Pose pose_;
  Command command_;
  bool armed_{false};
  bool rc_streaming_{true};
  bool rc_override_{false};
  betaflight::RcPacket rc_channels_;
  double next_rc_t_{0.0};
  double constant_stamp_{NAN};
  betaflight::MotorPacket motors_;
  BetaflightSitlLoopStats stats_;
};

}  // namespace agi
