#pragma once
// Serial bridge: the pipeline's Command as the Agilicious serial protocol's messages (firmware/protocol,
// low-level-protocols.md section 4), framed and handed to a ByteSink; pure encode/decode, no I/O.
//
// Command -> message (one frame per tick; message time = host CLOCK_MONOTONIC [ns] when encoded):
//   rotor thrusts f_1..f_4 [N]                 -> ROTOR_THRUST, 4 x i16 at 327.67 N full scale
//   collective thrust [N] + body rates [rad/s] -> BODY_RATE, 3 x i16 rates at 32.767 rad/s, i16 thrust at 327.67 N
//   `command: auto` follows the Command's mode; `rotor_thrust` refuses body-rate commands (no mixer here);
//   `body_rate` sends rotor-thrust commands as BODY_RATE(sum f_i, zero rates) (the pilot's idle command on the
//   ground is the only rotor-thrust command a body-rate pipeline sends).
// Arming, as the Agilicious host does it:
//   the pilot's OFF command (rotor thrusts all exactly 0)            -> OFF
//   any other command while the feedback's control mode is below 3   -> ARM (until the FC reports armed)
//   any other command once the control mode is 3..9 (ARM or a flight mode) -> the command's message
//   sendFailsafe()                                                  -> EMERGENCY, latched until the next OFF
//   (the FC latches EMERGENCY and its own failsafe until OFF: after one the host sends OFF before it arms again)
// Time sync: every 1/timesync_rate_hz a TIMESYNC request {tc1 = 0, ts1 = host ns} goes out as a frame of its own;
// the flight controller's echo is read by SerialFeedbackDecoder (serial_feedback.hpp) on the link's side.
//
// YAML (a pipeline's `bridge:`):
//   type: serial
//   command: auto              # auto | rotor_thrust | body_rate
//   timesync_rate_hz: 10       # [Hz] TIMESYNC requests, (0, 1000]
// The port, baud and link timeout belong to the flight's `vehicle:` section (executive/links/serial_link.hpp).
#include <array>
#include <cstdint>

#include "firmware/protocol/container.hpp"
#include "firmware/protocol/timesync.hpp"
#include "modules/bridges/bridge.hpp"
#include "modules/bridges/byte_sink.hpp"
#include "modules/bridges/serial_vehicle_status.hpp"
#include "modules/core/params.hpp"

namespace agi {

/// CLOCK_MONOTONIC [ns]; tests inject their own.
using HostClockFn = std::int64_t (*)() noexcept;
std::int64_t hostMonotonicNs() noexcept;

struct SerialBridgeParams {
  enum class CommandKind : std::uint8_t { kAuto, kRotorThrust, kBodyRate };
  CommandKind command{CommandKind::kAuto};
  double timesync_rate_hz{10.0};

  static SerialBridgeParams fromParams(const ParamNode& node);
};

/// What the host side of the arming sequence is doing.
enum class SerialArming : std::uint8_t { kOff, kArming, kArmed, kEmergency };
const char* toString(SerialArming a);

struct SerialBridgeCounters {
  std::uint64_t frames{0};           ///< frames handed to the sink and accepted
  std::uint64_t bytes{0};            ///< their bytes
  std::uint64_t refused_by_sink{0};  ///< frames the sink refused (full)
  std::uint64_t timesync_requests{0};
  std::uint64_t off{0}, arm{0}, commands{0}, emergency{0};  ///< frames by kind
};

class SerialBridge final : public Bridge {
 public:
  /// `status` (may be null: then the FC never reports armed) is written by the link each tick.
  SerialBridge(const SerialBridgeParams& params, ByteSink& sink, const SerialVehicleStatus* status,
               HostClockFn clock = &hostMonotonicNs);

  Status send(const Command& command) noexcept override;
  Status sendFailsafe(double t) noexcept override;
  const char* name() const override { return "serial"; }

  SerialArming arming() const { return arming_; }
  const SerialBridgeCounters& counters() const { return counters_; }

  /// The message a command becomes (no arming logic), for tests and the link's pre-built frames.
  /// kInvalidInput for a command the configured kind cannot carry or a non-finite value.
  static Status encodeCommand(const Command& command, SerialBridgeParams::CommandKind kind, std::uint64_t time_ns,
                              firmware::protocol::Message* out);
  /// One message framed (delimiters, padding) into `out`; returns the frame's size, 0 on failure.
  static std::size_t frame(const firmware::protocol::Message& message,
                           std::array<std::uint8_t, firmware::protocol::kMaxFrameSize>* out);

 private:
  Status emit(const firmware::protocol::Message& message, std::uint64_t command_id);
  void maybeTimeSync(std::int64_t now_ns);

  SerialBridgeParams params_;
  ByteSink& sink_;
  const SerialVehicleStatus* status_;
  HostClockFn clock_;
  std::int64_t timesync_period_ns_;
  std::int64_t last_timesync_ns_{0};
  bool timesync_sent_{false};
  SerialArming arming_{SerialArming::kOff};
  std::array<std::uint8_t, firmware::protocol::kMaxFrameSize> buffer_{};
  SerialBridgeCounters counters_;
};

}  // namespace agi
