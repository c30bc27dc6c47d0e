// InputLogReader: an input log read back and validated (the format is in input_log.hpp).
#include <cstdio>
#include <cstring>

#include "executive/replay/input_log.hpp"
#include "executive/replay/input_log_format.hpp"
#include "modules/core/bounded_file.hpp"
#include "rt_tools/trace/trace_file.hpp"

namespace agi {

using namespace input_log;

InputLogReader::InputLogReader(const std::string& path) : path_(path) {
  // A FileReadError (a std::runtime_error) names the file: not regular, larger than kLogFileLimit, or unreadable.
  data_ = readBoundedFile(path, kLogFileLimit, "the input log");
  in_ = rt::ByteReader(reinterpret_cast<const unsigned char*>(data_.data()), data_.size());

  need(sizeof kInputLogMagic, "the magic \"AGIINLOG\" (an agi input log)");
  if (std::memcmp(data_.data(), kInputLogMagic, sizeof kInputLogMagic) != 0) {
    std::string found;
    for (std::size_t i = 0; i < sizeof kInputLogMagic; ++i) {
      const char c = data_[i];
      found += (c >= 32 && c < 127) ? c : '.';
    }
    throw InputLogError(path_, 0, "bad magic: expected \"AGIINLOG\" (an agi input log), found \"" + found + "\"");
  }
  in_.bytes(sizeof kInputLogMagic, "the magic");
  const std::size_t version_at = in_.offset();
  need(4, "the format version (u32)");
  header_.version = u32();
  if (header_.version == 1) {
    throw InputLogError(path_, version_at,
                        "format version 1, expected " + std::to_string(kInputLogVersion) +
                            ": written by an older agi, without record checksums (record the flight again)");
  }
  if (header_.version != kInputLogVersion) {
    throw InputLogError(path_, version_at,
                        "format version " + std::to_string(header_.version) + ", expected " +
                            std::to_string(kInputLogVersion) + " (written by another version of agi)");
  }
  need(8, "the tick rate (f64)");
  header_.rate_hz = f64();
  need(4, "the outer divisor (u32)");
  header_.outer_divisor = u32();
  // Every recorded path is checked before anything uses it: replay recreates the files at <its folder><path>.
  auto checked = [this](const char* what) {
    const std::size_t at = in_.offset();
    std::string p = str(what);
    if (const std::string why = unsafeRecordedPath(p); !why.empty()) {
      throw InputLogError(path_, at, std::string(what) + " '" + p.substr(0, 200) + "' is " + why);
    }
    return p;
  };
  header_.config.config = checked("the configuration's path");
  header_.config.pipeline_file = str("the pipeline file's path");
  if (!header_.config.pipeline_file.empty()) {
    if (const std::string why = unsafeRecordedPath(header_.config.pipeline_file); !why.empty()) {
      throw InputLogError(path_, in_.offset(), "the pipeline file's path '" + header_.config.pipeline_file.substr(0, 200) +
                                                   "' is " + why);
    }
  }
  need(4, "the number of configuration files (u32)");
  const std::uint32_t n = u32();
  for (std::uint32_t i = 0; i < n; ++i) {
    RecordedFile f;
    const std::string which = "configuration file " + std::to_string(i + 1) + " of " + std::to_string(n);
    f.path = checked((which + ": its path").c_str());
    need(8, (which + ": its fingerprint (u64)").c_str());
    f.fnv1a = u64();
    const std::size_t bytes_at = in_.offset();
    f.bytes = str((which + ": its bytes").c_str());
    if (fnv1a64(f.bytes) != f.fnv1a)
      throw InputLogError(path_, bytes_at, which + " (" + f.path + "): its bytes do not match its fingerprint");
    header_.config.files.push_back(std::move(f));
  }
  // The rate, the divisor and the paths have no fingerprint of their own: the header's checksum covers them.
  const std::size_t crc_at = in_.offset();
  need(kRecordCrc, "the header's checksum (u32)");
  const std::uint32_t stored = u32();
  const std::uint32_t computed = trace::crc32(reinterpret_cast<const unsigned char*>(data_.data()), crc_at);
  if (stored != computed) {
    char hex[64];
    std::snprintf(hex, sizeof hex, "stored %08x, computed %08x", stored, computed);
    throw InputLogError(path_, crc_at, std::string("the header's checksum does not match (") + hex +
                                           "): the header (rate, divisor, paths, files) is corrupt");
  }
  if (header_.config.find(header_.config.config) == nullptr)
    throw InputLogError(path_, in_.offset(), "the configuration file " + header_.config.config + " among the recorded files");
}

void InputLogReader::need(std::size_t n, const char* what) const {
  if (in_.left() < n) throw shortRead(rt::ShortRead(in_.offset(), n, in_.left(), what));
}

InputLogError InputLogReader::shortRead(const rt::ShortRead& e) const {
  return InputLogError(path_, e.offset(),
                       "truncated file: expected " + e.field() + " (" + std::to_string(e.needed()) + " bytes), " +
                           std::to_string(e.left()) + " left");
}

std::uint8_t InputLogReader::u8() { return in_.u8(); }
std::uint16_t InputLogReader::u16() { return in_.u16(); }
std::uint32_t InputLogReader::u32() { return in_.u32(); }
std::uint64_t InputLogReader::u64() { return in_.u64(); }
double InputLogReader::f64() { return in_.f64(); }

std::string InputLogReader::str(const char* what) {
  need(4, (std::string(what) + ": its size (u32)").c_str());
  const std::uint32_t n = u32();
  need(n, what);
  return in_.string(n, what);
}

QuadState InputLogReader::state() {
  std::array<double, kStateFieldCount> v{};
  for (double& x : v) x = f64();
  return unpackState(v);
}

template <class E>
E InputLogReader::enumeration(std::size_t count, const char* what) {
  const std::size_t at = in_.offset();
  const std::uint8_t v = u8();
  if (v >= count) {
    throw InputLogError(path_, at,
                        std::string("expected ") + what + " (0.." + std::to_string(count - 1) + "), found " +
                            std::to_string(v));
  }
  return static_cast<E>(v);
}

bool InputLogReader::next(InputRecord* record) {
  if (ended_) return false;
  record_offset_ = in_.offset();
  if (in_.atEnd()) {
    throw InputLogError(path_, in_.offset(),
                        "truncated file: expected a record or the end record, found the end of the file (the "
                        "flight did not finish writing its input log)");
  }
  need(kRecordHead, "a record's type (u8) and payload size (u16)");
  const std::uint8_t type_byte = u8();
  if (type_byte < 1 || type_byte > static_cast<std::uint8_t>(InputRecordType::kEnd)) {
    throw InputLogError(path_, record_offset_,
                        "unknown record type " + std::to_string(type_byte) +
                            " (expected 1..7: state, imu, pose, rotor, task, tick, end)");
  }
  const auto type = static_cast<InputRecordType>(type_byte);
  const std::size_t size_at = in_.offset();
  const std::uint16_t size = u16();
  if (size != payloadSize(type)) {
    throw InputLogError(path_, size_at,
                        std::string("a ") + toString(type) + " record's payload size " + std::to_string(size) +
                            ", expected " + std::to_string(payloadSize(type)));
  }
  const std::string what = std::string("the payload of a ") + toString(type) + " record and its checksum";
  need(size + kRecordCrc, what.c_str());
  // The checksum first: no field of a corrupt record is used (nor named as if it were the fault).
  {
    const auto* head = reinterpret_cast<const unsigned char*>(data_.data()) + record_offset_;
    const std::uint32_t computed = trace::crc32(head, kRecordHead + size);
    const std::uint32_t stored = rt::loadLe<std::uint32_t>(head + kRecordHead + size);
    if (computed != stored) {
      char hex[64];
      std::snprintf(hex, sizeof hex, "stored %08x, computed %08x", stored, computed);
      throw InputLogError(path_, record_offset_,
                          std::string("a ") + toString(type) + " record of " + std::to_string(size) +
                              " bytes whose checksum does not match (" + hex + "): the log is corrupt");
    }
  }
  switch (type) {
    case InputRecordType::kState: *record = state(); break;
    case InputRecordType::kImu: {
      ImuSample s;
      s.t = f64();
      for (int k = 0; k < 3; ++k) s.acc[k] = f64();
      for (int k = 0; k < 3; ++k) s.gyro[k] = f64();
      *record = s;
      break;
    }
    case InputRecordType::kPose: {
      Pose s;
      s.t = f64();
      for (int k = 0; k < 3; ++k) s.p[k] = f64();
      s.q.w() = f64();
      s.q.x() = f64();
      s.q.y() = f64();
      s.q.z() = f64();
      *record = s;
      break;
    }
    case InputRecordType::kRotorSpeeds: {
      RotorSpeedSample s;
      s.t = f64();
      for (int k = 0; k < 4; ++k) s.speeds[k] = f64();
      *record = s;
      break;
    }
    case InputRecordType::kTask: {
      RecordedTask r;
      r.tick = u64();
      r.t = f64();
      r.task.type = enumeration<TaskType>(kTaskTypeCount, "a task type");
      for (int k = 0; k < 3; ++k) r.task.position[k] = f64();
      r.task.yaw = f64();
      r.task.speed = f64();
      r.task.pipeline = enumeration<PipelineId>(2, "a pipeline (primary, backup)");
      r.accepted = enumeration<std::uint8_t>(2, "a task verdict (0 refused, 1 accepted)") == 1;
      r.reference_duration = f64();
      for (int k = 0; k < 3; ++k) r.reference_start[k] = f64();
      *record = r;
      break;
    }
    case InputRecordType::kTick: {
      RecordedTick r;
      r.index = u64();
      r.t = f64();
      r.outer = enumeration<std::uint8_t>(2, "an outer-tick flag (0 or 1)") == 1;
      r.pilot = enumeration<PilotState>(kPilotStateCount, "a pilot state");
      r.pipeline = enumeration<PipelineId>(2, "a pipeline (primary, backup)");
      r.guard = enumeration<GuardTrip>(6, "a guard trip");
      r.estimate = state();
      r.setpoint = state();
      r.command.mode = enumeration<CommandMode>(3, "a command mode");
      r.command.t = f64();
      for (int k = 0; k < 4; ++k) r.command.thrusts[k] = f64();
      r.command.collective_thrust = f64();
      for (int k = 0; k < 3; ++k) r.command.body_rates[k] = f64();
      *record = r;
      break;
    }
    case InputRecordType::kEnd: {
      RecordedEnd r;
      r.ticks = u64();
      r.records = u64();
      *record = r;
      ended_ = true;
      break;
    }
  }
  in_.bytes(kRecordCrc, "the record's checksum");  // checked above
  if (ended_ && !in_.atEnd()) {
    throw InputLogError(path_, in_.offset(),
                        "the end of the file after the end record, found " + std::to_string(in_.left()) +
                            " more bytes");
  }
  return true;
}

}  // namespace agi
