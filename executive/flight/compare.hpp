#pragma once
// `agi compare`: flies one mission with several pipelines (or several configurations) and prints one table:
// tracking RMSE, max error, peak thrust, completion, gates, and the compute time p50/p99 of each controller of the
// cascade (the outer controller per call, the inner per tick). Flights run one after another in lockstep, so the
// timings of different controllers are measured on the same machine in the same run.
//
//   agi compare CONFIG [CONFIG...] [--pipeline FILE]... [--json] [--out DIR] [--no-plot]
// With --pipeline, each pipeline file is flown on every CONFIG's mission (CONFIG x PIPELINE flights); without it,
// each CONFIG is flown as it is. Logs go to DIR/<flight>/ (default out/compare), a plot of the position error over
// time of every flight to DIR/compare.png, and with --json one line of JSON ends the output:
//   {"flights": [<the summary of each flight, as agi fly --json prints it, plus "config" and "pipeline">]}
#include <string>
#include <vector>

#include "executive/flight/flight.hpp"

namespace agi {

struct CompareOptions {
  std::vector<std::string> configs;
  std::vector<std::string> pipelines;  ///< empty: each configuration's own pipeline
  std::string out_dir{"out/compare"};
  bool json{false};
  bool plot{true};
  bool progress{true};
  /// After each flight with a vehicle process, the latency stand through its path (dead_time_ms, tau_ms).
  bool latency_stand{true};
  std::string source_dir;  ///< the repository (for the plotting script)
};

struct ComparedFlight {
  std::string config;
  std::string pipeline;  ///< the pipeline file flown, or "" for the configuration's own
  FlightSummary summary;
  std::string reference;  ///< what was flown: reference name, duration and start (to warn about mismatches)
};

/// Flies every combination and returns the results in order. Throws ConfigError on a bad configuration.
std::vector<ComparedFlight> runComparison(const CompareOptions& options);
/// The table, one row per flight (pure: tests read it).
std::string comparisonTable(const std::vector<ComparedFlight>& flights);
/// {"flights": [...]}
std::string comparisonJson(const std::vector<ComparedFlight>& flights);
/// The command: parses args, runs, prints; returns the exit code (0 when every flight completed).
int runCompareCommand(const std::vector<std::string>& args, const std::string& source_dir);

}  // namespace agi
