#pragma once
// Offboard bridge to a real radio: each command as one 43-byte offboard packet (offboard_packet.hpp) handed to a
// ByteSink, the ground radio modem's serial port (115200 baud). The radio link and the vehicle side are then
// outside this process (in simulation: `agi betaflight` with `input: offboard` models the link and the onboard
// side). The in-process OffboardBridge (offboard_bridge.hpp) models both instead when there is no port.
//
// Arming as OffboardBridge: a command is sent armed unless it is Command::off or kNone; sendFailsafe(t) sends a
// disarmed packet. kOk (queued), kNotReady (the sink refused it: dropped, the next is newer), kInvalidInput (a
// command that cannot be encoded). No allocation, no exceptions: real-time safe.
//
// YAML (`type: offboard` in a flight with a `vehicle:` line): period: 0.01 [s] (100 Hz, as the radio carries it);
// the in-process bridge's link keys belong to the vehicle process then and are refused here.
#include <array>
#include <cstdint>

#include "modules/bridges/bridge.hpp"
#include "modules/bridges/byte_sink.hpp"
#include "modules/bridges/offboard_packet.hpp"

namespace agi {

class OffboardSerialBridge final : public Bridge {
 public:
  /// Holds a reference to sink. mass [kg] > 0 of the model the controllers use (the packet carries thrust / mass).
  /// period_s > 0: at most one packet per period (the newest command; sends in between are held, kOk), so that
  /// the radio is not fed faster than it carries (a 43-byte packet takes 3.7 ms at 115200 baud); 0: every send.
  /// Throws ConfigError for a mass <= 0 or a period outside [0, 0.1] s.
  OffboardSerialBridge(ByteSink& sink, double mass, double period_s = 0.0);

  Status send(const Command& command) noexcept override;
  Status sendFailsafe(double t) noexcept override;
  const char* name() const override { return "offboard"; }

  unsigned long written() const { return written_; }
  unsigned long refused() const { return refused_; }
  unsigned long held() const { return held_; }

 private:
  Status transmit(const Command& command, bool arm);

  ByteSink& sink_;
  double mass_;
  double period_s_;
  double last_write_t_{-1e300};
  unsigned long held_{0};
  std::array<std::uint8_t, offboard::kPacketSize> bytes_{};
  unsigned long written_{0};
  unsigned long refused_{0};
};

}  // namespace agi
