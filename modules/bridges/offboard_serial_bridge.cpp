#include "modules/bridges/offboard_serial_bridge.hpp"

#include <cmath>

#include "modules/core/params.hpp"

namespace agi {

OffboardSerialBridge::OffboardSerialBridge(ByteSink& sink, double mass, double period_s)
    : sink_(sink), mass_(mass), period_s_(period_s) {
  if (!(std::isfinite(mass) && mass > 0.0)) throw ConfigError("offboard bridge: the vehicle's mass must be > 0 kg");
  if (!(std::isfinite(period_s) && period_s >= 0.0 && period_s <= 0.1)) {
    throw ConfigError("offboard bridge: period must be within [0, 0.1] s");
  }
}

Status OffboardSerialBridge::transmit(const Command& command, bool arm) {
  if (period_s_ > 0.0 && command.t - last_write_t_ < period_s_ - 1e-9) {
    ++held_;
    return Status::kOk;
  }
  offboard::Packet packet;
  const Command c = command.mode == CommandMode::kNone ? Command::off(command.t) : command;
  if (offboard::packetFromCommand(c, arm, mass_, &packet) != Status::kOk) return Status::kInvalidInput;
  if (offboard::encode(packet, bytes_) != Status::kOk) return Status::kInvalidInput;
  if (!sink_.write(bytes_, command.id)) {
    ++refused_;
    return Status::kNotReady;
  }
  ++written_;
  last_write_t_ = command.t;
  return Status::kOk;
}

Status OffboardSerialBridge::send(const Command& command) noexcept {
  if (!command.valid() && command.mode != CommandMode::kNone) return Status::kInvalidInput;
  const bool off = command.mode == CommandMode::kNone ||
                   (command.mode == CommandMode::kRotorThrusts && (command.thrusts.array() <= 0.0).all());
  return transmit(command, !off);
}

Status OffboardSerialBridge::sendFailsafe(double t) noexcept { return transmit(Command::off(t), false); }

}  // namespace agi
