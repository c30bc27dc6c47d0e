// Chrome Trace Event export: a strict schema check of what it writes, the flows sample -> command -> thrust, the
// mapping of simulated time, and a second opinion from python3's json module when /usr/bin/python3 exists.
#include "rt_tools/trace/chrome_export.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "rt_tools/child_process.hpp"
#include "rt_tools/trace/trace_analysis.hpp"
#include "tests/rt_tools/trace_json_check.hpp"
#include "tests/rt_tools/trace_synthetic.hpp"

namespace agi::trace {
namespace {

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

struct Exported {
  TraceData trace;
  TraceAnalysis analysis;
  ChromeExportResult result;
  test::JsonValue root;
};

Exported exportSynthetic(const rt::TempDir& dir, const test::SyntheticFlight& f, const std::string& name,
                         const ChromeExportOptions& options = {}) {
  Exported e;
  const std::string trace_path = dir.file(name + ".agitrace");
  std::string error;
  EXPECT_TRUE(test::writeSyntheticTrace(trace_path, f, {{"config", "synthetic \"race\""}, {"period_ns", "2000000"}},
                                        error))
      << error;
  e.trace = TraceReader::read(trace_path);
  e.analysis = analyzeTrace(e.trace);
  const std::string json_path = dir.file(name + ".json");
  e.result = exportChromeTrace(e.trace, e.analysis, json_path, options);
  const std::string text = readAll(json_path);
  EXPECT_EQ(e.result.bytes, text.size());
  e.root = test::JsonParser(text).parse();
  return e;
}

const test::JsonValue* findEvent(const test::JsonValue& root, const std::string& ph, const std::string& name,
                                 int pid) {
  for (const auto& e : root.at("traceEvents").array) {
    if (e.at("ph").text == ph && e.get("name") != nullptr && e.at("name").text == name &&
        static_cast<int>(e.at("pid").number) == pid) {
      return &e;
    }
  }
  return nullptr;
}

TEST(ChromeExport, WritesJsonThatPassesTheTraceEventSchemaCheck) {
  rt::TempDir dir("agi_export_test");
  test::SyntheticFlight f;
  f.ticks = 400;
  const Exported e = exportSynthetic(dir, f, "schema");
  const test::ChromeCheck c = test::checkChromeTrace(e.root);
  for (const std::string& p : c.problems) ADD_FAILURE() << p;
  EXPECT_EQ(e.result.events, e.root.at("traceEvents").array.size());
  // Six stages per tick, plus one simulated tick and the simulated events per command.
  // Received within the trace: sent before its last tick minus 35 ms (link), 36 ms (motors), 64 ms (thrust).
  const std::size_t llc = static_cast<std::size_t>(f.ticks) - 17, motor = llc - 1,
                    thrust = static_cast<std::size_t>(f.ticks) - 32;
  EXPECT_EQ(c.count_by_ph.at("X"), 6u * f.ticks + f.ticks + llc + motor + thrust);
  EXPECT_EQ(c.flows_started, c.flows_finished);
  // One command flow per command, one sample flow per sample (2 IMU per tick, a pose every 5th).
  EXPECT_EQ(c.flows_started, static_cast<std::size_t>(f.ticks) + 2u * f.ticks + f.ticks / 5);
  EXPECT_EQ(e.result.flows, c.flows_started);
  // Thread names and the simulated-time process are declared.
  EXPECT_NE(findEvent(e.root, "M", "thread_name", 1), nullptr);
  const auto* other = e.root.get("otherData");
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(other->at("metadata").at("config").text, "synthetic \"race\"");
}

TEST(ChromeExport, StagesCarryMicrosecondTimesAndSimulatedEventsSitOnSimulatedTime) {
  rt::TempDir dir("agi_export_test");
  test::SyntheticFlight f;
  f.ticks = 50;
  const Exported e = exportSynthetic(dir, f, "times");
  // The first tick starts the wall axis: ts 0, its duration in us with ns decimals.
  const test::JsonValue* tick = findEvent(e.root, "X", "tick", 1);
  ASSERT_NE(tick, nullptr);
  EXPECT_EQ(tick->at("ts").text, "0.000");
  char dur[32];
  std::snprintf(dur, sizeof dur, "%lld.%03lld", static_cast<long long>(test::SyntheticFlight::tickNs(0) / 1000),
                static_cast<long long>(test::SyntheticFlight::tickNs(0) % 1000));
  EXPECT_EQ(tick->at("dur").text, dur);
  // Command 1 reaches the low-level controller 35 ms of simulated time after the first tick, which sits at 0.
  const test::JsonValue* llc = findEvent(e.root, "X", "llc_receive", 2);
  ASSERT_NE(llc, nullptr);
  EXPECT_EQ(llc->at("ts").text, "35000.000");
  EXPECT_EQ(llc->at("args").at("command").number, 1.0);
  EXPECT_EQ(llc->at("args").at("send_to_llc_ms").text, "35.000");
  const test::JsonValue* sample = findEvent(e.root, "i", "sensor_in", 1);
  ASSERT_NE(sample, nullptr);
  EXPECT_EQ(sample->at("args").at("kind").text, "imu");
}

TEST(ChromeExport, EveryCommandFlowRunsFromTheCommandToItsThrust) {
  rt::TempDir dir("agi_export_test");
  test::SyntheticFlight f;
  f.ticks = 60;
  const Exported e = exportSynthetic(dir, f, "flows");
  // Command 1: s on the wall thread, steps at bridge send, receive and motors, finish at thrust reached (pid 2).
  std::vector<std::string> chain;
  for (const auto& ev : e.root.at("traceEvents").array) {
    if (ev.get("cat") != nullptr && ev.at("cat").text == "command" && ev.at("id").number == 1.0) {
      chain.push_back(ev.at("ph").text + std::to_string(static_cast<int>(ev.at("pid").number)) + ":" +
                      std::to_string(static_cast<int>(ev.at("tid").number)));
    }
  }
  EXPECT_EQ(chain, (std::vector<std::string>{"s1:1", "t1:1", "t2:2", "t2:3", "f2:4"}));
}

TEST(ChromeExport, SampleFlowsCanBeLeftOut) {
  rt::TempDir dir("agi_export_test");
  test::SyntheticFlight f;
  f.ticks = 40;
  ChromeExportOptions o;
  o.sample_flows = false;
  const Exported e = exportSynthetic(dir, f, "nosamples", o);
  const test::ChromeCheck c = test::checkChromeTrace(e.root);
  EXPECT_TRUE(c.problems.empty());
  EXPECT_EQ(c.flows_started, static_cast<std::size_t>(f.ticks));
}

TEST(ChromeExport, PythonsJsonModuleReadsTheExport) {
  const std::string python = "/usr/bin/python3";
  if (!std::filesystem::exists(python)) GTEST_SKIP() << "no /usr/bin/python3";
  rt::TempDir dir("agi_export_test");
  test::SyntheticFlight f;
  f.ticks = 100;
  const Exported e = exportSynthetic(dir, f, "python");
  rt::ChildProcess p;
  std::string error;
  const std::string out = dir.file("python.out");
  ASSERT_TRUE(p.start({python, "-c",
                       "import json,sys; d=json.load(open(sys.argv[1])); print(len(d['traceEvents']))",
                       dir.file("python.json")},
                      out, dir.file("python.err"), error))
      << error;
  ASSERT_TRUE(p.waitFor(60.0));
  EXPECT_EQ(p.exitCode(), 0) << readAll(dir.file("python.err"));
  EXPECT_EQ(std::stoull(readAll(out)), e.result.events);
}

TEST(ChromeExport, TheCheckerCatchesBrokenDocuments) {
  // The checker must be able to fail: overlapping slices, a flow without finish, a missing dur, bad JSON.
  const auto problems = [](const std::string& doc) {
    return test::checkChromeTrace(test::JsonParser(doc).parse()).problems.size();
  };
  EXPECT_EQ(problems(R"({"traceEvents":[{"ph":"X","name":"a","ts":0,"dur":10,"pid":1,"tid":1},)"
                     R"({"ph":"X","name":"b","ts":2,"dur":3,"pid":1,"tid":1}]})"),
            0u);
  EXPECT_GT(problems(R"({"traceEvents":[{"ph":"X","name":"a","ts":0,"dur":10,"pid":1,"tid":1},)"
                     R"({"ph":"X","name":"b","ts":5,"dur":10,"pid":1,"tid":1}]})"),
            0u);
  EXPECT_GT(problems(R"({"traceEvents":[{"ph":"s","name":"a","cat":"c","id":1,"ts":0,"pid":1,"tid":1}]})"), 0u);
  EXPECT_GT(problems(R"({"traceEvents":[{"ph":"X","name":"a","ts":0,"pid":1,"tid":1}]})"), 0u);
  EXPECT_GT(problems(R"({"traceEvents":[{"ph":"i","name":"a","ts":5,"pid":1,"tid":1},)"
                     R"({"ph":"i","name":"a","ts":4,"pid":1,"tid":1}]})"),
            0u);
  EXPECT_THROW(test::JsonParser(R"({"traceEvents":[1,]})").parse(), std::runtime_error);
  EXPECT_THROW(test::JsonParser(R"({"a":01})").parse(), std::runtime_error);
}

}  // namespace
}  // namespace agi::trace
