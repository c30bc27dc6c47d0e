#include "modules/bridges/serial_bridge.hpp"

#include <time.h>

#include <cmath>

namespace agi {

namespace proto = firmware::protocol;

std::int64_t hostMonotonicNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

SerialBridgeParams SerialBridgeParams::fromParams(const ParamNode& node) {
  SerialBridgeParams p;
  const std::string kind = node.get<std::string>("command", "auto");
  if (kind == "auto") {
    p.command = CommandKind::kAuto;
  } else if (kind == "rotor_thrust") {
    p.command = CommandKind::kRotorThrust;
  } else if (kind == "body_rate") {
    p.command = CommandKind::kBodyRate;
  } else {
    node.fail("command", "one of: auto, rotor_thrust, body_rate");
  }
  p.timesync_rate_hz = node.get<double>("timesync_rate_hz", p.timesync_rate_hz);
  node.require(p.timesync_rate_hz > 0.0 && p.timesync_rate_hz <= 1000.0, "timesync_rate_hz",
               "a rate in (0, 1000] Hz");
  return p;
}

const char* toString(SerialArming a) {
  switch (a) {
    case SerialArming::kOff: return "off";
    case SerialArming::kArming: return "arming";
    case SerialArming::kArmed: return "armed";
    case SerialArming::kEmergency: return "emergency";
  }
  return "unknown";
}

SerialBridge::SerialBridge(const SerialBridgeParams& params, ByteSink& sink, const SerialVehicleStatus* status,
                           HostClockFn clock)
    : params_(params),
      sink_(sink),
      status_(status),
      clock_(clock),
      timesync_period_ns_(static_cast<std::int64_t>(std::llround(1e9 / params.timesync_rate_hz))) {}

Status SerialBridge::encodeCommand(const Command& command, SerialBridgeParams::CommandKind kind,
                                   std::uint64_t time_ns, proto::Message* out) {
  if (!command.valid()) return Status::kInvalidInput;
  using Kind = SerialBridgeParams::CommandKind;
  const bool rotor = command.mode == CommandMode::kRotorThrusts;
  if (rotor && kind != Kind::kBodyRate) {
    proto::RotorCommandPayload p{};
    for (int i = 0; i < 4; ++i) p.values[static_cast<std::size_t>(i)] = static_cast<float>(command.thrusts[i]);
    *out = proto::make_rotor_message(proto::Mode::kRotorThrust, time_ns, p);
    return Status::kOk;
  }
  if (!rotor && kind == Kind::kRotorThrust) return Status::kInvalidInput;  // no mixer on the host side
  proto::BodyRatePayload p{};
  if (rotor) {
    p.collective_thrust_n = static_cast<float>(command.thrusts.sum());
  } else {
    p.collective_thrust_n = static_cast<float>(command.collective_thrust);
    for (int i = 0; i < 3; ++i) p.rate_rad_s[static_cast<std::size_t>(i)] = static_cast<float>(command.body_rates[i]);
  }
  *out = proto::make_body_rate_message(time_ns, p);
  return Status::kOk;
}

std::size_t SerialBridge::frame(const proto::Message& message, std::array<std::uint8_t, proto::kMaxFrameSize>* out) {
  const proto::ContainerResult r = proto::write_frame(proto::make_container(message), *out);
  return r.status == proto::ContainerStatus::kOk ? r.size : 0;
}

Status SerialBridge::emit(const proto::Message& message, std::uint64_t command_id) {
  const std::size_t n = frame(message, &buffer_);
  if (n == 0) return Status::kInvalidInput;
  if (!sink_.write(std::span<const std::uint8_t>(buffer_.data(), n), command_id)) {
    // The writer is behind (or the other side stopped reading): counted; the next tick sends a newer command.
    // Not a pilot failsafe: a silent link is the link timeout's business.
    ++counters_.refused_by_sink;
    return Status::kSaturated;
  }
  ++counters_.frames;
  counters_.bytes += n;
  return Status::kOk;
}

void SerialBridge::maybeTimeSync(std::int64_t now_ns) {
  if (timesync_sent_ && now_ns - last_timesync_ns_ < timesync_period_ns_) return;
  timesync_sent_ = true;
  last_timesync_ns_ = now_ns;
  const auto time_ns = static_cast<std::uint64_t>(now_ns);
  if (usable(emit(proto::make_timesync_message(time_ns, proto::make_timesync_request(now_ns)), 0))) {
    ++counters_.timesync_requests;
  }
}

Status SerialBridge::send(const Command& command) noexcept {
  if (!command.valid()) return Status::kInvalidInput;
  const std::int64_t now_ns = clock_();
  const auto time_ns = static_cast<std::uint64_t>(now_ns);
  const bool off = command.mode == CommandMode::kRotorThrusts && (command.thrusts.array() == 0.0).all();
  const std::uint8_t fc_mode = status_ ? status_->control_mode : 0;
  const bool fc_armed = fc_mode >= static_cast<std::uint8_t>(proto::Mode::kArm) &&
                        fc_mode <= static_cast<std::uint8_t>(proto::Mode::kVelocity);
  Status s = Status::kOk;
  if (off) {
    arming_ = SerialArming::kOff;
    s = emit(proto::make_off_message(time_ns), command.id);
    if (usable(s)) ++counters_.off;
  } else if (arming_ == SerialArming::kEmergency) {
    // Latched until the pilot sends OFF: keep telling the FC.
    s = emit(proto::make_opaque_message(proto::Mode::kEmergency, time_ns, {}), command.id);
    if (usable(s)) ++counters_.emergency;
  } else if (!fc_armed) {
    // Checked before encoding, so a command the kind cannot carry is refused either way.
    proto::Message m;
    if (const Status e = encodeCommand(command, params_.command, time_ns, &m); !usable(e)) return e;
    arming_ = SerialArming::kArming;
    s = emit(proto::make_opaque_message(proto::Mode::kArm, time_ns, {}), command.id);
    if (usable(s)) ++counters_.arm;
  } else {
    proto::Message m;
    if (const Status e = encodeCommand(command, params_.command, time_ns, &m); !usable(e)) return e;
    arming_ = SerialArming::kArmed;
    s = emit(m, command.id);
    if (usable(s)) ++counters_.commands;
  }
  maybeTimeSync(now_ns);
  return s;
}

Status SerialBridge::sendFailsafe(double /*t*/) noexcept {
  const std::int64_t now_ns = clock_();
  arming_ = SerialArming::kEmergency;
  const Status s = emit(proto::make_opaque_message(proto::Mode::kEmergency, static_cast<std::uint64_t>(now_ns), {}), 0);
  if (usable(s)) ++counters_.emergency;
  maybeTimeSync(now_ns);
  return s;
}

}  // namespace agi
