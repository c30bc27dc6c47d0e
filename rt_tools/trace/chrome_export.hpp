#pragma once
// A trace as Chrome Trace Event JSON (the "Trace Event Format" document of the Chromium project, JSON Object
// Format: {"displayTimeUnit", "otherData", "traceEvents": [...]}), which ui.perfetto.dev, chrome://tracing and
// speedscope open.
//
// What goes where:
//   pid 1 "agi (wall clock)"      one tid per traced thread (tid = ring index + 1, "M" thread_name):
//                                 stages as "X" complete events (ts, dur in us, fractional: ns resolution;
//                                 matched like TraceAnalysis: innermost begin of the same stage), every other
//                                 event that happened on the thread as an "i" instant (scope "t")
//   pid 2 "simulated time"        the simulated part of each command's chain, one track per kind: "ticks
//                                 (simulated)", "low-level controller receive", "motor command", "thrust reached",
//                                 as "X" events at sim_ns mapped by one constant offset onto the wall axis (the
//                                 first tick's sim_ns lands on its wall stamp)
//   flows ("s", "t", "f")         "sample": every sensor/IPC sample -> the command stage of the tick it was used in;
//                                 "command": the command stage -> bridge send -> low-level controller receive ->
//                                 motor command -> thrust reached (the last one present finishes the flow)
// Why a separate pid on simulated time rather than each chain drawn on the wall timeline of the tick that sent it:
// in lockstep simulation a tick takes ~100 us of wall time for 2 ms of simulated time, so a command's 35 ms link
// delay drawn from its send stamp would land hundreds of ticks later on the wall axis, interleaved with other
// commands' chains and unrelated to any wall event there; on its own simulated axis every delay has its true
// length and ticks, receives and thrusts line up as they happened in the simulated vehicle. In real-time mode the
// simulator is paced to wall time and the two axes nearly coincide. (A flow arrow can point backwards when a
// lockstep simulation ran slower than real time.)
//
// Output is sorted by ts per thread (X before anything nested in it). Written streaming through a 1 MiB buffer:
// per thread only the events of its open stages wait to be sorted, so memory beyond the trace itself stays small.
#include <cstdint>
#include <string>

#include "rt_tools/trace/trace_analysis.hpp"
#include "rt_tools/trace/trace_file.hpp"

namespace agi::trace {

struct ChromeExportOptions {
  bool sample_flows{true};   ///< one flow per sample (the largest share of the file)
  bool command_flows{true};
};

struct ChromeExportResult {
  std::uint64_t events{0};
  std::uint64_t bytes{0};
  std::uint64_t flows{0};
};

/// Writes `out_path`; throws std::runtime_error naming the path when it cannot be written.
ChromeExportResult exportChromeTrace(const TraceData& trace, const TraceAnalysis& analysis,
                                     const std::string& out_path, const ChromeExportOptions& options = {});

}  // namespace agi::trace
