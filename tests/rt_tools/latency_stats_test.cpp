#include "rt_tools/latency_stats.hpp"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rt_tools/child_process.hpp"
#include "tests/support/allocation_counter.hpp"

namespace agi::rt {
namespace {

// Nearest-rank in integer arithmetic, independent of the floating-point code under test:
// rank = ceil(num / den * n) for p = 100 * num / den.
std::int64_t referencePercentile(std::vector<std::int64_t> v, std::uint64_t num, std::uint64_t den) {
  std::sort(v.begin(), v.end());
  std::uint64_t rank = (num * v.size() + den - 1) / den;
  rank = std::clamp<std::uint64_t>(rank, 1, v.size());
  return v[rank - 1];
}

// Wake-up-latency-like data: a body around 20-60 us and a heavy tail to tens of ms.
std::vector<std::int64_t> latencyLikeData(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::lognormal_distribution<double> body(std::log(35000.0), 0.4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<std::int64_t> stall(100000, 25000000);
  std::vector<std::int64_t> v(n);
  for (auto& x : v) x = u(rng) < 0.01 ? stall(rng) : static_cast<std::int64_t>(body(rng));
  return v;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

TEST(LatencyRecorder, PercentilesMatchASortedReferenceOnRandomData) {
  for (const std::size_t n : {1u, 2u, 3u, 10u, 999u, 1000u, 1001u, 12345u}) {
    const auto data = latencyLikeData(n, 42 + n);
    LatencyRecorder rec(n);
    for (const auto x : data) rec.record(x);
    const LatencyStats s = rec.summarize();
    ASSERT_TRUE(s.exact);
    EXPECT_EQ(s.count, n);
    EXPECT_EQ(s.p50_ns, referencePercentile(data, 1, 2)) << n;
    EXPECT_EQ(s.p99_ns, referencePercentile(data, 99, 100)) << n;
    EXPECT_EQ(s.p999_ns, referencePercentile(data, 999, 1000)) << n;
    EXPECT_EQ(s.min_ns, *std::min_element(data.begin(), data.end()));
    EXPECT_EQ(s.max_ns, *std::max_element(data.begin(), data.end()));
    double sum = 0.0;
    for (const auto x : data) sum += static_cast<double>(x);
    EXPECT_NEAR(s.mean_ns, sum / static_cast<double>(n), 1e-6 * sum / static_cast<double>(n));
  }
}

TEST(LatencyRecorder, CountsSamplesAtOrAbove100UsAnd1Ms) {
  const auto data = latencyLikeData(5000, 7);
  LatencyRecorder rec(data.size());
  for (const auto x : data) rec.record(x);
  // The thresholds themselves count as "over".
  rec.record(100000);
  rec.record(99999);
  rec.record(1000000);
  rec.record(999999);
  auto all = data;
  all.insert(all.end(), {100000, 99999, 1000000, 999999});
  const auto at_or_above = [&](std::int64_t t) {
    return static_cast<std::uint64_t>(std::count_if(all.begin(), all.end(), [t](std::int64_t x) { return x >= t; }));
  };
  const LatencyStats s = rec.summarize();
  EXPECT_EQ(s.over_100us, at_or_above(100000));
  EXPECT_EQ(s.over_1ms, at_or_above(1000000));
  // The histogram agrees, since the thresholds are whole microseconds.
  EXPECT_EQ(rec.histogram().countAtOrAbove(100000), at_or_above(100000));
  EXPECT_EQ(rec.histogram().countAtOrAbove(1000000), at_or_above(1000000));
}

TEST(LatencyRecorder, HistogramPercentilesAreTheExactOnesTruncatedToMicroseconds) {
  // Capacity 0: histogram only. Nearest rank commutes with the (monotone) truncation to whole microseconds.
  const auto data = latencyLikeData(20000, 3);
  LatencyRecorder rec(0, 30000);  // 30 ms: every sample inside the histogram
  for (const auto x : data) rec.record(x);
  const LatencyStats s = rec.summarize();
  EXPECT_FALSE(s.exact);
  EXPECT_EQ(s.count, data.size());
  EXPECT_EQ(s.beyond_histogram, 0u);
  EXPECT_EQ(s.p50_ns, referencePercentile(data, 1, 2) / 1000 * 1000);
  EXPECT_EQ(s.p99_ns, referencePercentile(data, 99, 100) / 1000 * 1000);
  EXPECT_EQ(s.p999_ns, referencePercentile(data, 999, 1000) / 1000 * 1000);
  EXPECT_EQ(s.min_ns, *std::min_element(data.begin(), data.end()));
  EXPECT_EQ(s.max_ns, *std::max_element(data.begin(), data.end()));
}

TEST(LatencyRecorder, RecordAllocatesNothingEvenBeyondItsCapacity) {
  LatencyRecorder rec(1000);
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<std::int64_t> d(-1000, 50000000);
  std::vector<std::int64_t> values(5000);
  for (auto& v : values) v = d(rng);
  const test::AllocationScope scope;
  for (const auto v : values) rec.record(v);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(rec.count(), values.size());
}

TEST(LatencyRecorder, AFullRecorderKeepsCountingAndSaysItsPercentilesComeFromTheHistogram) {
  LatencyRecorder rec(10);
  std::vector<std::int64_t> all;
  for (int i = 0; i < 25; ++i) {
    const std::int64_t v = 1000 * (25 - i) + 17;
    all.push_back(v);
    rec.record(v);
  }
  EXPECT_EQ(rec.count(), 25u);
  EXPECT_EQ(rec.capacity(), 10u);
  ASSERT_EQ(rec.samples().size(), 10u);
  EXPECT_EQ(rec.droppedSamples(), 15u);
  // The array holds the first samples, in order.
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(rec.samples()[i], all[i]);
  const LatencyStats s = rec.summarize();
  EXPECT_FALSE(s.exact);
  EXPECT_EQ(s.count, 25u);
  EXPECT_EQ(s.min_ns, 1017);
  EXPECT_EQ(s.max_ns, 25017);
  EXPECT_EQ(s.p50_ns, referencePercentile(all, 1, 2) / 1000 * 1000);
  EXPECT_NE(s.toText("tick").find("percentiles from 1 us bins"), std::string::npos);
}

TEST(LatencyRecorder, SamplesBeyondTheHistogramAreCountedAndMakePercentilesLowerBounds) {
  LatencyRecorder rec(0, 1000);  // 1 ms histogram
  for (int i = 0; i < 90; ++i) rec.record(50000);
  for (int i = 0; i < 10; ++i) rec.record(7000000);  // 7 ms stalls
  const LatencyStats s = rec.summarize();
  EXPECT_EQ(s.beyond_histogram, 10u);
  EXPECT_EQ(s.p50_ns, 50000);
  EXPECT_EQ(s.p99_ns, 1000000);  // the limit: a lower bound of the true 7 ms
  EXPECT_EQ(s.max_ns, 7000000);
  EXPECT_EQ(s.over_1ms, 10u);
  EXPECT_NE(s.toText("x").find("lower bounds"), std::string::npos);
}

TEST(LatencyRecorder, NegativeDurationsLandInTheFirstBinAndKeepTheirExactMinimum) {
  LatencyRecorder rec(0);
  rec.record(-500);
  rec.record(2500);
  EXPECT_EQ(rec.histogram().bin(0), 1u);
  const LatencyStats s = rec.summarize();
  EXPECT_EQ(s.min_ns, -500);
  EXPECT_EQ(s.p50_ns, 0);  // the lower edge of bin 0
  EXPECT_EQ(s.max_ns, 2500);
}

TEST(LatencyRecorder, EmptyAndResetRecordersSummarizeToZero) {
  LatencyRecorder rec(4);
  EXPECT_EQ(rec.summarize().count, 0u);
  rec.record(5);
  rec.record(6);
  rec.reset();
  const LatencyStats s = rec.summarize();
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.max_ns, 0);
  EXPECT_EQ(rec.samples().size(), 0u);
  EXPECT_EQ(rec.histogram().total(), 0u);
  rec.record(9000);
  EXPECT_EQ(rec.summarize().p50_ns, 9000);
}

TEST(LatencyStats, JsonIsOneLineWithEveryFigureInMicroseconds) {
  LatencyRecorder rec(3);
  rec.record(12345);
  rec.record(200000);
  rec.record(3000000);
  const std::string j = rec.summarize().toJson();
  EXPECT_EQ(j.find('\n'), std::string::npos);
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.back(), '}');
  for (const char* key : {"\"count\":3", "\"min_us\":12.345", "\"p50_us\":200.000", "\"max_us\":3000.000",
                          "\"over_100us\":2", "\"over_1ms\":1", "\"exact\":true", "\"p999_us\":", "\"mean_us\":"}) {
    EXPECT_NE(j.find(key), std::string::npos) << key << " in " << j;
  }
}

TEST(AsciiHistogram, ShowsEveryBucketAndKeepsASingleStallVisible) {
  LatencyRecorder rec(0);
  for (int i = 0; i < 30000; ++i) rec.record(25000);
  rec.record(6500000);   // one 6.5 ms stall
  rec.record(12000000);  // one beyond the 10 ms histogram
  const std::string text = asciiHistogram(rec.histogram(), {.edges_us = {0, 10, 20, 50, 100, 200, 500, 1000, 2000,
                                                                         5000, 10000},
                                                            .bar_width = 40,
                                                            .title = "wake-up latency"});
  std::istringstream is(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(is, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 1u + 11u + 1u);  // title, 11 buckets, footer
  EXPECT_EQ(lines[0], "wake-up latency");
  EXPECT_NE(lines[1].find("0us-10us"), std::string::npos);
  EXPECT_NE(lines[3].find("20us-50us"), std::string::npos);
  EXPECT_NE(lines[3].find("| 30000 ("), std::string::npos);
  EXPECT_NE(lines[10].find("5ms-10ms"), std::string::npos);
  EXPECT_NE(lines[10].find("|#"), std::string::npos);  // the single stall has a mark
  EXPECT_NE(lines[11].find(">=10ms"), std::string::npos);
  EXPECT_NE(lines[11].find("| 1 ("), std::string::npos);
  EXPECT_NE(lines[4].find("|  "), std::string::npos);  // 50-100 us: empty bar
}

TEST(AsciiHistogram, MergesBucketsBeyondTheHistogramLimitIntoTheLastOne) {
  LatencyHistogram h(1000);
  h.add(500000);
  h.add(5000000);
  const std::string text = asciiHistogram(h);
  EXPECT_NE(text.find(">=1ms"), std::string::npos);
  EXPECT_EQ(text.find("2ms-5ms"), std::string::npos);
}

TEST(LatencyCsv, WritesSamplesAndNonEmptyBins) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty()) << dir.error();
  LatencyRecorder rec(8, 100);
  rec.record(1500);
  rec.record(1700);
  rec.record(250000);
  std::string error;
  ASSERT_TRUE(rec.writeSamplesCsv(dir.file("s.csv"), error)) << error;
  EXPECT_EQ(readAll(dir.file("s.csv")), "index,latency_ns\n0,1500\n1,1700\n2,250000\n");
  ASSERT_TRUE(writeHistogramCsv(rec.histogram(), dir.file("h.csv"), error)) << error;
  EXPECT_EQ(readAll(dir.file("h.csv")), "lower_us,upper_us,count\n1,2,2\n100,inf,1\n");
  EXPECT_FALSE(rec.writeSamplesCsv(dir.file("no/such/dir/s.csv"), error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace agi::rt
