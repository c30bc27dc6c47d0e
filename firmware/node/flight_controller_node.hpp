// The firmware's top level, what runs on the flight controller between the UART and the motors.
//
//   UART RX bytes --receive()--> FrameDecoder --> containers --> messages
//       OFF, ARM, ROTOR_*, BODY_RATE, EMERGENCY --> ControlCommand queue (fixed point already applied by decode)
//       SET_PARAM (only while OFF)               --> FirmwareParams field, validated, loop re-initialised
//       TIMESYNC request {tc1 = 0, ts1}           --> echo {tc1 = node time [ns], ts1} into the TX buffer
//   step(now_us, sensors), once per loop period (1 kHz):
//       one queued command --> LowLevelLoop::step --> LoopOutput (normalised motor commands u_i in [0, 1])
//       every feedback_divider-th period (1 kHz / 2 = 500 Hz): FEEDBACK frame into the TX buffer
//   TX buffer --pending()/consume() or drain()--> UART TX
//
// Commands: the node stamps every command message with its own increasing sequence number, so the loop's
// watchdog measures the time since the latest arrival in the node's clock (the sender's clock may start at 0,
// repeat or jump). Commands that arrive within one period are queued (capacity kCommandQueue); a command of the
// same mode as the newest queued one replaces it (only the latest set-point of a mode matters), so an
// OFF -> ARM -> ROTOR_THRUST burst is applied in order, one transition per period, and a host faster than the
// loop adds no latency. A full queue replaces its newest entry and counts it.
//
// FEEDBACK (protocol mode 255): gyro [rad/s] and accelerometer [m/s^2] of the period's IMU sample (body frame);
// rotor speeds [rad/s] from eRPM (rotor type 2) or, without valid eRPM, the normalised motor commands (type 1);
// quaternion: identity (1, 0, 0, 0), since this firmware runs no attitude estimator (the host's EKF estimates
// attitude); battery voltage [V] and current [A] as given to step(); control mode per command_map.hpp.
// Message time = node time [ns] of the IMU sample it carries (NodeInputs::imu_time_us), else now_us * 1000.
//
// TX: whole frames or nothing (TxBuffer); a frame that does not fit is dropped and counted in tx_full, never
// blocking the loop. Every function is noexcept, allocation-free; receive() and step() run in one context.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware/control/firmware_params.hpp"
#include "firmware/control/low_level_loop.hpp"
#include "firmware/node/param_ids.hpp"
#include "firmware/node/tx_buffer.hpp"
#include "firmware/protocol/container.hpp"
#include "firmware/protocol/frame_decoder.hpp"

namespace agi::firmware::node {

inline constexpr std::size_t kTxCapacity = 1024;  // > 10 feedback frames (96 B each)
inline constexpr std::size_t kCommandQueue = 4;

struct NodeParams {
  std::uint32_t feedback_divider{2};  ///< feedback every n-th loop period: 1 kHz / 2 = 500 Hz
};

/// What the board (or the simulator) measured this period.
struct NodeInputs {
  control::ImuSample imu{};
  /// When the IMU sample was taken, node time [us] (a driver's data-ready stamp), if the board knows it. The
  /// FEEDBACK message is stamped with it, so that the host fuses the sample at the time it was measured rather
  /// than at the (later) period that forwards it; unknown: the period's now_us.
  std::uint64_t imu_time_us{0};
  bool imu_time_known{false};
  control::RotorSpeeds rpm{};      ///< mechanical [rad/s], from eRPM / pole pairs
  float battery_voltage_v{0.0F};
  float battery_current_a{0.0F};
};

struct NodeCounters {
  std::uint32_t frames_in = 0;          ///< good containers received
  std::uint32_t messages_in = 0;
  std::uint32_t commands_in = 0;        ///< command messages queued
  std::uint32_t commands_replaced = 0;  ///< queued commands replaced before they were applied
  std::uint32_t refusals = 0;           ///< periods in which the loop refused a command
  std::uint32_t set_param_ok = 0;
  std::uint32_t set_param_refused = 0;
  std::uint32_t timesync_echoes = 0;
  std::uint32_t unsupported = 0;        ///< ATTITUDE, VELOCITY, FEEDBACK, TIMESYNC echoes sent to us
  std::uint32_t timeouts = 0;           ///< entries into FAILSAFE (command watchdog)
  std::uint32_t frames_out = 0;
  std::uint32_t feedback_out = 0;
  std::uint32_t bytes_out = 0;          ///< bytes appended to the TX buffer
  std::uint32_t tx_full = 0;            ///< frames dropped because the TX buffer was full
  std::uint32_t encode_errors = 0;      ///< frames that could not be encoded (non-finite values)
  std::uint32_t loop_steps = 0;
};

class FlightControllerNode {
 public:
  /// Validates both parameter sets and starts in OFF with empty buffers. On error the node stays uninitialised
  /// (step() commands zero).
  control::ParamCheck init(const control::FirmwareParams& firmware, const NodeParams& node) noexcept;

  /// UART RX: any chunking, any garbage. `now_us` is the node's clock (for TIMESYNC echoes).
  void receive(std::span<const std::uint8_t> bytes, std::uint64_t now_us) noexcept;

  /// One loop period.
  control::LoopOutput step(std::uint64_t now_us, const NodeInputs& in) noexcept;

  /// UART TX: the oldest contiguous pending bytes, then consume() what was sent; or drain() into a buffer.
  [[nodiscard]] std::span<const std::uint8_t> tx_pending() const noexcept { return tx_.pending(); }
  void tx_consume(std::size_t n) noexcept { tx_.consume(n); }
  std::size_t tx_drain(std::span<std::uint8_t> out) noexcept { return tx_.drain(out); }
  [[nodiscard]] std::size_t tx_size() const noexcept { return tx_.size(); }

  [[nodiscard]] const NodeCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const protocol::FrameDecoderCounters& decoder_counters() const noexcept {
    return decoder_.counters();
  }
  [[nodiscard]] control::Mode mode() const noexcept { return loop_.mode(); }
  [[nodiscard]] const control::FirmwareParams& params() const noexcept { return loop_.params(); }
  [[nodiscard]] SetParamStatus last_set_param() const noexcept { return last_set_param_; }

 private:
  void handle(const protocol::Message& message, std::uint64_t now_us) noexcept;
  void queue_command(const control::ControlCommand& cmd) noexcept;
  void apply_set_param(std::uint16_t id, float value) noexcept;
  void send(const protocol::Message& message) noexcept;
  void send_feedback(std::uint64_t now_us, const NodeInputs& in, const control::LoopOutput& out) noexcept;

  control::LowLevelLoop loop_{};
  NodeParams params_{};
  protocol::FrameDecoder decoder_{};
  TxBuffer<kTxCapacity> tx_{};
  std::array<control::ControlCommand, kCommandQueue> queue_{};
  std::size_t queue_size_ = 0;
  std::uint64_t command_sequence_ = 0;
  std::uint32_t feedback_phase_ = 0;
  control::Mode last_mode_{control::Mode::kOff};
  SetParamStatus last_set_param_{SetParamStatus::kOk};
  NodeCounters counters_{};
  bool initialised_ = false;
};

}  // namespace agi::firmware::node
