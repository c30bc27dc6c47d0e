#pragma once
// The events of an execution trace and the record every tracepoint writes (DESIGN.md, "Execution trace").
// One record is 32 bytes, two per cache line: the wall stamp (CLOCK_MONOTONIC), the simulated or executive time
// of what it describes, an id, the event, the writing thread and one argument. Ids let a reader follow one sample
// from its arrival to the command it produced and on to the thrust that command caused:
//   sensor sample   id = SampleId(kind, sequence): arrives in a tick (kSensorIn, kIpcIn), the tick's command is
//                   the one it produced (the exporter links them by the tick they share)
//   command         id = the executive's tick index + 1 (0: no command): kBridgeSend, kFrameQueued,
//                   kFrameWritten, kLlcReceive, kMotorCommand and kThrustReached carry it
// Stage events come in begin/end pairs with the same id (the tick's command id).
#include <cstdint>

namespace agi::trace {

enum class Event : std::uint16_t {
  kTickBegin = 0,
  kTickEnd,
  kEstimateBegin,
  kEstimateEnd,
  kGuardBegin,
  kGuardEnd,
  kSamplerBegin,
  kSamplerEnd,
  kOuterBegin,
  kOuterEnd,
  kInnerBegin,
  kInnerEnd,
  kBridgeSend,      ///< id: command; arg: CommandMode
  kSensorIn,        ///< id: SampleId; arg: SampleKind; sim_ns: the sample's own stamp
  kIpcIn,           ///< id: the publisher's sequence; arg: topic index; sim_ns: the sample's source stamp
  kIpcOut,          ///< id: the sequence published; arg: topic index
  kQueuePush,       ///< id: item; arg: queue index
  kQueuePop,
  kQueueDrop,
  kLlcReceive,      ///< id: command the low-level controller got (after the link's delay); sim_ns: when
  kMotorCommand,    ///< id: command whose motor-speed commands went to the motors; sim_ns: when
  kThrustReached,   ///< id: command; sim_ns: when the thrust had moved the watched fraction toward it; arg: per mille
  kOverrun,         ///< id: tick; arg: periods skipped
  kGuardTrip,       ///< id: tick; arg: GuardTrip
  kPilotState,      ///< id: tick; arg: PilotState entered
  kFrameQueued,     ///< id: command; arg: frame bytes. A byte-stream link took the command's frame (on the tick)
  kFrameWritten,    ///< id: command; arg: frame bytes. The link's writer thread: write() took its last byte
  kCount
};
inline constexpr std::uint16_t kEventCount = static_cast<std::uint16_t>(Event::kCount);

/// Stable names: they go into trace files and exports (a renamed event is a new format version).
inline constexpr const char* kEventNames[kEventCount] = {
    "tick_begin",   "tick_end",      "estimate_begin", "estimate_end",   "guard_begin",  "guard_end",
    "sampler_begin", "sampler_end",  "outer_begin",    "outer_end",      "inner_begin",  "inner_end",
    "bridge_send",  "sensor_in",     "ipc_in",         "ipc_out",        "queue_push",   "queue_pop",
    "queue_drop",   "llc_receive",   "motor_command",  "thrust_reached", "overrun",      "guard_trip",
    "pilot_state",  "frame_queued",  "frame_written"};

inline constexpr const char* toString(Event e) {
  return static_cast<std::uint16_t>(e) < kEventCount ? kEventNames[static_cast<std::uint16_t>(e)] : "unknown";
}

/// Kinds of sensor sample (the top byte of a SampleId).
enum class SampleKind : std::uint8_t { kState = 0, kImu, kPose, kRotorSpeeds, kBattery, kIpcEstimate, kCount };
inline constexpr const char* kSampleKindNames[] = {"state", "imu", "pose", "rotor_speeds", "battery", "ipc_estimate"};

/// A sample's id: its kind in the top byte, a per-kind sequence below.
constexpr std::uint64_t sampleId(SampleKind kind, std::uint64_t sequence) {
  return (static_cast<std::uint64_t>(kind) << 56) | (sequence & ((std::uint64_t{1} << 56) - 1));
}
constexpr SampleKind sampleKind(std::uint64_t id) { return static_cast<SampleKind>(id >> 56); }

struct Record {
  std::int64_t t_ns;    ///< when the tracepoint ran: the tracer's stamp in a ring and a file (counter ticks or
                        ///< CLOCK_MONOTONIC ns, trace_clock.hpp), CLOCK_MONOTONIC [ns] once read (TraceReader)
  std::int64_t sim_ns;  ///< the executive's (simulated or real) time of what it describes [ns]; 0 when none
  std::uint64_t id;     ///< see above
  std::uint16_t event;  ///< Event
  std::uint16_t thread; ///< index of the writing thread in the trace (its ring)
  std::uint32_t arg;    ///< per event, see Event
};
static_assert(sizeof(Record) == 32, "trace records are 32 bytes (two per cache line)");

}  // namespace agi::trace
