// Trace analysis on traces with known truth: stage durations, the command chain on the right clocks, sample ages,
// jitter and the counts.
#include "rt_tools/trace/trace_analysis.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/rt_tools/trace_synthetic.hpp"

namespace agi::trace {
namespace {

// Nearest rank in integers, independent of the code under test.
std::int64_t rank(std::vector<std::int64_t> v, std::uint64_t num, std::uint64_t den) {
  std::sort(v.begin(), v.end());
  std::uint64_t r = (num * v.size() + den - 1) / den;
  r = std::clamp<std::uint64_t>(r, 1, v.size());
  return v[r - 1];
}

TraceData dataOf(std::vector<Record> records, std::size_t threads = 1) {
  TraceData t;
  t.path = "synthetic";
  t.complete = true;
  for (std::size_t i = 0; i < threads; ++i) {
    TraceThread th;
    th.index = static_cast<std::uint16_t>(i);
    th.name = "thread";
    th.has_counts = true;
    t.threads.push_back(th);
  }
  t.records = std::move(records);
  return t;
}

TEST(TraceAnalysis, StageDurationsAreEndMinusBeginWithExactPercentiles) {
  test::SyntheticFlight f;
  f.ticks = 1000;
  const TraceAnalysis a = analyzeTrace(dataOf(test::syntheticRecords(f)));
  ASSERT_EQ(a.stages.size(), kStageCount);
  for (int s = 0; s < 6; ++s) {
    std::vector<std::int64_t> truth;
    for (int k = 0; k < f.ticks; ++k) {
      truth.push_back(s == 0 ? test::SyntheticFlight::tickNs(k) : test::SyntheticFlight::stageNs(s, k));
    }
    const rt::LatencyStats& st = a.stages[static_cast<std::size_t>(s)].stats;
    EXPECT_EQ(a.stages[static_cast<std::size_t>(s)].name, kStageNames[s]);
    EXPECT_EQ(st.count, static_cast<std::uint64_t>(f.ticks)) << kStageNames[s];
    EXPECT_EQ(st.p50_ns, rank(truth, 1, 2)) << kStageNames[s];
    EXPECT_EQ(st.p99_ns, rank(truth, 99, 100)) << kStageNames[s];
    EXPECT_EQ(st.p999_ns, rank(truth, 999, 1000)) << kStageNames[s];
    EXPECT_EQ(st.max_ns, *std::max_element(truth.begin(), truth.end())) << kStageNames[s];
    EXPECT_EQ(a.unmatched[static_cast<std::size_t>(s)], 0u);
  }
  EXPECT_EQ(a.ticks, 1000u);
}

TEST(TraceAnalysis, CommandChainUsesWallForComputeAndSimulatedTimeForTheVehicle) {
  test::SyntheticFlight f;
  f.ticks = 500;
  const TraceAnalysis a = analyzeTrace(dataOf(test::syntheticRecords(f)));
  const NamedStats* thrust = a.find("command_to_thrust");
  ASSERT_NE(thrust, nullptr);
  EXPECT_EQ(thrust->clock, "sim");
  // Commands whose thrust falls after the last tick never reach it in the trace.
  const std::uint64_t reached = static_cast<std::uint64_t>(f.ticks) -
                                static_cast<std::uint64_t>((f.commandToThrustNs() + f.period_ns - 1) / f.period_ns);
  EXPECT_EQ(thrust->stats.count, reached);
  EXPECT_EQ(a.commands_with_thrust, reached);
  EXPECT_EQ(thrust->stats.p50_ns, f.commandToThrustNs());
  EXPECT_EQ(thrust->stats.max_ns, f.commandToThrustNs());
  const NamedStats* llc = a.find("send_to_llc");
  ASSERT_NE(llc, nullptr);
  EXPECT_EQ(llc->stats.p99_ns, f.link_delay_ns);
  EXPECT_EQ(a.find("llc_to_motor")->stats.p50_ns, f.motor_delay_ns);
  // Estimate end to inner end: guard, sampler, outer and inner with 1 us before each.
  const NamedStats* est = a.find("estimate_to_command");
  ASSERT_NE(est, nullptr);
  EXPECT_EQ(est->clock, "wall");
  std::vector<std::int64_t> truth;
  for (int k = 0; k < f.ticks; ++k) {
    std::int64_t d = 0;
    for (int s = 2; s <= 5; ++s) d += 1'000 + test::SyntheticFlight::stageNs(s, k);
    truth.push_back(d);
  }
  EXPECT_EQ(est->stats.count, static_cast<std::uint64_t>(f.ticks));
  EXPECT_EQ(est->stats.p50_ns, rank(truth, 1, 2));
  EXPECT_EQ(est->stats.max_ns, *std::max_element(truth.begin(), truth.end()));
  EXPECT_EQ(a.find("command_to_bridge_send")->stats.max_ns, 1'000);
  EXPECT_EQ(a.commands, static_cast<std::uint64_t>(f.ticks));
  EXPECT_EQ(a.commands_sent, static_cast<std::uint64_t>(f.ticks));
  ASSERT_EQ(a.chains.size(), static_cast<std::size_t>(f.ticks));
  EXPECT_EQ(a.chains[3].id, 4u);
  EXPECT_EQ(a.chains[3].sim_send, 3 * f.period_ns);
}

TEST(TraceAnalysis, JsonEndsWithTheCommandToThrustPercentilesInMs) {
  test::SyntheticFlight f;
  f.ticks = 200;
  const TraceData t = dataOf(test::syntheticRecords(f));
  const std::string json = analyzeTrace(t).toJson(t);
  EXPECT_NE(json.find("\"command_to_thrust_p50_ms\":64.000,\"command_to_thrust_p99_ms\":64.000,"
                      "\"command_to_thrust_max_ms\":64.000}"),
            std::string::npos)
      << json;
  EXPECT_EQ(json.find('\n'), std::string::npos);
  const std::string text = analyzeTrace(t).toText(t);
  EXPECT_NE(text.find("command to thrust: p50 64.000 ms, p99 64.000 ms, max 64.000 ms"), std::string::npos) << text;
}

TEST(TraceAnalysis, WithoutAnyThrustReachedTheJsonSaysNull) {
  test::SyntheticFlight f;
  f.ticks = 10;  // 20 ms: no command reaches its thrust (64 ms)
  const TraceData t = dataOf(test::syntheticRecords(f));
  const std::string json = analyzeTrace(t).toJson(t);
  EXPECT_NE(json.find("\"command_to_thrust_p50_ms\":null"), std::string::npos) << json;
}

TEST(TraceAnalysis, SampleAgeIsTheTicksTimeMinusTheSamplesStampPerKind) {
  test::SyntheticFlight f;
  f.ticks = 100;
  const TraceAnalysis a = analyzeTrace(dataOf(test::syntheticRecords(f)));
  const NamedStats* imu = a.find("imu");
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(imu->stats.count, 200u);
  EXPECT_EQ(imu->stats.min_ns, 500'000);
  EXPECT_EQ(imu->stats.p50_ns, 500'000);  // rank 100 of 200: the younger half
  EXPECT_EQ(imu->stats.max_ns, 1'500'000);
  const NamedStats* pose = a.find("pose");
  ASSERT_NE(pose, nullptr);
  EXPECT_EQ(pose->stats.count, 20u);
  EXPECT_EQ(pose->stats.max_ns, 3'000'000);
  EXPECT_EQ(a.find("all")->stats.count, 220u);
}

TEST(TraceAnalysis, SamplesDeliveredBetweenTicksBelongToTheNextTick) {
  std::vector<Record> r;
  const auto add = [&r](std::int64_t t, Event e, std::uint64_t id, std::int64_t sim) {
    r.push_back(Record{t, sim, id, static_cast<std::uint16_t>(e), 0, 0});
  };
  add(10, Event::kSensorIn, sampleId(SampleKind::kImu, 0), 1'000);
  add(20, Event::kTickBegin, 1, 4'000);
  add(30, Event::kTickEnd, 1, 4'000);
  add(40, Event::kSensorIn, sampleId(SampleKind::kImu, 1), 5'000);
  add(50, Event::kTickBegin, 2, 6'000);
  add(60, Event::kTickEnd, 2, 6'000);
  const TraceAnalysis a = analyzeTrace(dataOf(r));
  const NamedStats* imu = a.find("imu");
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(imu->stats.count, 2u);
  EXPECT_EQ(imu->stats.min_ns, 1'000);  // 6000 - 5000
  EXPECT_EQ(imu->stats.max_ns, 3'000);  // 4000 - 1000
}

TEST(TraceAnalysis, UnmatchedStagesAreCountedAndNestingIsPerThread) {
  std::vector<Record> r;
  const auto add = [&r](std::int64_t t, Event e, std::uint16_t th) {
    r.push_back(Record{t, 0, 1, static_cast<std::uint16_t>(e), th, 0});
  };
  add(0, Event::kTickBegin, 0);
  add(5, Event::kTickBegin, 1);    // another thread's tick interleaves in file order
  add(10, Event::kEstimateBegin, 0);
  add(15, Event::kTickEnd, 1);     // 10 ns on thread 1
  add(20, Event::kGuardBegin, 0);  // never ends
  add(30, Event::kEstimateEnd, 0); // closes the estimate (20 ns) past the open guard
  add(40, Event::kOuterEnd, 0);    // no begin
  add(100, Event::kTickEnd, 0);
  const TraceAnalysis a = analyzeTrace(dataOf(r, 2));
  const auto& tick = a.stages[static_cast<std::size_t>(Stage::kTick)].stats;
  EXPECT_EQ(tick.count, 2u);
  EXPECT_EQ(tick.min_ns, 10);
  EXPECT_EQ(tick.max_ns, 100);
  EXPECT_EQ(a.stages[static_cast<std::size_t>(Stage::kEstimate)].stats.max_ns, 20);
  EXPECT_EQ(a.unmatched[static_cast<std::size_t>(Stage::kGuard)], 1u);
  EXPECT_EQ(a.unmatched[static_cast<std::size_t>(Stage::kOuter)], 1u);
  EXPECT_EQ(a.unmatched[static_cast<std::size_t>(Stage::kTick)], 0u);
}

TEST(TraceAnalysis, JitterIsMeasuredAgainstTheMetadataPeriod) {
  std::vector<Record> r;
  const std::int64_t periods[] = {2'000'000, 2'010'000, 1'990'000, 2'500'000};
  std::int64_t t = 0;
  for (int k = 0; k <= 4; ++k) {
    r.push_back(Record{t, k * 2'000'000LL, static_cast<std::uint64_t>(k + 1),
                       static_cast<std::uint16_t>(Event::kTickBegin), 0, 0});
    r.push_back(Record{t + 100, k * 2'000'000LL, static_cast<std::uint64_t>(k + 1),
                       static_cast<std::uint16_t>(Event::kTickEnd), 0, 0});
    if (k < 4) t += periods[k];
  }
  TraceData d = dataOf(r);
  d.metadata = {{"period_ns", "2000000"}, {"realtime", "true"}, {"overruns", "1"}};
  r.push_back(Record{t, 0, 4, static_cast<std::uint16_t>(Event::kOverrun), 0, 2});
  d.records = r;
  const TraceAnalysis a = analyzeTrace(d);
  EXPECT_EQ(a.nominal_period_ns, 2'000'000);
  EXPECT_EQ(a.nominal_period_source, "metadata period_ns");
  EXPECT_EQ(a.tick_period.count, 4u);
  EXPECT_EQ(a.tick_period.max_ns, 2'500'000);
  EXPECT_EQ(a.tick_jitter.max_ns, 500'000);
  EXPECT_EQ(a.tick_jitter.min_ns, 0);
  EXPECT_EQ(a.overrun_events, 1u);
  EXPECT_EQ(a.overrun_periods, 2u);
  EXPECT_TRUE(a.overruns_meta_known);
  EXPECT_EQ(a.overruns_meta, 1u);
  EXPECT_TRUE(a.realtime);
  // Without the metadata the median simulated period stands in.
  d.metadata.clear();
  EXPECT_EQ(analyzeTrace(d).nominal_period_source, "median simulated period");
  EXPECT_EQ(analyzeTrace(d).nominal_period_ns, 2'000'000);
}

TEST(TraceAnalysis, QueueAndRingDropsAreCounted) {
  std::vector<Record> r;
  for (int i = 0; i < 5; ++i) {
    r.push_back(Record{i, 0, 0, static_cast<std::uint16_t>(Event::kQueueDrop), 0, static_cast<std::uint32_t>(i % 2)});
  }
  TraceData d = dataOf(r);
  d.threads[0].dropped = 7;
  const TraceAnalysis a = analyzeTrace(d);
  EXPECT_EQ(a.queue_drops_total, 5u);
  ASSERT_EQ(a.queue_drops.size(), 2u);
  EXPECT_EQ(a.queue_drops[0], (std::pair<std::uint32_t, std::uint64_t>{0, 3}));
  EXPECT_EQ(a.ring_drops, 7u);
  EXPECT_TRUE(a.ring_drops_known);
  d.complete = false;
  EXPECT_FALSE(analyzeTrace(d).ring_drops_known);
}

TEST(TraceAnalysis, OuterEndIsTheCommandWhenThereIsNoInnerController) {
  std::vector<Record> r;
  const auto add = [&r](std::int64_t t, Event e) {
    r.push_back(Record{t, 0, 1, static_cast<std::uint16_t>(e), 0, 0});
  };
  add(0, Event::kTickBegin);
  add(10, Event::kEstimateBegin);
  add(20, Event::kEstimateEnd);
  add(30, Event::kOuterBegin);
  add(70, Event::kOuterEnd);
  add(75, Event::kBridgeSend);
  add(80, Event::kTickEnd);
  const TraceAnalysis a = analyzeTrace(dataOf(r));
  EXPECT_EQ(a.find("estimate_to_command")->stats.max_ns, 50);
  EXPECT_EQ(a.find("command_to_bridge_send")->stats.max_ns, 5);
}

// A serial link's frames: queued on the tick's thread, written by the link's writer thread (another ring, read
// in another order); serial_tx pairs them by command id, in the text and the JSON. Frames of no command and a
// frame never written are left out.
TEST(TraceAnalysis, SerialTxIsFrameWrittenMinusFrameQueuedAcrossThreads) {
  std::vector<Record> r;
  std::vector<std::int64_t> truth;
  for (std::uint64_t id = 1; id <= 200; ++id) {
    const auto t = static_cast<std::int64_t>(id) * 2'000'000;
    r.push_back(Record{t, 0, id, static_cast<std::uint16_t>(Event::kTickBegin), 0, 0});
    r.push_back(Record{t + 500, 0, id, static_cast<std::uint16_t>(Event::kBridgeSend), 0, 1});
    r.push_back(Record{t + 600, 0, id, static_cast<std::uint16_t>(Event::kFrameQueued), 0, 32});
    r.push_back(Record{t + 900, 0, id, static_cast<std::uint16_t>(Event::kTickEnd), 0, 0});
    if (id == 200) continue;  // still in the ring when the trace stopped
    const std::int64_t tx = 40'000 + static_cast<std::int64_t>((id * 37) % 120) * 1'000;  // 40..159 us
    truth.push_back(tx);
    r.push_back(Record{t + 600 + tx, 0, id, static_cast<std::uint16_t>(Event::kFrameWritten), 1, 32});
  }
  r.push_back(Record{5, 0, 0, static_cast<std::uint16_t>(Event::kFrameWritten), 1, 24});  // time sync: no command
  std::stable_sort(r.begin(), r.end(), [](const Record& a, const Record& b) { return a.thread > b.thread; });
  const TraceData d = dataOf(r, 2);
  const TraceAnalysis a = analyzeTrace(d);
  const NamedStats* tx = a.find("serial_tx");
  ASSERT_NE(tx, nullptr);
  EXPECT_EQ(tx->clock, "wall");
  EXPECT_EQ(tx->stats.count, 199u);
  EXPECT_EQ(tx->stats.p50_ns, rank(truth, 1, 2));
  EXPECT_EQ(tx->stats.p99_ns, rank(truth, 99, 100));
  EXPECT_EQ(tx->stats.p999_ns, rank(truth, 999, 1000));
  EXPECT_EQ(tx->stats.max_ns, 159'000);
  EXPECT_NE(a.toText(d).find("serial tx (queued->wire)"), std::string::npos) << a.toText(d);
  const std::string json = a.toJson(d);
  EXPECT_NE(json.find("\"serial_tx\":{\"count\":199,"), std::string::npos) << json;
}

}  // namespace
}  // namespace agi::trace
