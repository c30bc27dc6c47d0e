// `agi ipc-bench`: the command line, the table, the plot and the JSON of the bench in ipc_bench.hpp.
#include "bench/system/ipc_bench_command.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "bench/system/ipc_bench.hpp"
#include "rt_tools/command_line.hpp"
#include "rt_tools/json_text.hpp"

namespace agi {
namespace {

void plot(const std::string& out_dir, const std::string& source_dir, std::FILE* text) {
  const std::string python = "/usr/bin/python3";
  const std::string script = source_dir + "/tools/plots/plot_ipc_bench.py";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(script)) {
    std::fprintf(stderr, "agi ipc-bench: no plot (%s or %s missing)\n", python.c_str(), script.c_str());
    return;
  }
  const std::string cmd = python + " '" + script + "' '" + out_dir + "' > /dev/null";
  if (std::system(cmd.c_str()) == 0) {
    std::fprintf(text, "plot: %s/ipc_latency.png\n", out_dir.c_str());
  } else {
    std::fprintf(stderr, "agi ipc-bench: plotting failed (is python3-matplotlib installed?)\n");
  }
}

std::string usText(std::int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", static_cast<double>(ns) / 1000.0);
  return buf;
}

double us(std::int64_t ns) { return static_cast<double>(ns) / 1e3; }

double ratio(std::int64_t num, std::int64_t den) {
  return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : 0.0;
}

}  // namespace

int runIpcBenchCommand(const std::vector<std::string>& args, const std::string& source_dir) {
  auto app = cli::makeApp("agi ipc-bench", "One-way latency of iceoryx topics against a UNIX socket, 256 B to 4 MiB, "
                                           "in one run (two processes, pinned, SCHED_FIFO when allowed).");
  IpcBenchOptions o;
  bool json = false, no_plot = false;
  app->add_flag("--json", json, "the results as one line of JSON on stdout (the table goes to stderr)");
  app->add_option("--samples", o.samples, "measured rounds (each: every size over both transports)")
      ->check(cli::integerInRange(10, 10000000))->type_name("N");
  app->add_option("--warmup", o.warmup, "rounds before the measured ones, not recorded")
      ->check(cli::integerInRange(0, 10000000))->type_name("N");
  app->add_option("--gap-us", o.gap_us, "pause after each sample [us], so that the subscriber sleeps")
      ->check(cli::integerInRange(0, 1000000))->type_name("US");
  app->add_option("--priority", o.priority, "SCHED_FIFO priority of both measuring threads (0: SCHED_OTHER)")
      ->check(cli::integerInRange(0, 99))->type_name("P");
  app->add_flag("--spin", o.spin, "the subscriber polls instead of sleeping (no wake-up in the figures)");
  app->add_option("--out", o.out_dir, "every sample as CSV, and the plot")->type_name("DIR");
  app->add_flag("--no-plot", no_plot, "no DIR/ipc_latency.png");
  if (const std::optional<int> code = cli::parse(*app, args)) return *code;

  IpcBenchResult result;
  if (const int code = runIpcBench(o, &result); code != 0) return code;
  const std::vector<IpcBenchSize>& results = result.sizes;
  std::FILE* text = json ? stderr : stdout;  // with --json, stdout holds the JSON only
  std::uint64_t marker_errors = 0;
  std::fprintf(text, "ipc-bench: one-way latency, publisher stamp to subscriber take [us], %d samples each "
                     "(subscriber %s)\n", o.samples, o.spin ? "spinning" : "sleeping");
  std::fprintf(text, "  %-7s %-8s %9s %9s %9s %9s\n", "payload", "via", "p50", "p99", "p99.9", "max");
  for (std::size_t s = 0; s < results.size(); ++s) {
    const IpcBenchSize& r = results[s];
    marker_errors += r.marker_errors;
    std::fprintf(text, "  %-7s %-8s %9s %9s %9s %9s\n", kIpcBenchSizeNames[s], "iceoryx", usText(r.iox.p50_ns).c_str(),
                 usText(r.iox.p99_ns).c_str(), usText(r.iox.p999_ns).c_str(), usText(r.iox.max_ns).c_str());
    std::fprintf(text, "  %-7s %-8s %9s %9s %9s %9s   socket/iceoryx p99 %.1fx\n", "", "socket",
                 usText(r.uds.p50_ns).c_str(), usText(r.uds.p99_ns).c_str(), usText(r.uds.p999_ns).c_str(),
                 usText(r.uds.max_ns).c_str(), ratio(r.uds.p99_ns, r.iox.p99_ns));
  }
  const double flat = ratio(results[3].iox.p99_ns, results[0].iox.p99_ns);
  const double gain = ratio(results[3].uds.p99_ns, results[3].iox.p99_ns);
  std::fprintf(text, "  iceoryx p99 4 MiB / 256 B: %.2f (target <= 2)   socket / iceoryx p99 at 4 MiB: %.1f (target "
                     ">= 10)\n", flat, gain);
  std::fprintf(text, "  payload checks failed: %llu; loans failed: %llu; iceoryx samples lost: %llu\n",
               static_cast<unsigned long long>(marker_errors), static_cast<unsigned long long>(result.loan_failures),
               static_cast<unsigned long long>(results.front().lost));
  std::fprintf(text, "  samples: %s/{iox,uds}_<bytes>.csv\n", o.out_dir.c_str());
  if (!no_plot) plot(o.out_dir, source_dir, text);
  if (json) {
    json::Json j;
    j["samples"] = o.samples;
    j["warmup"] = o.warmup;
    j["gap_us"] = o.gap_us;
    j["subscriber"] = o.spin ? "spin" : "waitset";
    j["sched_fifo"] = result.sched_fifo ? o.priority : 0;
    j["pub_cpu"] = result.pub_cpu;
    j["sub_cpu"] = result.sub_cpu;
    j["roudi"] = result.external_roudi ? "external" : "in-process";
    j["socket_sndbuf"] = result.socket_sndbuf;
    j["socket_rcvbuf"] = result.socket_rcvbuf;
    json::Json sizes = json::Json::object();
    for (std::size_t s = 0; s < results.size(); ++s) {
      const IpcBenchSize& r = results[s];
      json::Json one;
      one["bytes"] = kIpcBenchSizes[s];
      one["iox_p50_us"] = us(r.iox.p50_ns);
      one["iox_p99_us"] = us(r.iox.p99_ns);
      one["iox_p999_us"] = us(r.iox.p999_ns);
      one["iox_max_us"] = us(r.iox.max_ns);
      one["uds_p50_us"] = us(r.uds.p50_ns);
      one["uds_p99_us"] = us(r.uds.p99_ns);
      one["uds_p999_us"] = us(r.uds.p999_ns);
      one["uds_max_us"] = us(r.uds.max_ns);
      one["uds_over_iox_p50"] = ratio(r.uds.p50_ns, r.iox.p50_ns);
      one["uds_over_iox_p99"] = ratio(r.uds.p99_ns, r.iox.p99_ns);
      sizes[kIpcBenchSizeKeys[s]] = std::move(one);
    }
    j["sizes"] = std::move(sizes);
    j["iox_p99_4MiB_over_256B"] = flat;
    j["uds_over_iox_p99_4MiB"] = gain;
    j["target_flat_met"] = flat <= 2.0;
    j["target_10x_met"] = gain >= 10.0;
    j["payload_errors"] = marker_errors;
    j["loan_failures"] = result.loan_failures;
    std::printf("%s\n", json::line(j).c_str());
  }
  return marker_errors == 0 ? 0 : 1;
}

}  // namespace agi
