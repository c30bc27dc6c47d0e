#pragma once
// The paper's load-cell latency experiment (Agilicious, "Control Latency": a collective-thrust step, force against
// time) run through a flight's own path to the rotors: the same vehicle process, serial line or pty, bridge and
// flight controller as the flight (its `vehicle:` and `pipeline.bridge:` sections), with the vehicle held on the
// stand (`--stand`: the vehicle process makes it too heavy to lift, as bench/system/latency_stand does in
// process). Nothing is configured in: the delay is what the bytes, the firmware (ours or Betaflight's), the radio
// model and the motors make of the step.
//
// Sequence on the host (a plain thread at the flight's tick rate; set-up code, not real-time):
//   disarmed `disarmed_s` (Command::off; Betaflight wants a live receiver with the arm switch low first),
//   armed at idle `armed_s` (the pilot's armed idle, four rotors at thrust_min), collective idle `idle_s`, then a
//   step to `step_n` for `record_after_s`, then disarmed again. The command is per-rotor thrusts for a serial
//   bridge (our firmware's ROTOR_THRUST mode), collective thrust with zero body rates otherwise (SBUS, offboard).
// The load cell is the vehicle's truth: each motion-capture datagram carries the rotor thrusts at its sending
// moment, mapped to host time (executive/flight/vehicle_source.hpp). The host's time of the step is when its
// bridge wrote the first step command; the fit (rt_tools/latency_fit.hpp, rotor-speed shape) gives the dead time
// from that moment to the rotors' response, and the motor's time constant.
#include <string>

#include "rt_tools/latency_fit.hpp"

namespace agi {

struct PathStandParams {
  double idle_n{2.0};         ///< collective before the step [N]
  double step_n{12.0};        ///< collective after it [N]
  double disarmed_s{1.5};
  double armed_s{0.5};
  double idle_s{0.5};
  double record_before_s{0.2};
  double record_after_s{0.6};
};

struct PathStandResult {
  std::string config;
  LatencyFit fit;
  std::size_t samples{0};
  std::string flight_controller;  ///< as the vehicle process names it
};

/// Runs the stand through `config`'s vehicle and bridge; logs go to log_dir. Throws ConfigError for a configuration
/// without a `vehicle:` section, std::runtime_error when the vehicle or the fit fails (naming what).
PathStandResult runPathLatencyStand(const std::string& config, const std::string& log_dir,
                                    const PathStandParams& params = {});

}  // namespace agi
