#pragma once
// `agi betaflight CONFIG --pty PATH | --serial DEV`: the simulated vehicle with the genuine Betaflight firmware
// (its SITL build, executive/links/betaflight_sitl.hpp) as its flight controller, behind a serial line to a host.
// The host's pipeline writes either
//   input sbus:     25-byte SBUS frames (the `sbus` bridge) as a receiver would hand them to a flight controller's
//                   UART at 100000 baud 8E2, or
//   input offboard: 43-byte offboard packets (the `offboard` bridge) into a radio serial modem at 115200 baud;
//                   the radio link between the modems is modelled here (modules/bridges/radio_link_model.hpp:
//                   serialisation, delay, jitter, loss bursts) and the onboard side (offboard_vehicle.hpp)
//                   turns the packets into the command Betaflight gets as RC, as the paper's offboard set-up does.
// What a real vehicle would be: the host sees a tty, nothing else; poses reach it as motion-capture datagrams.
//
// Per 1 ms step on wall-clock deadlines (BetaflightSitlLoop: Betaflight runs in wall-clock time only):
//   1. RX: the bytes the host wrote, released no faster than the line carries them (sbus: 100000 / 12 bytes a
//      second, the start, 8 data, parity and 2 stop bits; offboard: the radio model's own serialisation), cut into
//      frames by FixedFrameStream (garbage counted);
//   2. sbus: each frame's channels become the SITL's RC packet (rcPacketFromSbus, exactly the bytes' values); a
//      frame with the failsafe flag, or none for receiver_timeout, stops the RC stream as a receiver that lost its
//      signal does, and Betaflight's own receiver failsafe acts (configs/betaflight/sitl_settings.txt);
//      offboard: each packet goes through the radio model; the onboard side's command and arm state become RC
//      through the SITL mapping; its link-loss failsafe sends the disarmed RC (Betaflight stops the motors);
//   3. the loop steps the simulator and its sensors and trades packets with the SITL;
//   4. each motion-capture pose becomes one UDP datagram (mocap_sender.hpp) with the truth of that moment.
// The SITL starts in a private folder with the settings file applied and stops with this process (SIGINT/SIGTERM,
// or the parent's death: PR_SET_PDEATHSIG), every file removed. The exit report names the Betaflight build.
//
// CONFIG (YAML, unknown keys rejected; paths resolve against the file's folder):
//   quadrotor: ../../hardware/quads/kingfisher.yaml   # required
//   simulator: ../common/simulator_sitl.yaml          # section or file: dt 0.001, rotor model, ground; no
//                                                     # low_level_controller (Betaflight is it)
//   sensors: {...}                                    # the IMU Betaflight reads, the mocap the host gets
//   betaflight: {settings: ../betaflight/sitl_settings.txt, elf: "" (the build's, or $AGI_BETAFLIGHT_ELF),
//                fifo_priority: 0, loop_fifo_priority: 0, rc_period: 0.005, rate_max_dps: [1020, 1020, 520]}
//   input: {type: sbus, receiver_timeout: 0.1}
//        | {type: offboard, link: {radio link keys}, link_loss_timeout_s: 0.1}
//   mocap: {port: 45454}                              # UDP port on 127.0.0.1 (also --mocap-port); 0: none
//   start: {position: [0, 0, 0], yaw: 0}
//   progress_period: 2.0                              # [s]; 0: none
#include <string>
#include <vector>

namespace agi {

/// agi betaflight CONFIG (--pty PATH | --serial DEV) [--mocap-port P] [--duration S] [--quiet].
/// Exit codes: 0 after SIGINT/SIGTERM or --duration, 2 usage or configuration error, 1 a port or SITL error.
int runBetaflightCommand(const std::vector<std::string>& args);

}  // namespace agi
