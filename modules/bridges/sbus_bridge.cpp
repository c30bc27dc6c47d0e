// SBUS bridge (see the header).
#include "modules/bridges/sbus_bridge.hpp"

#include <cmath>

#include "modules/core/params.hpp"

namespace agi {

betaflight::RcPacket rcPacketFromSbus(const sbus::Frame& frame, double t) {
  betaflight::RcPacket p;
  p.timestamp = t;
  auto us = [&frame](int k) {
    return static_cast<std::uint16_t>(sbus::betaflightUs(frame.channels[static_cast<std::size_t>(k)]));
  };
  p.channels[0] = us(sbus::kRollChannel);
  p.channels[1] = us(sbus::kPitchChannel);
  p.channels[2] = us(sbus::kThrottleChannel);
  p.channels[3] = us(sbus::kYawChannel);
  for (int k = 4; k < betaflight::kRcChannelCount; ++k) p.channels[static_cast<std::size_t>(k)] = us(k);
  return p;
}

SbusBridge::SbusBridge(ByteSink& sink, const QuadrotorModel& model, const sbus::ChannelMapParams& params,
                       double frame_period_s)
    : sink_(sink), map_(model, params), frame_period_s_(frame_period_s) {
  if (!(std::isfinite(frame_period_s) && frame_period_s >= 0.0 && frame_period_s <= 0.1)) {
    throw ConfigError("sbus bridge: frame_period must be within [0, 0.1] s");
  }
}

Status SbusBridge::write(double t, std::uint64_t command_id) {
  // One frame per frame period: the line carries a 25-byte frame in 3 ms, and a receiver sends one every 7 ms
  // (or 14); a frame per tick would queue up behind the line. The newest command goes out in the next slot.
  if (frame_period_s_ > 0.0 && t - last_write_t_ < frame_period_s_ - 1e-9) {
    ++held_;
    return Status::kOk;
  }
  if (sbus::encode(frame_, bytes_) != Status::kOk) return Status::kInvalidInput;
  if (!sink_.write(bytes_, command_id)) {
    ++refused_;
    return Status::kNotReady;
  }
  ++written_;
  last_write_t_ = t;
  return Status::kOk;
}

Status SbusBridge::send(const Command& command) noexcept {
  const bool armed = command.mode == CommandMode::kCollectiveThrustBodyRates || sbus::isArmedIdle(command);
  const Status s = map_.channels(command, armed, &frame_);
  if (s != Status::kOk) return s;
  return write(command.t, command.id);
}

Status SbusBridge::sendFailsafe(double t) noexcept {
  const Status s = map_.channels(Command::off(t), false, &frame_);
  if (s != Status::kOk) return s;
  return write(t, 0);
}

}  // namespace agi
