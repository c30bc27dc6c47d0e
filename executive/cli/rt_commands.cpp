// `agi rt-check` and `agi rt-bench`: is this machine ready for real-time flight, and how the loop does on it.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/system/rt_bench.hpp"
#include "executive/cli/commands.hpp"
#include "hardware/serial_check/serial_check.hpp"
#include "rt_tools/command_line.hpp"
#include "rt_tools/json_text.hpp"
#include "rt_tools/rt_check.hpp"

namespace agi::cli {

namespace {

// The worst verdict over the ports ("none" when there is no port): a flight over a serial line needs every port
// it names to be OK, and a WARN (the FTDI latency timer above 1 ms) costs it the 2 ms period of a 500 Hz link.
std::string serialVerdict(const std::vector<hardware::SerialPortFinding>& findings) {
  if (findings.empty()) return "none";
  hardware::SerialVerdict worst = hardware::SerialVerdict::kOk;
  for (const hardware::SerialPortFinding& f : findings) worst = std::max(worst, f.verdict);
  return hardware::toString(worst);
}

}  // namespace

// The highest core number a cpu_set_t can name (CPU_SETSIZE - 1): a larger --cpu is a typo, not a core.
constexpr long long kMaxCpu = 1023;

int runRtCheck(const std::vector<std::string>& args) {
  auto app = makeApp("agi rt-check", "Is this machine ready for real-time flight (kernel, isolated cores, governor, "
                                     "limits, SCHED_FIFO, mlockall), and what to change.");
  rt::RtCheckOptions options;
  bool json = false;
  app->add_option("--cpu", options.cpu, "the core the loop will run on (-1: any isolated core will do)")
      ->check(integerInRange(-1, kMaxCpu))->type_name("N");
  app->add_option("--priority", options.priority, "the SCHED_FIFO priority to probe and to require")
      ->check(integerInRange(1, 99))->type_name("P");
  std::vector<std::string> ports;
  std::string serial_root = "/";
  app->add_option("--port", ports, "also check this serial port (repeatable; the link ports ttyUSB*, ttyACM*, "
                                   "ttyTHS*, ttyAMA* are found by themselves)")->type_name("PATH");
  app->add_option("--serial-root", serial_root,
                  "read the serial ports' dev/, sys/ and etc/ under this folder (a fake tree for tests; then "
                  "regular files count as devices)")->capture_default_str()->type_name("DIR");
  app->add_flag("--json", json, "the report as one line of JSON on stdout (the text goes to stderr)");
  if (const std::optional<int> code = parse(*app, args)) return *code;
  const rt::RtCheckReport report = rt::runRtCheck(options);
  // The link to the flight controller is part of the loop's timing: the same check as `agi hardware serial-check`.
  hardware::SerialCheckRoots roots;
  const std::filesystem::path r(serial_root);
  roots.dev = (r / "dev").string();
  roots.sys = (r / "sys").string();
  roots.etc = (r / "etc").string();
  roots.require_char_device = serial_root == "/";
  roots.extra_ports = ports;
  const std::vector<hardware::SerialPortFinding> findings = hardware::checkSerialPorts(roots);
  std::string text = report.toText();
  text += hardware::formatSerialFindings(findings);
  text += "serial verdict: " + serialVerdict(findings) + "\n";
  std::fputs(text.c_str(), json ? stderr : stdout);
  if (json) {
    // Both reports are compact JSON of their own; merged, not re-formatted (dump() keeps that compact form).
    json::Json j = json::Json::parse(report.toJson());
    j["serial_ports"] = json::Json::parse(hardware::serialFindingsJson(findings))["ports"];
    j["serial_verdict"] = serialVerdict(findings);
    std::printf("%s\n", j.dump().c_str());
  }
  return 0;
}

int runRtBench(const std::vector<std::string>& args) {
  auto app = makeApp("agi rt-bench", "The executive's wake-up latency against cyclictest's, same period and "
                                     "priority, in one run (histograms and a plot in --out).");
  RtBenchOptions o;
  o.source_dir = AGI_SOURCE_DIR;
  app->add_option("--rate", o.rate_hz, "tick rate [Hz]")->check(inRange(10.0, 10000.0))->type_name("HZ");
  app->add_option("--duration", o.duration_s, "run time per side [s], split over the windows")
      ->check(inRange(1.0, 86400.0))->type_name("S");
  app->add_option("--windows", o.windows, "alternating windows per side (each at least 1 s)")
      ->check(integerInRange(1, 86400))->type_name("N");
  app->add_option("--cpu", o.cpu, "the core of both (-1: the last online core)")
      ->check(integerInRange(-1, kMaxCpu))->type_name("N");
  app->add_option("--priority", o.priority, "SCHED_FIFO priority of both")->check(integerInRange(1, 99))
      ->type_name("P");
  app->add_flag("--load", o.load, "run stress-ng beside them");
  app->add_flag("--json", o.json, "the results as one line of JSON on stdout (the text goes to stderr)");
  app->add_option("--out", o.out_dir, "histograms (CSV), samples and the plot")->type_name("DIR");
  if (const std::optional<int> code = parse(*app, args)) return *code;
  if (o.duration_s / o.windows < 1.0) {
    std::fprintf(stderr, "agi rt-bench: --duration %g s over --windows %d: expected at least 1 s per window\n%s\n",
                 o.duration_s, o.windows, usageLine(*app).c_str());
    return 2;
  }
  return runRtBench(o);
}

}  // namespace agi::cli
