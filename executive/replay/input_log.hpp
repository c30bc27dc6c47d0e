#pragma once
// The input log of a flight: everything the pilot was given, in the order it was given, and what it answered,
// so that `agi replay` (replay.hpp) can rebuild the pilot from the same configuration, feed it the same inputs
// without the simulator and check that every command comes out bit-identical (issue 7, item 5).
//
// The pilot is a deterministic function of
//   (a) the measurements fed before each tick, in the order fed (Executive::feedEstimators): the simulator's true
//       state (Pilot::addState), IMU, pose and rotor-speed samples (battery samples reach no estimator: not logged);
//   (b) the tasks applied between ticks (Executive::submit, lockstep), at the time they were applied;
//   (c) each tick's time and outer-tick flag (Pilot::tick(t, outer_tick));
//   (d) the configuration it was built from.
// The log holds all four: (d) as the bytes of every file the flight loaded (the flight's YAML and every file its
// string values name, recursively: sections, quadrotor, track, propeller, trajectory CSV), each with its FNV-1a
// 64-bit fingerprint, so that a replay does not depend on files changed since. And per tick the outputs to compare:
// the estimate, the setpoint, the command that went to the bridge, the pilot state, the pipeline that flew and the
// guard's trip.
//
// File format, version 2 (version 1 had no record checksums; the reader refuses it by name). Little-endian; a double is its IEEE-754 bit pattern (u64); str = u32 size + bytes
// (rt_tools/binary_codec.hpp).
//   header   "AGIINLOG"  u32 version  f64 rate_hz  u32 outer_divisor  str config  str pipeline_file
//            u32 file count, per file: str path  u64 fnv1a64  str bytes
//            u32 crc32(every header byte before it)
//            (config: absolute path of the flight's YAML; pipeline_file: "" or the file that replaced its
//            `pipeline:` section, as `agi compare --pipeline` does; paths absolute and lexically normal)
//   records  u8 type  u16 payload size  payload  u32 crc32(type, size, payload) (CRC-32/IEEE, as the trace's),
//            in the order things happened:
//     1 state  QuadState: 39 f64 in kStateFields order                                        312 bytes
//     2 imu    f64 t, acc[3], gyro[3]                                                          56
//     3 pose   f64 t, p[3], q w x y z                                                          64
//     4 rotor  f64 t, speeds[4]                                                                40
//     5 task   u64 tick, f64 t, u8 type, f64 position[3], f64 yaw, f64 speed, u8 pipeline, u8 accepted,
//              f64 reference duration, f64 reference start p[3] (NaN without a reference)     91
//     6 tick   u64 index, f64 t, u8 outer, u8 pilot, u8 pipeline, u8 guard, QuadState estimate (39 f64),
//              QuadState setpoint (39 f64), Command: u8 mode, 9 f64 in kCommandFields order    717
//     7 end    u64 ticks, u64 records (records before this one)                                16
//   A file without its end record is truncated (the flight did not finish writing it). A record whose checksum
//   does not match is refused at its offset before any field of it is used: a flipped byte is corruption, not "a
//   first difference" of the replay.
// Reading errors name the file, the byte offset and what was expected there (InputLogError).
//
// Recording (InputRecorder) is lockstep only and allocates nothing per tick: records go into a buffer sized at
// construction, written to the file (unbuffered FILE, one write per 64 KiB) when it fills. A write error is
// latched, never thrown in the tick; finish() reports it.
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "executive/pilot/pilot.hpp"
#include "executive/runtime/input_observer.hpp"
#include "rt_tools/binary_codec.hpp"

namespace agi {

inline constexpr char kInputLogMagic[8] = {'A', 'G', 'I', 'I', 'N', 'L', 'O', 'G'};
inline constexpr std::uint32_t kInputLogVersion = 2;  // 2: a CRC-32 after each record

enum class InputRecordType : std::uint8_t { kState = 1, kImu, kPose, kRotorSpeeds, kTask, kTick, kEnd };
const char* toString(InputRecordType t);  ///< "state", "imu", ... ("?" when unknown)

/// The fields of a QuadState in file order, and their names ("t", "p[0]", "q.w", ..., "f[3]").
inline constexpr std::size_t kStateFieldCount = 39;
extern const std::array<const char*, kStateFieldCount> kStateFields;
std::array<double, kStateFieldCount> packState(const QuadState& s);
QuadState unpackState(const std::array<double, kStateFieldCount>& v);
/// The numeric fields of a Command in file order ("t", "thrusts[0..3]", "collective_thrust", "body_rates[0..2]").
inline constexpr std::size_t kCommandFieldCount = 9;
extern const std::array<const char*, kCommandFieldCount> kCommandFields;
std::array<double, kCommandFieldCount> packCommand(const Command& c);

/// FNV-1a, 64 bit (offset basis 14695981039346656037, prime 1099511628211).
std::uint64_t fnv1a64(const std::string& bytes);

struct RecordedFile {
  std::string path;  ///< absolute, lexically normal
  std::uint64_t fnv1a{0};
  std::string bytes;
};

/// Whether a recorded path may be recreated inside a private folder: absolute, lexically normal (no "." or ".."
/// component, no doubled or trailing '/'), no NUL, at most 4096 bytes. Replay writes a recorded file at
/// <its folder><path>, so anything else could land outside that folder. Empty when safe, else why not.
std::string unsafeRecordedPath(const std::string& path);

/// The configuration a flight was built from: its YAML and every file it names.
struct RecordedConfig {
  std::string config;         ///< absolute path of the flight's YAML
  std::string pipeline_file;  ///< "" or the file that replaced its `pipeline:` section
  std::vector<RecordedFile> files;

  /// `config` and `pipeline_file` alone (ofOpenedFiles with nothing opened). Throws ConfigError when a file
  /// cannot be read.
  static RecordedConfig collect(const std::string& config, const std::string& pipeline_file = "");
  /// Exactly `opened` (the files the flight's loaders opened: ParamFileLog), config and pipeline_file first;
  /// paths that are not regular files are skipped. Throws ConfigError when a file cannot be read.
  static RecordedConfig ofOpenedFiles(const std::string& config, const std::string& pipeline_file,
                                      const std::vector<std::string>& opened);
  const RecordedFile* find(const std::string& path) const;
};

struct InputLogHeader {
  std::uint32_t version{kInputLogVersion};
  double rate_hz{0.0};
  std::uint32_t outer_divisor{1};
  RecordedConfig config;
};

struct RecordedTask {
  std::uint64_t tick{0};  ///< ticks run before it
  double t{0.0};
  Task task;              ///< without its reference (a fly task's reference is the mission's, rebuilt)
  bool accepted{false};
  double reference_duration{NAN};
  Vector3 reference_start{Vector3::Constant(NAN)};
};

struct RecordedTick {
  std::uint64_t index{0};
  double t{0.0};
  bool outer{true};
  PilotState pilot{PilotState::kOff};
  PipelineId pipeline{PipelineId::kPrimary};
  GuardTrip guard{GuardTrip::kNone};
  QuadState estimate;
  QuadState setpoint;  ///< setpoint.state of the forward pass
  Command command;     ///< what went to the bridge
  /// The tick as the pilot just ran it.
  static RecordedTick of(std::uint64_t index, double t, bool outer, const Pilot& pilot);
};

struct RecordedEnd {
  std::uint64_t ticks{0};
  std::uint64_t records{0};
};

using InputRecord = std::variant<QuadState, ImuSample, Pose, RotorSpeedSample, RecordedTask, RecordedTick, RecordedEnd>;

/// A file that is not a readable input log: what() is "<file>: byte <offset>: <what was expected>".
class InputLogError : public std::runtime_error {
 public:
  InputLogError(const std::string& file, std::size_t offset, const std::string& expected);
  std::size_t offset() const { return offset_; }

 private:
  std::size_t offset_;
};

/// Records the pilot's inputs and outputs of a lockstep flight into an input log.
class InputRecorder final : public InputObserver {
 public:
  /// Creates `path` and writes the header. Throws std::runtime_error naming the file when it cannot.
  InputRecorder(const std::string& path, const RecordedConfig& config, double rate_hz, unsigned outer_divisor);
  ~InputRecorder() override;
  InputRecorder(const InputRecorder&) = delete;
  InputRecorder& operator=(const InputRecorder&) = delete;

  using InputObserver::measurement;
  void measurement(const QuadState& truth) override;
  void measurement(const ImuSample& imu) override;
  void measurement(const Pose& pose) override;
  void measurement(const RotorSpeedSample& speeds) override;
  void task(std::uint64_t tick, double t, const Task& task, bool accepted) override;
  void tick(std::uint64_t index, double t, bool outer_tick, const Pilot& pilot) override;

  /// Writes the end record and closes the file. Throws std::runtime_error if any write failed.
  void finish();
  const std::string& path() const { return path_; }
  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  static constexpr std::size_t kBufferSize = 64 * 1024;
  /// Starts a record (flushing first when it would not fit, checksum included) and returns a writer for its
  /// payload; seal() appends the record's checksum once the payload is written.
  rt::ByteWriter begin(InputRecordType type, std::size_t payload);
  void seal();
  void flush();

  std::string path_;
  std::FILE* file_{nullptr};
  std::vector<unsigned char> buffer_;  // reserved kBufferSize at construction, never grown
  std::uint64_t bytes_{0};
  std::uint64_t ticks_{0};
  std::uint64_t records_{0};
  std::size_t record_start_{0};  // where in buffer_ the record being written starts
  bool failed_{false};
};

/// Reads an input log: the header at construction, then one record per next().
class InputLogReader {
 public:
  /// Reads the whole file and its header. Throws InputLogError (bad magic, unknown version, truncated header).
  explicit InputLogReader(const std::string& path);
  InputLogReader(const InputLogReader&) = delete;  // in_ points into data_
  InputLogReader& operator=(const InputLogReader&) = delete;

  const InputLogHeader& header() const { return header_; }
  /// The next record; false once the end record has been read. Throws InputLogError: truncated file (no end
  /// record, or a record cut short), unknown record type, a payload size that does not match its type, a value
  /// out of range (task type, pilot state, ...).
  bool next(InputRecord* record);
  /// Byte offset of the record last returned by next().
  std::size_t recordOffset() const { return record_offset_; }
  std::size_t size() const { return data_.size(); }

 private:
  void need(std::size_t n, const char* what) const;
  InputLogError shortRead(const rt::ShortRead& e) const;
  std::uint8_t u8();
  std::uint16_t u16();
  std::uint32_t u32();
  std::uint64_t u64();
  double f64();
  std::string str(const char* what);
  QuadState state();
  template <class E>
  E enumeration(std::size_t count, const char* what);

  std::string path_;
  std::string data_;
  rt::ByteReader in_{nullptr, 0};
  std::size_t record_offset_{0};
  InputLogHeader header_;
  bool ended_{false};
};

}  // namespace agi
