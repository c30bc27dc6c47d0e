#include "firmware/node/flight_controller_node.hpp"

#include "firmware/node/command_map.hpp"
#include "firmware/protocol/messages.hpp"
#include "firmware/protocol/timesync.hpp"

namespace agi::firmware::node {

using control::ControlCommand;
using control::LoopOutput;
using control::ParamCheck;
using control::ParamError;
namespace pr = protocol;

ParamCheck FlightControllerNode::init(const control::FirmwareParams& firmware, const NodeParams& node) noexcept {
  initialised_ = false;
  if (node.feedback_divider == 0) return {ParamError::kNotPositive, "node.feedback_divider"};
  AGI_FW_CHECK(loop_.init(firmware));
  params_ = node;
  decoder_ = pr::FrameDecoder{};
  tx_ = TxBuffer<kTxCapacity>{};
  queue_size_ = 0;
  command_sequence_ = 0;
  feedback_phase_ = 0;
  last_mode_ = control::Mode::kOff;
  last_set_param_ = SetParamStatus::kOk;
  counters_ = NodeCounters{};
  initialised_ = true;
  return {};
}

void FlightControllerNode::receive(std::span<const std::uint8_t> bytes, std::uint64_t now_us) noexcept {
  std::array<pr::Container, 2> out{};
  while (!bytes.empty()) {
    const pr::FeedResult r = decoder_.feed(bytes, out);
    for (std::size_t c = 0; c < r.containers_written; ++c) {
      ++counters_.frames_in;
      for (std::size_t m = 0; m < out[c].count; ++m) handle(out[c].messages[m], now_us);
    }
    bytes = bytes.subspan(r.bytes_consumed);
    if (r.status == pr::FeedStatus::kOk) break;
  }
}

void FlightControllerNode::handle(const pr::Message& message, std::uint64_t now_us) noexcept {
  ++counters_.messages_in;
  ControlCommand cmd;
  if (command_from_message(message, cmd)) {
    cmd.stamp_ns = ++command_sequence_;
    queue_command(cmd);
    return;
  }
  if (message.mode == pr::Mode::kSetParam) {
    apply_set_param(message.payload.set_param.id, message.payload.set_param.value);
    return;
  }
  if (message.mode == pr::Mode::kTimeSync && message.payload.timesync.tc1_ns == 0) {
    const auto node_ns = static_cast<std::int64_t>(now_us * 1000U);
    send(pr::make_timesync_message(now_us * 1000U, pr::make_timesync_echo(message.payload.timesync, node_ns)));
    ++counters_.timesync_echoes;
    return;
  }
  ++counters_.unsupported;
}

void FlightControllerNode::queue_command(const ControlCommand& cmd) noexcept {
  ++counters_.commands_in;
  if (queue_size_ > 0 && (queue_[queue_size_ - 1].mode == cmd.mode || queue_size_ == kCommandQueue)) {
    queue_[queue_size_ - 1] = cmd;
    ++counters_.commands_replaced;
    return;
  }
  queue_[queue_size_++] = cmd;
}

void FlightControllerNode::apply_set_param(std::uint16_t id, float value) noexcept {
  SetParamStatus status = SetParamStatus::kNotOff;
  if (loop_.mode() == control::Mode::kOff) {
    control::FirmwareParams p = loop_.params();
    status = set_param(p, id, value);
    if (status == SetParamStatus::kOk && !p.validate().ok()) status = SetParamStatus::kInvalid;
    if (status == SetParamStatus::kOk) {
      const control::FirmwareParams old = loop_.params();
      if (!loop_.init(p).ok()) {  // validate() passed, so only a controller's own init can refuse
        status = SetParamStatus::kInvalid;
        (void)loop_.init(old);
      }
    }
  }
  last_set_param_ = status;
  if (status == SetParamStatus::kOk) {
    ++counters_.set_param_ok;
  } else {
    ++counters_.set_param_refused;
  }
}

void FlightControllerNode::send(const pr::Message& message) noexcept {
  std::array<std::uint8_t, pr::kMaxFrameSize> frame{};
  const pr::ContainerResult r = pr::write_frame(pr::make_container(message), frame);
  if (r.status != pr::ContainerStatus::kOk) {
    ++counters_.encode_errors;
    return;
  }
  if (!tx_.append(std::span<const std::uint8_t>(frame.data(), r.size))) {
    ++counters_.tx_full;
    return;
  }
  ++counters_.frames_out;
  counters_.bytes_out += static_cast<std::uint32_t>(r.size);
}

void FlightControllerNode::send_feedback(std::uint64_t now_us, const NodeInputs& in, const LoopOutput& out) noexcept {
  pr::FeedbackPayload f{};
  for (int i = 0; i < 3; ++i) {
    f.gyro_rad_s[static_cast<std::size_t>(i)] = static_cast<float>(in.imu.gyro[i]);
    f.accel_m_s2[static_cast<std::size_t>(i)] = static_cast<float>(in.imu.accel[i]);
  }
  const bool rpm_valid = in.rpm.valid;
  for (std::size_t i = 0; i < 4; ++i) {
    f.rotor[i] = static_cast<float>(rpm_valid ? in.rpm.omega[i] : out.motor[i]);
  }
  f.rotor_type = static_cast<std::uint8_t>(rpm_valid ? pr::RotorFeedbackType::kSpeedRadS
                                                     : pr::RotorFeedbackType::kThrottle);
  f.quaternion_wxyz = {1.0F, 0.0F, 0.0F, 0.0F};
  f.battery_voltage_v = in.battery_voltage_v;
  f.battery_current_a = in.battery_current_a;
  f.control_mode = protocol_mode_of(out.mode);
  const std::uint32_t before = counters_.frames_out;
  const std::uint64_t stamp_us = in.imu_time_known ? in.imu_time_us : now_us;
  send(pr::make_feedback_message(stamp_us * 1000U, f));
  if (counters_.frames_out != before) ++counters_.feedback_out;
}

LoopOutput FlightControllerNode::step(std::uint64_t now_us, const NodeInputs& in) noexcept {
  if (!initialised_) {
    LoopOutput out;
    out.flags = control::kLoopNotInitialised;
    return out;
  }
  ControlCommand cmd;  // stamp 0: nothing new this period
  if (queue_size_ > 0) {
    cmd = queue_[0];
    for (std::size_t i = 1; i < queue_size_; ++i) queue_[i - 1] = queue_[i];
    --queue_size_;
  }
  const LoopOutput out = loop_.step(now_us, in.imu, in.rpm, cmd);
  ++counters_.loop_steps;
  if ((out.flags & control::kLoopRefused) != 0) ++counters_.refusals;
  if (out.mode == control::Mode::kFailsafe && last_mode_ != control::Mode::kFailsafe) ++counters_.timeouts;
  last_mode_ = out.mode;
  if (++feedback_phase_ >= params_.feedback_divider) {
    feedback_phase_ = 0;
    send_feedback(now_us, in, out);
  }
  return out;
}

}  // namespace agi::firmware::node
