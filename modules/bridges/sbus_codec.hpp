#pragma once
// SBUS frames and the channel map of the Agilicious SBUS bridge (facts: shared/reference/low-level-protocols.md,
// section 3; written from the documented layout, no other program's code).
//
// Frame, 25 bytes:
//   [0]      0x0F start byte
//   [1..22]  sixteen 11-bit channels (raw 0..2047), packed LSB first: bit b of channel k is bit (11 k + b) of the
//            176-bit field that starts at byte 1, bit 0 (byte1 = ch0[7:0], byte2 = ch0[10:8] | ch1[4:0] << 3, ...)
//   [23]     flags: bit0 digital channel 17, bit1 digital channel 18, bit2 frame lost, bit3 failsafe
//   [24]     0x00 end byte (SBUS2's other end bytes are rejected: kBadEnd)
// The failsafe bit means failsafe; frame lost alone means the receiver repeated an old frame.
//
// Raw value -> what Betaflight reads [us]: us = 5 raw / 8 + 880 in integer arithmetic (173 -> 988, 192 -> 1000,
// 992 -> 1500, 1792 -> 2000, 1812 -> 2012); its inverse on the 1000..2000 us grid: raw = 8 (us - 880) / 5.
//
// Channel map of a collective-thrust-and-body-rate command (the Agilicious SBUS bridge; Betaflight in acro mode
// with linear rate curves at the same maxima, channel map `map TAER1234` on a real board):
//   ch0 throttle   raw = 192 + 1600 x, x = (omega(T / 4) - omega_min) / (omega_max - omega_min) in [0, 1]: the
//                  quadrotor's thrust map inverted (T collective thrust [N], omega [rad/s] rotor speed)
//   ch1 roll       raw = 992 + 800 wx / rate_max_x        (body FLU, wx [rad/s], rate_max [rad/s])
//   ch2 pitch      raw = 992 + 800 wy / rate_max_y
//   ch3 yaw        raw = 992 - 800 wz / rate_max_z        (Betaflight's yaw right = clockwise = our -wz)
//   ch4 arm        1792 armed, 192 disarmed
//   ch5            1792 (as the Agilicious bridge sends it; no function assigned here)
//   ch6..15        192
// Every channel is rounded to the nearest raw value and clamped to 192..1792 (1000..2000 us), so a rate beyond
// rate_max is flown at rate_max. Resolution: 1 raw = 0.625 us = rate_max / 800 (1.3 deg/s at 1020 deg/s).
// Maximum rates: 1020/1020/520 deg/s by default, not the Agilicious 1022/1022/524: Betaflight's linear (ACTUAL)
// curve takes its maximum in steps of 10 deg/s, so 1022 cannot be configured; the encoder's scale must be what the
// firmware flies (configs/betaflight/sitl_settings.txt), or every rate command is off by the ratio (0.8 % on yaw).
// They are the same numbers as betaflight::SitlMappingParams' (tests/bridges/sbus_test.cpp checks it).
// Everything here is pure: no allocation, no exceptions after construction (real-time safe).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "modules/core/command.hpp"
#include "modules/core/math.hpp"
#include "modules/core/quadrotor.hpp"
#include "modules/core/status.hpp"

namespace agi::sbus {

inline constexpr std::size_t kFrameSize = 25;
inline constexpr std::uint8_t kStartByte = 0x0F;
inline constexpr std::uint8_t kEndByte = 0x00;
inline constexpr int kChannelCount = 16;
inline constexpr std::uint16_t kRawMax = 2047;     ///< 11 bits
inline constexpr std::uint16_t kRawLow = 192;      ///< 1000 us in Betaflight
inline constexpr std::uint16_t kRawCenter = 992;   ///< 1500 us
inline constexpr std::uint16_t kRawHigh = 1792;    ///< 2000 us
inline constexpr std::uint8_t kFlagCh17 = 0x01;
inline constexpr std::uint8_t kFlagCh18 = 0x02;
inline constexpr std::uint8_t kFlagFrameLost = 0x04;
inline constexpr std::uint8_t kFlagFailsafe = 0x08;

inline constexpr int kThrottleChannel = 0;
inline constexpr int kRollChannel = 1;
inline constexpr int kPitchChannel = 2;
inline constexpr int kYawChannel = 3;
inline constexpr int kArmChannel = 4;
inline constexpr int kAux2Channel = 5;

struct Frame {
  std::array<std::uint16_t, kChannelCount> channels{};  ///< raw, 0..2047
  bool ch17{false};
  bool ch18{false};
  bool frame_lost{false};
  bool failsafe{false};
};

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kShort,     ///< fewer than 25 bytes
  kBadStart,  ///< byte 0 is not 0x0F
  kBadEnd,    ///< byte 24 is not 0x00
};
const char* toString(DecodeStatus s);

/// Writes the frame into out[0..25). kInvalidInput (nothing written) if out is shorter or a channel exceeds 2047.
Status encode(const Frame& frame, std::span<std::uint8_t> out);
/// Reads a frame from in[0..25) (longer input: the rest is ignored); *frame is untouched unless kOk.
DecodeStatus decode(std::span<const std::uint8_t> in, Frame* frame);

/// What Betaflight reads from a raw value [us]: 5 raw / 8 + 880, integer arithmetic.
constexpr int betaflightUs(std::uint16_t raw) { return 5 * static_cast<int>(raw) / 8 + 880; }
/// The raw value Betaflight reads as us (us within 1000..2000 maps onto 192..1792; nearest raw value).
std::uint16_t rawFromUs(double us);

/// The pilot's "armed on the ground" command (four equal rotor thrusts > 0): over RC, armed with throttle low.
bool isArmedIdle(const Command& command);

struct ChannelMapParams {
  Vector3 rate_max_dps{1020.0, 1020.0, 520.0};  ///< full-stick body rates [deg/s] x, y, z (header comment)
};

/// Command -> the sixteen raw channels (map in the header comment), for one quadrotor's thrust map.
class ChannelMap {
 public:
  /// Throws ConfigError for rate maxima that are not finite and > 0, or a model without a thrust map.
  ChannelMap(const QuadrotorModel& model, const ChannelMapParams& params = {});

  /// A kCollectiveThrustBodyRates command, or Command::off / kNone (throttle low, sticks centred), with the arm
  /// channel; kInvalidInput (frame untouched) for a non-finite command or per-rotor thrusts other than off and the
  /// armed idle (isArmedIdle: throttle low).
  Status channels(const Command& command, bool armed, Frame* frame) const;
  /// ch0 for a collective thrust [N] (unrounded, clamped to 192..1792).
  double throttleRaw(double collective_thrust) const;
  /// ch1..3 for a body rate [rad/s] about our body axis 0 x, 1 y, 2 z (unrounded, unclamped).
  double rateRaw(int axis, double rate) const;
  const ChannelMapParams& params() const { return params_; }

 private:
  QuadrotorModel model_;
  ChannelMapParams params_;
};

}  // namespace agi::sbus
