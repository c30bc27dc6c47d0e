// InputRecorder: a lockstep flight's inputs and outputs into an input log (the format is in input_log.hpp).
#include <cmath>

#include "executive/replay/input_log.hpp"
#include "executive/replay/input_log_format.hpp"
#include "rt_tools/binary_codec.hpp"
#include "rt_tools/trace/trace_file.hpp"

namespace agi {

using namespace input_log;

InputRecorder::InputRecorder(const std::string& path, const RecordedConfig& config, double rate_hz,
                             unsigned outer_divisor)
    : path_(path) {
  buffer_.reserve(kBufferSize);  // records never take it past this: begin() flushes first, so no tick allocates
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot create the input log");
  // Unbuffered: our own buffer is the only one (stdio would allocate its own at the first write).
  std::setvbuf(file_, nullptr, _IONBF, 0);
  // The header goes out at once (it may be larger than the buffer: the embedded configuration files).
  std::vector<unsigned char> head;
  rt::ByteWriter w(head);
  w.bytes(kInputLogMagic, sizeof kInputLogMagic);
  w.u32(kInputLogVersion);
  w.f64(rate_hz);
  w.u32(outer_divisor);
  w.string<std::uint32_t>(config.config);
  w.string<std::uint32_t>(config.pipeline_file);
  w.u32(static_cast<std::uint32_t>(config.files.size()));
  for (const RecordedFile& f : config.files) {
    w.string<std::uint32_t>(f.path);
    w.u64(f.fnv1a);
    w.string<std::uint32_t>(f.bytes);
  }
  w.u32(trace::crc32(head.data(), head.size()));
  if (std::fwrite(head.data(), 1, head.size(), file_) != head.size()) failed_ = true;
  bytes_ = head.size();
}

InputRecorder::~InputRecorder() {
  if (file_) {
    flush();
    std::fclose(file_);  // without its end record: a reader calls it truncated
  }
}

void InputRecorder::flush() {
  if (buffer_.empty() || !file_) return;
  if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) failed_ = true;
  buffer_.clear();
}

rt::ByteWriter InputRecorder::begin(InputRecordType type, std::size_t payload) {
  if (buffer_.size() + kRecordHead + payload + kRecordCrc > kBufferSize) flush();
  bytes_ += kRecordHead + payload + kRecordCrc;
  ++records_;
  record_start_ = buffer_.size();
  rt::ByteWriter w(buffer_);
  w.u8(static_cast<std::uint8_t>(type));
  w.u16(static_cast<std::uint16_t>(payload));
  return w;
}

void InputRecorder::seal() {
  const std::uint32_t crc = trace::crc32(buffer_.data() + record_start_, buffer_.size() - record_start_);
  rt::ByteWriter(buffer_).u32(crc);
}

namespace {
void putState(rt::ByteWriter& w, const QuadState& s) {
  for (const double v : packState(s)) w.f64(v);
}
}  // namespace

void InputRecorder::measurement(const QuadState& truth) {
  rt::ByteWriter w = begin(InputRecordType::kState, kStateBytes);
  putState(w, truth);
  seal();
}

void InputRecorder::measurement(const ImuSample& imu) {
  rt::ByteWriter w = begin(InputRecordType::kImu, kImuBytes);
  w.f64(imu.t);
  for (int k = 0; k < 3; ++k) w.f64(imu.acc[k]);
  for (int k = 0; k < 3; ++k) w.f64(imu.gyro[k]);
  seal();
}

void InputRecorder::measurement(const Pose& pose) {
  rt::ByteWriter w = begin(InputRecordType::kPose, kPoseBytes);
  w.f64(pose.t);
  for (int k = 0; k < 3; ++k) w.f64(pose.p[k]);
  w.f64(pose.q.w());
  w.f64(pose.q.x());
  w.f64(pose.q.y());
  w.f64(pose.q.z());
  seal();
}

void InputRecorder::measurement(const RotorSpeedSample& speeds) {
  rt::ByteWriter w = begin(InputRecordType::kRotorSpeeds, kRotorBytes);
  w.f64(speeds.t);
  for (int k = 0; k < 4; ++k) w.f64(speeds.speeds[k]);
  seal();
}

void InputRecorder::task(std::uint64_t tick, double t, const Task& task, bool accepted) {
  rt::ByteWriter w = begin(InputRecordType::kTask, kTaskBytes);
  w.u64(tick);
  w.f64(t);
  w.u8(static_cast<std::uint8_t>(task.type));
  for (int k = 0; k < 3; ++k) w.f64(task.position[k]);
  w.f64(task.yaw);
  w.f64(task.speed);
  w.u8(static_cast<std::uint8_t>(task.pipeline));
  w.u8(accepted ? 1 : 0);
  if (task.reference) {
    w.f64(task.reference->duration());
    const Setpoint start = task.reference->start();
    for (int k = 0; k < 3; ++k) w.f64(start.state.p[k]);
  } else {
    for (int k = 0; k < 4; ++k) w.f64(NAN);
  }
  seal();
}

void InputRecorder::tick(std::uint64_t index, double t, bool outer_tick, const Pilot& pilot) {
  const RecordedTick r = RecordedTick::of(index, t, outer_tick, pilot);
  rt::ByteWriter w = begin(InputRecordType::kTick, kTickBytes);
  w.u64(r.index);
  w.f64(r.t);
  w.u8(r.outer ? 1 : 0);
  w.u8(static_cast<std::uint8_t>(r.pilot));
  w.u8(static_cast<std::uint8_t>(r.pipeline));
  w.u8(static_cast<std::uint8_t>(r.guard));
  putState(w, r.estimate);
  putState(w, r.setpoint);
  w.u8(static_cast<std::uint8_t>(r.command.mode));
  for (const double v : packCommand(r.command)) w.f64(v);
  seal();
  ++ticks_;
}

void InputRecorder::finish() {
  if (!file_) return;
  const std::uint64_t records = records_;
  rt::ByteWriter w = begin(InputRecordType::kEnd, kEndBytes);
  w.u64(ticks_);
  w.u64(records);
  seal();
  flush();
  if (std::fclose(file_) != 0) failed_ = true;
  file_ = nullptr;
  if (failed_) throw std::runtime_error(path_ + ": writing the input log failed (disk full?)");
}

}  // namespace agi
