// SBUS frames and the Agilicious channel map (see the header).
#include "modules/bridges/sbus_codec.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "modules/core/params.hpp"

namespace agi::sbus {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr std::size_t kFlagsByte = 23;
constexpr std::size_t kEndIndex = 24;

std::uint16_t rawChannel(double raw) {
  return static_cast<std::uint16_t>(std::lround(std::clamp(raw, double{kRawLow}, double{kRawHigh})));
}

}  // namespace

bool isArmedIdle(const Command& command) {
  return command.mode == CommandMode::kRotorThrusts && command.thrusts.allFinite() && command.thrusts(0) > 0.0 &&
         (command.thrusts.array() == command.thrusts(0)).all();
}

const char* toString(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kShort: return "short";
    case DecodeStatus::kBadStart: return "bad_start";
    case DecodeStatus::kBadEnd: return "bad_end";
  }
  return "unknown";
}

Status encode(const Frame& frame, std::span<std::uint8_t> out) {
  if (out.size() < kFrameSize) return Status::kInvalidInput;
  for (std::uint16_t c : frame.channels) {
    if (c > kRawMax) return Status::kInvalidInput;
  }
  std::fill(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(kFrameSize), std::uint8_t{0});
  out[0] = kStartByte;
  // Bit b of channel k is bit (11 k + b) of the field starting at byte 1.
  for (int k = 0; k < kChannelCount; ++k) {
    const unsigned value = frame.channels[static_cast<std::size_t>(k)];
    for (int b = 0; b < 11; ++b) {
      if (((value >> b) & 1U) == 0U) continue;
      const int bit = 11 * k + b;
      out[1 + static_cast<std::size_t>(bit / 8)] |= static_cast<std::uint8_t>(1U << (bit % 8));
    }
  }
  out[kFlagsByte] = static_cast<std::uint8_t>((frame.ch17 ? kFlagCh17 : 0) | (frame.ch18 ? kFlagCh18 : 0) |
                                              (frame.frame_lost ? kFlagFrameLost : 0) |
                                              (frame.failsafe ? kFlagFailsafe : 0));
  out[kEndIndex] = kEndByte;
  return Status::kOk;
}

DecodeStatus decode(std::span<const std::uint8_t> in, Frame* frame) {
  if (in.size() < kFrameSize) return DecodeStatus::kShort;
  if (in[0] != kStartByte) return DecodeStatus::kBadStart;
  if (in[kEndIndex] != kEndByte) return DecodeStatus::kBadEnd;
  Frame f;
  for (int k = 0; k < kChannelCount; ++k) {
    unsigned value = 0;
    for (int b = 0; b < 11; ++b) {
      const int bit = 11 * k + b;
      if (((in[1 + static_cast<std::size_t>(bit / 8)] >> (bit % 8)) & 1U) != 0U) value |= 1U << b;
    }
    f.channels[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>(value);
  }
  const std::uint8_t flags = in[kFlagsByte];
  f.ch17 = (flags & kFlagCh17) != 0;
  f.ch18 = (flags & kFlagCh18) != 0;
  f.frame_lost = (flags & kFlagFrameLost) != 0;
  f.failsafe = (flags & kFlagFailsafe) != 0;
  if (frame != nullptr) *frame = f;
  return DecodeStatus::kOk;
}

std::uint16_t rawFromUs(double us) { return rawChannel(8.0 * (us - 880.0) / 5.0); }

ChannelMap::ChannelMap(const QuadrotorModel& model, const ChannelMapParams& params) : model_(model), params_(params) {
  for (int a = 0; a < 3; ++a) {
    if (!(std::isfinite(params.rate_max_dps(a)) && params.rate_max_dps(a) > 0.0)) {
      throw ConfigError("sbus channel map: rate_max_dps[" + std::to_string(a) + "] = " +
                        std::to_string(params.rate_max_dps(a)) + ": expected a finite value > 0 [deg/s]");
    }
  }
  if (!(model.rotor_speed_max > model.rotor_speed_min)) {
    throw ConfigError("sbus channel map: quadrotor '" + model.name +
                      "' has no rotor speed range (rotor_speed_max <= rotor_speed_min): no thrust map");
  }
}

double ChannelMap::throttleRaw(double collective_thrust) const {
  double x = 0.0;
  if (collective_thrust > 0.0) {
    const double omega = model_.speedFromThrust(0.25 * collective_thrust);
    x = (omega - model_.rotor_speed_min) / (model_.rotor_speed_max - model_.rotor_speed_min);
  }
  return kRawLow + std::clamp(x, 0.0, 1.0) * (kRawHigh - kRawLow);
}

double ChannelMap::rateRaw(int axis, double rate) const {
  const double s = rate * kRadToDeg / params_.rate_max_dps(axis);
  const double half = 0.5 * (kRawHigh - kRawLow);
  return axis == 2 ? kRawCenter - half * s : kRawCenter + half * s;
}

Status ChannelMap::channels(const Command& command, bool armed, Frame* frame) const {
  if (frame == nullptr) return Status::kInvalidInput;
  Frame f;
  f.channels.fill(kRawLow);
  f.channels[kRollChannel] = kRawCenter;
  f.channels[kPitchChannel] = kRawCenter;
  f.channels[kYawChannel] = kRawCenter;
  switch (command.mode) {
    case CommandMode::kCollectiveThrustBodyRates:
      if (!command.valid()) return Status::kInvalidInput;
      f.channels[kThrottleChannel] = rawChannel(throttleRaw(command.collective_thrust));
      f.channels[kRollChannel] = rawChannel(rateRaw(0, command.body_rates.x()));
      f.channels[kPitchChannel] = rawChannel(rateRaw(1, command.body_rates.y()));
      f.channels[kYawChannel] = rawChannel(rateRaw(2, command.body_rates.z()));
      break;
    case CommandMode::kRotorThrusts:
      // Betaflight takes no per-rotor commands over RC: only Command::off and the pilot's armed idle (four equal
      // thrusts, no torque), both throttle low; Betaflight idles its motors itself.
      if (!command.thrusts.allFinite()) return Status::kInvalidInput;
      if (!(command.thrusts.array() <= 0.0).all() && !isArmedIdle(command)) return Status::kInvalidInput;
      break;
    case CommandMode::kNone: break;
  }
  f.channels[kArmChannel] = armed ? kRawHigh : kRawLow;
  f.channels[kAux2Channel] = kRawHigh;
  *frame = f;
  return Status::kOk;
}

}  // namespace agi::sbus
