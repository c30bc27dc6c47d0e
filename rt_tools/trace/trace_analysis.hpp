#pragma once
// What a trace says about a flight: where each tick's time went, and how long each command took to become thrust.
//
// Stages (wall clock, t_ns): a begin and an end of the same stage on the same thread, matched innermost first
// (a stack per thread); the duration is end - begin. Stages: tick, estimate, guard, sampler, outer, inner.
// Unmatched begins or ends are counted, not guessed.
// Tick period: the difference of consecutive tick_begin stamps per thread (wall); jitter: |period - T| with T the
// metadata's period_ns (else the median of the simulated periods, from tick_begin's sim_ns). In lockstep the wall
// period is the compute speed of the simulation, not jitter; with metadata realtime=true it is the loop's.
//
// The command chain, per command id c (trace_event.hpp: the executive's tick index + 1):
//   estimate_end(c) --wall--> command(c) --wall--> bridge_send(c) --sim--> llc_receive(c) --sim--> motor_command(c)
//                                                        \-------------------sim----------------> thrust_reached(c)
//   over a byte-stream link (the serial bridge): frame_queued(c) --wall--> frame_written(c)
// command(c) is inner_end(c), or outer_end(c) for a pipeline without inner controller. Compute stages are measured
// on the wall clock; the simulated part on sim_ns, because in lockstep simulation the simulated link and motors
// take no wall time at all: only sim_ns says how long they took. The command's simulated time is bridge_send's
// sim_ns (else the tick's, tick_begin's sim_ns).
//   estimate to command     t(command) - t(estimate_end)                      [wall]
//   command to bridge send  t(bridge_send) - t(command)                       [wall]
//   serial_tx               t(frame_written) - t(frame_queued)                [wall] the frame's wait for the
//                           link's writer thread and its write(): the serial transfer on the host's side
//   send to low-level       sim(llc_receive) - sim(bridge_send)               [sim]
//   low-level to motors     sim(motor_command) - sim(llc_receive)             [sim]
//   command to thrust       sim(thrust_reached) - sim(bridge_send)            [sim]
// Sample age at use: for each sensor_in / ipc_in, the sim_ns of the tick it is used in minus the sample's own
// stamp (its sim_ns), per sample kind. A sample belongs to the tick open on its thread when it arrives, or to the
// thread's next tick when none is open (delivered between ticks, used by the next one).
// Counts: overrun events and the periods they skipped (metadata "overruns", when set, is the loop's own count),
// queue drops per queue (arg), ring drops (footer), guard trips, commands without thrust_reached.
#include <cstdint>
#include <string>
#include <vector>

#include "rt_tools/latency_stats.hpp"
#include "rt_tools/trace/trace_file.hpp"

namespace agi::trace {

enum class Stage : std::uint8_t { kTick = 0, kEstimate, kGuard, kSampler, kOuter, kInner, kCount };
inline constexpr std::size_t kStageCount = static_cast<std::size_t>(Stage::kCount);
inline constexpr const char* kStageNames[kStageCount] = {"tick", "estimate", "guard", "sampler", "outer", "inner"};
/// The stage an event begins or ends, and whether it begins; false for events that are not stage bounds.
bool stageOf(Event e, Stage* stage, bool* begins);

/// Everything known of one command (0: not seen; wall stamps t_*, simulated sim_*).
struct CommandChain {
  std::uint64_t id{0};
  std::int64_t tick_sim_ns{0};
  bool has_tick{false}, has_estimate{false}, has_command{false}, has_send{false};
  bool has_llc{false}, has_motor{false}, has_thrust{false};
  bool has_queued{false}, has_written{false};  ///< frame_queued, frame_written (a byte-stream link)
  std::int64_t t_estimate_end{0};
  std::int64_t t_command{0};       ///< end of the command stage (inner, else outer)
  std::int64_t t_command_begin{0}; ///< its begin (exports bind flows inside the stage)
  std::uint16_t command_thread{0}; ///< the thread that ran the command stage
  std::int64_t t_send{0};
  std::int64_t t_queued{0};        ///< the first frame of the command the link took
  std::int64_t t_written{0};       ///< that frame on the wire (written after it was queued)
  std::int64_t sim_send{0};        ///< the command's simulated time
  std::int64_t sim_llc{0};
  std::int64_t sim_motor{0};
  std::int64_t sim_thrust{0};
  std::uint32_t thrust_fraction_permille{0};  ///< thrust_reached's arg
};

struct NamedStats {
  std::string name;
  std::string clock;  ///< "wall" or "sim"
  rt::LatencyStats stats;
};

struct TraceAnalysis {
  std::vector<NamedStats> stages;         ///< kStageNames order
  std::vector<std::uint64_t> unmatched;   ///< per stage: begins without end + ends without begin
  std::vector<std::vector<std::int64_t>> stage_samples;  ///< per stage, every duration [ns] in trace order
  rt::LatencyStats tick_period;           ///< wall
  rt::LatencyStats tick_jitter;           ///< |wall period - T|
  std::int64_t nominal_period_ns{0};
  std::string nominal_period_source;      ///< "metadata period_ns", "median simulated period" or "none"
  bool realtime_known{false};
  bool realtime{false};                   ///< metadata realtime
  std::vector<NamedStats> chain;          ///< the six command-chain distributions above, in the order
                                          ///< estimate_to_command, command_to_bridge_send, serial_tx,
                                          ///< send_to_llc, llc_to_motor, command_to_thrust
  std::vector<NamedStats> sample_age;     ///< per sample kind seen ("imu", ..., "ipc"), then "all"
  std::uint64_t ticks{0};
  std::uint64_t commands{0};              ///< ids with a command stage
  std::uint64_t commands_sent{0};
  std::uint64_t commands_with_thrust{0};
  std::uint64_t overrun_events{0};
  std::uint64_t overrun_periods{0};       ///< sum of the events' periods skipped
  bool overruns_meta_known{false};
  std::uint64_t overruns_meta{0};
  std::vector<std::pair<std::uint32_t, std::uint64_t>> queue_drops;  ///< (queue index, drops)
  std::uint64_t queue_drops_total{0};
  std::uint64_t ring_drops{0};
  bool ring_drops_known{false};           ///< false without footer
  std::uint64_t guard_trips{0};
  std::vector<CommandChain> chains;       ///< by id, ascending

  /// The statistics named `name` among stages, chain and sample_age; nullptr when absent.
  const NamedStats* find(const std::string& name) const;
  /// Terminal tables (latencies in us, the chain in ms) and the counts.
  std::string toText(const TraceData& trace) const;
  /// One line of JSON: {"file":…, "complete":…, "stages":{name:{count,p50_us,…}}, "chain":{…}, "sample_age":{…},
  /// "tick_period":…, "tick_jitter":…, counts…, "command_to_thrust_p50_ms":…, "command_to_thrust_p99_ms":…,
  /// "command_to_thrust_max_ms":…} (null when no command reached its thrust).
  std::string toJson(const TraceData& trace) const;
};

/// Summary of durations [ns]: exact nearest-rank percentiles (rt/latency_stats.hpp).
rt::LatencyStats statsOf(const std::vector<std::int64_t>& ns);

TraceAnalysis analyzeTrace(const TraceData& trace);

/// Records of one thread, in the order the thread wrote them (file order filtered by thread).
std::vector<std::vector<const Record*>> recordsByThread(const TraceData& trace);

}  // namespace agi::trace
