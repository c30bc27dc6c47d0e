#pragma once
// SBUS bridge: a collective-thrust-and-body-rate Command as one 25-byte SBUS frame (sbus_codec.hpp: frame and
// channel map) handed to a ByteSink each send(); the port behind the sink (executive/links) puts it on the wire.
//
// Arming: a kCollectiveThrustBodyRates command is sent armed (ch4 1792), and so is the pilot's armed idle (four
// equal rotor thrusts: throttle low), which gives Betaflight the arm switch with the throttle low that it wants
// before it arms; Command::off or a kNone command disarmed (ch4 192, throttle low). sendFailsafe() sends the disarmed frame, so the flight controller stops its motors at
// once (the frame's failsafe bit is left to receivers: with it set, Betaflight would ignore the channels and only
// disarm after its own failsafe delay). Per-rotor thrust commands are kInvalidInput: Betaflight takes none over RC.
//
// The line: 100000 baud, 8 data bits, even parity, 2 stop bits, inverted (idle low). termios has no inversion:
// a real line needs an inverter (one transistor, or the receiver's uninverted pad), or a UART with an RX/TX
// inversion bit where the SoC has one (STM32 USART's TXINV/RXINV; Betaflight sets it itself with
// `serialrx_inverted`); executive/links/sbus_port.hpp sets up the rest. Betaflight reads the Agilicious channel
// order with `map TAER1234` (throttle on ch0).
//
// The SITL takes RC as microseconds in AETR order over UDP: rcPacket() converts a frame (Betaflight's raw -> us
// map, TAER -> AETR) so that a test can fly the genuine firmware with exactly the bytes this bridge writes.
//
// YAML (`type: sbus`): rate_max_dps: [x, y, z] (optional, default 1020, 1020, 520 deg/s: sbus_codec.hpp says why),
// frame_period: 0.007 [s] (a frame every 7 ms, as a receiver in its fast mode sends them; 0.003 is the line's
// limit at 100000 baud 8E2; 0 in tests: every send).
// Targets: a ByteSink (required) and the quadrotor model (its thrust map: BridgeTargets::quadrotor, else the
// simulator's).
#include <array>
#include <cstdint>

#include "modules/bridges/betaflight_sitl_packets.hpp"
#include "modules/bridges/bridge.hpp"
#include "modules/bridges/byte_sink.hpp"
#include "modules/bridges/sbus_codec.hpp"

namespace agi {

/// The SITL's RC packet (stamped t [s]) with the channels of an SBUS frame: us = 5 raw / 8 + 880, reordered from
/// TAER (throttle, roll, pitch, yaw, aux...) to AETR (roll, pitch, throttle, yaw, aux...).
betaflight::RcPacket rcPacketFromSbus(const sbus::Frame& frame, double t);

class SbusBridge final : public Bridge {
 public:
  /// Holds a reference to sink (outlives the bridge). frame_period_s > 0: at most one frame per period (the
  /// newest command; sends in between are held, kOk); 0: a frame per send. Throws ConfigError as sbus::ChannelMap
  /// does, or for a period outside [0, 0.1] s.
  SbusBridge(ByteSink& sink, const QuadrotorModel& model, const sbus::ChannelMapParams& params = {},
             double frame_period_s = 0.0);

  /// Encodes and writes one frame. kInvalidInput for a command the map refuses (nothing written); kNotReady when
  /// the sink refused the frame (dropped; the next command is newer); kOk otherwise.
  Status send(const Command& command) noexcept override;
  /// The disarmed frame (throttle low, sticks centred, ch4 192).
  Status sendFailsafe(double t) noexcept override;
  const char* name() const override { return "sbus"; }

  /// The last frame encoded (written or refused by the sink).
  const sbus::Frame& lastFrame() const { return frame_; }
  unsigned long written() const { return written_; }
  unsigned long refused() const { return refused_; }
  /// Sends that fell between two frame slots (not written: the next slot carries a newer command).
  unsigned long held() const { return held_; }
  const sbus::ChannelMap& map() const { return map_; }

 private:
  Status write(double t, std::uint64_t command_id);

  ByteSink& sink_;
  sbus::ChannelMap map_;
  sbus::Frame frame_;
  std::array<std::uint8_t, sbus::kFrameSize> bytes_{};
  double frame_period_s_;
  double last_write_t_{-1e300};
  unsigned long written_{0};
  unsigned long refused_{0};
  unsigned long held_{0};
};

}  // namespace agi
