#pragma once
// The machine's latency floor: cyclictest (Debian package rt-tests, 2.4 in Debian 12) run as a child process with
// the period and priority of our loop, and a CPU load (stress-ng, Debian package stress-ng) for loaded runs.
//
// What cyclictest measures (rt-tests src/cyclictest/cyclictest.c, timerthread): one SCHED_FIFO thread sleeps with
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) to `next`, reads `now`, and records
// latency = now - next in whole microseconds (truncated). Then next += period, and while now > next: next += period.
// So a stall of many periods is ONE huge sample, and the periods it swallowed are skipped, not counted: the sample
// count is the number of wake-ups, not duration / period. Our loop counts its wake-up latency the same way (one
// sample per wake-up, skip to the first period boundary after the wake-up time) so the two distributions compare.
//
// Command (flags checked against cyclictest 2.40's --help):
//   cyclictest -m -q -t1 -a<cpu> -p<prio> -i<period_us> -D<seconds>s -h<limit_us> --histfile=<tmp>
// -m mlockall, -q summary only, -t1 one thread, -a pin it, -p SCHED_FIFO priority, -i period [us], -D duration,
// -h histogram of 1 us bins up to limit_us (all threads at the same priority), written to --histfile.
// Histogram file format (see parseCyclictestHistogram): "# Histogram", then one row per bin "%06d" bin [us] and
// one "%06lu" count per thread, then "# Total:", "# Min Latencies:", "# Avg Latencies:", "# Max Latencies:",
// "# Histogram Overflows:" with one value per thread, and "# Histogram Overflow at cycle number:" followed by
// "# Thread <n>: <cycle> ..." (at most limit_us cycles each, then "# <k> others"). Total excludes the overflows;
// the run's cycles are Total + Overflows. Latencies >= limit_us land in the overflow count only: their values are
// lost except the maximum, so percentiles there are lower bounds (LatencyStats::beyond_histogram).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rt_tools/child_process.hpp"
#include "rt_tools/latency_stats.hpp"

namespace agi::rt {

/// A cyclictest histogram file, threads merged.
struct CyclictestHistogram {
  LatencyHistogram histogram{1};     ///< 1 us bins [0, limit) plus overflows
  int threads = 0;
  std::uint64_t in_range = 0;        ///< samples inside the histogram (cyclictest's "Total")
  std::uint64_t overflows = 0;       ///< samples >= limit
  std::int64_t min_us = 0;           ///< over all threads
  std::int64_t max_us = 0;
  double avg_us = 0.0;               ///< cyclictest's integer averages, weighted by each thread's samples
  std::vector<std::uint64_t> overflow_cycles;  ///< wake-up numbers of the overflows, as far as listed
  std::uint64_t overflow_cycles_not_listed = 0;

  /// count = in_range + overflows; min/max/mean from cyclictest's own lines; percentiles from the bins.
  LatencyStats stats() const;
};

/// Parses cyclictest's histogram output (the --histfile, or stdout with -h and no --histfile; non-histogram lines
/// of stdout are ignored). False with `error` when it holds no histogram or does not add up.
bool parseCyclictestHistogram(const std::string& text, CyclictestHistogram& out, std::string& error);

struct CyclictestOptions {
  std::string executable = "cyclictest";
  int cpu = -1;                       ///< -a<cpu>; -1: no affinity
  int priority = 80;                  ///< -p: SCHED_FIFO priority (0: SCHED_OTHER)
  std::int64_t period_us = 1000;      ///< -i
  int duration_s = 10;                ///< -D<n>s, whole seconds >= 1
  std::int64_t histogram_limit_us = kDefaultHistogramLimitUs;  ///< -h
  bool mlockall = true;               ///< -m
  std::vector<std::string> extra_args;
  double timeout_margin_s = 15.0;     ///< beyond duration_s before the run is stopped and called failed
};

struct CyclictestResult {
  bool ok = false;
  std::string error;                  ///< why it failed: missing program (install rt-tests), exit status and stderr
  std::vector<std::string> argv;      ///< the command run
  std::string version;                ///< e.g. "2.40" (from --help), empty when unknown
  std::string stderr_text;            ///< what cyclictest wrote to stderr (warnings even when ok)
  CyclictestHistogram histogram;
  LatencyStats stats;                 ///< histogram.stats()
};

/// The argument vector for the options, with the histogram written to histfile.
std::vector<std::string> cyclictestArgv(const CyclictestOptions& options, const std::string& histfile);
/// "2.40" from the first line of `<executable> --help` ("cyclictest V 2.40"), empty when it cannot tell.
std::string cyclictestVersion(const std::string& executable = "cyclictest");
/// Runs cyclictest to the end (blocks for about duration_s) and parses its histogram. Never throws.
CyclictestResult runCyclictest(const CyclictestOptions& options);
/// The args joined by spaces, for reports.
std::string joinCommand(const std::vector<std::string>& argv);

struct StressOptions {
  std::string executable = "stress-ng";
  int cpu_workers = 1;     ///< --cpu N (0: one per online CPU, stress-ng's convention)
  int timeout_s = 60;      ///< --timeout: ends the load even if this process dies without stopping it
  std::string taskset;     ///< --taskset LIST (e.g. "0"): CPUs to load; empty: let the scheduler place it
};

/// A CPU load for the duration of a benchmark: stress-ng as a child process, stopped by stop() or the destructor.
class StressLoad {
 public:
  StressLoad() = default;
  ~StressLoad() { stop(); }
  StressLoad(const StressLoad&) = delete;
  StressLoad& operator=(const StressLoad&) = delete;

  /// Starts it and checks that it is still running shortly after (bad options make stress-ng exit at once).
  /// False with `error`: "stress-ng not found: install stress-ng ..." or its exit status and stderr.
  bool start(const StressOptions& options, std::string& error);
  bool running() { return child_.running(); }
  /// SIGTERM (stress-ng stops its workers), then SIGKILL after a grace period. Idempotent.
  void stop();
  const std::vector<std::string>& argv() const { return argv_; }
  /// stress-ng's stderr so far.
  std::string stderrText() const;

 private:
  ChildProcess child_;
  std::vector<std::string> argv_;
  std::unique_ptr<TempDir> dir_;
};

}  // namespace agi::rt
