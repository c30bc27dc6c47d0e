#include "rt_tools/cyclictest.hpp"

#include <signal.h>
#include <unistd.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rt_tools/child_process.hpp"

namespace agi::rt {
namespace {

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The layout of `cyclictest -m -q -t1 -a1 -p80 -i1000 -D1s -h20 --histfile=F` (rt-tests 2.40) with made-up counts:
// every bin 0..limit-1 printed as "%06d %06lu", then the summary lines; the overflow cycle list is capped.
std::string sampleHistogram() {
  std::string text = "# Histogram\n";
  const int counts[20] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 3, 10, 40, 30, 9, 4, 1};
  for (int bin = 0; bin < 20; ++bin) {
    char row[32];
    std::snprintf(row, sizeof row, "%06d %06d\n", bin, counts[bin]);
    text += row;
  }
  text +=
      "# Total: 000000098\n"
      "# Min Latencies: 00012\n"
      "# Avg Latencies: 00031\n"
      "# Max Latencies: 06757\n"
      "# Histogram Overflows: 00002\n"
      "# Histogram Overflow at cycle number:\n"
      "# Thread 0: 00431 00974\n";
  return text;
}

TEST(ParseCyclictestHistogram, ReadsBinsTotalsExtremesAndOverflows) {
  CyclictestHistogram h;
  std::string error;
  ASSERT_TRUE(parseCyclictestHistogram(sampleHistogram(), h, error)) << error;
  EXPECT_EQ(h.threads, 1);
  EXPECT_EQ(h.histogram.limitUs(), 20);
  EXPECT_EQ(h.in_range, 98u);
  EXPECT_EQ(h.overflows, 2u);
  EXPECT_EQ(h.histogram.bin(15), 40u);
  EXPECT_EQ(h.min_us, 12);
  EXPECT_EQ(h.max_us, 6757);
  EXPECT_DOUBLE_EQ(h.avg_us, 31.0);
  EXPECT_EQ(h.overflow_cycles, (std::vector<std::uint64_t>{431, 974}));

  const LatencyStats s = h.stats();
  EXPECT_EQ(s.count, 100u);  // the run's cycles: Total + overflows
  EXPECT_FALSE(s.exact);
  EXPECT_EQ(s.min_ns, 12000);
  EXPECT_EQ(s.p50_ns, 15000);   // rank 50: 1 + 3 + 10 = 14 below bin 15, 54 through it
  EXPECT_EQ(s.p99_ns, 20000);   // rank 99 lies among the overflows: the limit, a lower bound
  EXPECT_EQ(s.p999_ns, 20000);
  EXPECT_EQ(s.max_ns, 6757000);
  EXPECT_DOUBLE_EQ(s.mean_ns, 31000.0);
  EXPECT_EQ(s.over_100us, 2u);
  EXPECT_EQ(s.over_1ms, 2u);
  EXPECT_EQ(s.beyond_histogram, 2u);
}

TEST(ParseCyclictestHistogram, MergesThreadsAndReadsTheOthersCount) {
  // -t2: tab-separated columns per thread, one value per thread on the summary lines.
  const std::string text =
      "# Histogram\n"
      "000000 000000\t000000\n"
      "000001 000002\t000001\n"
      "000002 000003\t000004\n"
      "# Total: 000000005 000000005\n"
      "# Min Latencies: 00001 00001\n"
      "# Avg Latencies: 00002 00004\n"
      "# Max Latencies: 00002 00009\n"
      "# Histogram Overflows: 00000 00002\n"
      "# Histogram Overflow at cycle number:\n"
      "# Thread 0:\n"
      "# Thread 1: 00003 00005 # 00007 others\n";
  CyclictestHistogram h;
  std::string error;
  ASSERT_TRUE(parseCyclictestHistogram(text, h, error)) << error;
  EXPECT_EQ(h.threads, 2);
  EXPECT_EQ(h.histogram.limitUs(), 3);
  EXPECT_EQ(h.histogram.bin(1), 3u);
  EXPECT_EQ(h.histogram.bin(2), 7u);
  EXPECT_EQ(h.overflows, 2u);
  EXPECT_EQ(h.min_us, 1);
  EXPECT_EQ(h.max_us, 9);
  EXPECT_DOUBLE_EQ(h.avg_us, (2.0 * 5 + 4.0 * 7) / 12.0);  // weighted by each thread's samples
  EXPECT_EQ(h.overflow_cycles, (std::vector<std::uint64_t>{3, 5}));
  EXPECT_EQ(h.overflow_cycles_not_listed, 7u);
  EXPECT_EQ(h.stats().count, 12u);
}

TEST(ParseCyclictestHistogram, IgnoresTheOtherLinesOfStdout) {
  std::string text = "# /dev/cpu_dma_latency set to 0us\n";
  text += "Thread 0 using cpu 1.\n";
  text += "       0:     968:      52\n";  // -v sample lines are not histogram rows
  text += sampleHistogram();
  text += "T: 0 (30926) P:80 I:1000 C:    100 Min:     12 Act:   55 Avg:   31 Max:    6757\n";
  CyclictestHistogram h;
  std::string error;
  ASSERT_TRUE(parseCyclictestHistogram(text, h, error)) << error;
  EXPECT_EQ(h.in_range, 98u);
  EXPECT_EQ(h.histogram.limitUs(), 20);
}

TEST(ParseCyclictestHistogram, RefusesTextWithoutRowsOrThatDoesNotAddUp) {
  CyclictestHistogram h;
  std::string error;
  EXPECT_FALSE(parseCyclictestHistogram("T: 0 (1) P:80 I:1000 C: 10 Min: 1 Act: 2 Avg: 3 Max: 4\n", h, error));
  EXPECT_TRUE(has(error, "-h"));
  EXPECT_FALSE(parseCyclictestHistogram("000000 000001\n000001 000001\n# Total: 000000003\n", h, error));
  EXPECT_TRUE(has(error, "does not add up"));
  EXPECT_FALSE(parseCyclictestHistogram("000000 000001\n000001 000001 000002\n", h, error));
  EXPECT_TRUE(has(error, "columns"));
}

TEST(ParseCyclictestHistogram, AnEmptyRunHasZeroCount) {
  CyclictestHistogram h;
  std::string error;
  ASSERT_TRUE(parseCyclictestHistogram("000000 000000\n000001 000000\n# Total: 000000000\n", h, error)) << error;
  const LatencyStats s = h.stats();
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.max_ns, 0);
}

TEST(CyclictestArgv, UsesTheLoopsPeriodPriorityCoreAndDuration) {
  CyclictestOptions o;
  o.cpu = 1;
  o.priority = 90;
  o.period_us = 2000;
  o.duration_s = 30;
  o.histogram_limit_us = 5000;
  const auto argv = cyclictestArgv(o, "/tmp/h.txt");
  EXPECT_EQ(joinCommand(argv), "cyclictest -m -q -t1 -a1 -p90 -i2000 -D30s -h5000 --histfile=/tmp/h.txt");
  o.cpu = -1;
  o.mlockall = false;
  EXPECT_EQ(joinCommand(cyclictestArgv(o, "f")), "cyclictest -q -t1 -p90 -i2000 -D30s -h5000 --histfile=f");
}

TEST(RunCyclictest, AMissingProgramSaysToInstallRtTests) {
  CyclictestOptions o;
  o.executable = "agi-no-such-cyclictest";
  const CyclictestResult r = runCyclictest(o);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(has(r.error, "install rt-tests")) << r.error;
}

TEST(RunCyclictest, AFailingRunShowsItsStderr) {
  if (findExecutable("cyclictest").empty()) GTEST_SKIP() << "cyclictest not installed: apt-get install rt-tests";
  CyclictestOptions o;
  o.duration_s = 1;
  o.extra_args = {"--no-such-option"};
  const CyclictestResult r = runCyclictest(o);
  EXPECT_FALSE(r.ok);
  // cyclictest 2.40 exits 0 after an unknown option; either way the error carries the command and its stderr.
  EXPECT_TRUE(has(r.error, "--no-such-option")) << r.error;
  EXPECT_TRUE(has(r.error, "its stderr: ")) << r.error;
}

TEST(RunCyclictest, AShortRealRunCountsItsWakeUps) {
  if (findExecutable("cyclictest").empty()) GTEST_SKIP() << "cyclictest not installed: apt-get install rt-tests";
  CyclictestOptions o;
  o.cpu = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)) - 1;
  o.priority = 80;
  o.period_us = 1000;
  o.duration_s = 1;
  const CyclictestResult r = runCyclictest(o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(r.version.empty());
  const LatencyStats& s = r.stats;
  // One sample per wake-up: at most one per period over the run (stalls skip periods), and some.
  EXPECT_GT(s.count, 0u);
  EXPECT_LE(s.count, 1500u);
  EXPECT_LE(s.min_ns, s.p50_ns);
  EXPECT_LE(s.p50_ns, s.p99_ns);
  EXPECT_LE(s.p99_ns, s.p999_ns);
  EXPECT_LE(s.p999_ns, s.max_ns);
  EXPECT_EQ(s.count, r.histogram.in_range + r.histogram.overflows);
  std::cout << joinCommand(r.argv) << "\n" << s.toText("cyclictest") << "\n"
            << asciiHistogram(r.histogram.histogram);
}

TEST(StressLoad, AMissingProgramSaysToInstallStressNg) {
  StressLoad load;
  std::string error;
  StressOptions o;
  o.executable = "agi-no-such-stress-ng";
  EXPECT_FALSE(load.start(o, error));
  EXPECT_TRUE(has(error, "install stress-ng")) << error;
}

TEST(StressLoad, StartsAndStops) {
  if (findExecutable("stress-ng").empty()) GTEST_SKIP() << "stress-ng not installed: apt-get install stress-ng";
  StressLoad load;
  std::string error;
  StressOptions o;
  o.cpu_workers = 1;
  o.timeout_s = 20;
  ASSERT_TRUE(load.start(o, error)) << error;
  EXPECT_TRUE(load.running());
  load.stop();
  EXPECT_FALSE(load.running());
  load.stop();  // idempotent
}

TEST(StressLoad, BadOptionsAreReportedWithItsStderr) {
  if (findExecutable("stress-ng").empty()) GTEST_SKIP() << "stress-ng not installed: apt-get install stress-ng";
  StressLoad load;
  std::string error;
  StressOptions o;
  o.timeout_s = 5;
  o.taskset = "not-a-cpu-list";
  EXPECT_FALSE(load.start(o, error));
  EXPECT_TRUE(has(error, "stress-ng stopped right after its start")) << error;
}

TEST(ChildProcess, ReportsExitCodesSignalsAndMissingPrograms) {
  std::string error;
  ChildProcess f;
  ASSERT_TRUE(f.start({"false"}, "", "", error)) << error;
  ASSERT_TRUE(f.waitFor(10.0));
  EXPECT_EQ(f.exitCode(), 1);
  EXPECT_EQ(f.exitDescription(), "exit code 1");

  ChildProcess s;
  ASSERT_TRUE(s.start({"sleep", "30"}, "", "", error)) << error;
  EXPECT_TRUE(s.running());
  EXPECT_FALSE(s.waitFor(0.05));
  s.terminate();
  EXPECT_FALSE(s.running());
  EXPECT_EQ(s.termSignal(), SIGTERM);

  ChildProcess m;
  EXPECT_FALSE(m.start({"agi-no-such-program"}, "", "", error));
  EXPECT_TRUE(has(error, "not found")) << error;
}

}  // namespace
}  // namespace agi::rt
