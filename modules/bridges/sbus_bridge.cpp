// SBUS bridge (see the header).
#include "modules/bridges/sbus_bridge.hpp"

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

SbusBridge::SbusBridge(ByteSink& sink, const QuadrotorModel& model, const sbus::ChannelMapParams& params)
    : sink_(sink), map_(model, params) {}

Status SbusBridge::write(std::uint64_t command_id) {
  if (sbus::encode(frame_, bytes_) != Status::kOk) return Status::kInvalidInput;
  if (!sink_.write(bytes_, command_id)) {
    ++refused_;
    return Status::kNotReady;
  }
  ++written_;
  return Status::kOk;
}

Status SbusBridge::send(const Command& command) noexcept {
  const bool armed = command.mode == CommandMode::kCollectiveThrustBodyRates;
  const Status s = map_.channels(command, armed, &frame_);
  if (s != Status::kOk) return s;
  return write(command.id);
}

Status SbusBridge::sendFailsafe(double t) noexcept {
  const Status s = map_.channels(Command::off(t), false, &frame_);
  if (s != Status::kOk) return s;
  return write(0);
}

}  // namespace agi
