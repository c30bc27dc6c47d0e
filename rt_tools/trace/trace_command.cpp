#include "rt_tools/trace/trace_command.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "rt_tools/child_process.hpp"
#include "rt_tools/command_line.hpp"
#include "rt_tools/trace/chrome_export.hpp"
#include "rt_tools/trace/trace_analysis.hpp"
#include "rt_tools/trace/trace_file.hpp"

namespace agi {

namespace {

namespace fs = std::filesystem;
using trace::TraceAnalysis;
using trace::TraceData;

void printWarnings(const TraceData& t) {
  for (const std::string& w : t.warnings) std::fprintf(stderr, "agi trace: warning: %s\n", w.c_str());
}

struct ExportArgs {
  std::string file, out, format = "chrome";
  trace::ChromeExportOptions options;
};

int runExport(ExportArgs& e) {
  const std::string& file = e.file;
  std::string& out = e.out;
  if (out.empty()) out = fs::path(file).replace_extension(".json").string();
  if (fs::path(out) == fs::path(file)) {
    std::fprintf(stderr, "agi trace export: the output %s would overwrite the trace\n", out.c_str());
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const TraceData t = trace::TraceReader::read(file);
  printWarnings(t);
  const TraceAnalysis a = trace::analyzeTrace(t);
  const trace::ChromeExportResult r = trace::exportChromeTrace(t, a, out, e.options);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("exported %s -> %s: %llu records, %llu events (%llu flows), %.1f MB in %.2f s\n", file.c_str(),
              out.c_str(), static_cast<unsigned long long>(t.records.size()),
              static_cast<unsigned long long>(r.events), static_cast<unsigned long long>(r.flows),
              static_cast<double>(r.bytes) / 1e6, s);
  return 0;
}

// The data of the plots, as CSV (also useful on their own).
bool writeCsvs(const TraceAnalysis& a, const std::string& dir, std::string& error) {
  {
    std::ofstream f(dir + "/stage_durations.csv");
    f << "stage,duration_ns\n";
    for (std::size_t s = 0; s < a.stage_samples.size(); ++s) {
      for (const std::int64_t d : a.stage_samples[s]) f << trace::kStageNames[s] << ',' << d << '\n';
    }
    if (!f) {
      error = dir + "/stage_durations.csv: cannot write";
      return false;
    }
  }
  std::ofstream f(dir + "/command_chain.csv");
  f << "id,tick_sim_ns,command_sim_ns,llc_sim_ns,motor_sim_ns,thrust_sim_ns,estimate_to_command_ns,"
       "command_to_send_ns,serial_tx_ns\n";
  const auto cell = [&f](bool has, std::int64_t v) {
    f << ',';
    if (has) f << v;
  };
  for (const trace::CommandChain& c : a.chains) {
    f << c.id;
    cell(c.has_tick, c.tick_sim_ns);
    cell(c.has_send || c.has_tick, c.sim_send);
    cell(c.has_llc, c.sim_llc);
    cell(c.has_motor, c.sim_motor);
    cell(c.has_thrust, c.sim_thrust);
    cell(c.has_estimate && c.has_command, c.t_command - c.t_estimate_end);
    cell(c.has_command && c.has_send, c.t_send - c.t_command);
    cell(c.has_queued && c.has_written, c.t_written - c.t_queued);
    f << '\n';
  }
  if (!f) {
    error = dir + "/command_chain.csv: cannot write";
    return false;
  }
  return true;
}

// Plots are drawn by a Python script with Debian's matplotlib, started without a shell (no quoting of paths).
void plot(const TraceAnalysis& a, const std::string& dir, const std::string& source_dir, std::FILE* text) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::string error;
  if (ec) {
    std::fprintf(stderr, "agi trace report: no plots (cannot create %s: %s)\n", dir.c_str(), ec.message().c_str());
    return;
  }
  if (!writeCsvs(a, dir, error)) {
    std::fprintf(stderr, "agi trace report: no plots (%s)\n", error.c_str());
    return;
  }
  const std::string python = "/usr/bin/python3";
  const std::string script = source_dir + "/tools/plots/plot_trace.py";
  if (!fs::exists(python) || !fs::exists(script)) {
    std::fprintf(stderr, "agi trace report: no plots (%s or %s missing); CSVs in %s\n", python.c_str(),
                 script.c_str(), dir.c_str());
    return;
  }
  rt::ChildProcess p;
  const std::string log = dir + "/plot_trace.log";
  if (!p.start({python, script, dir}, log, log, error) || !p.waitFor(120.0) || p.exitCode() != 0) {
    p.terminate();
    std::fprintf(stderr, "agi trace report: plotting failed (%s; is python3-matplotlib installed?), see %s\n",
                 error.empty() ? p.exitDescription().c_str() : error.c_str(), log.c_str());
    return;
  }
  std::fprintf(text, "  plots: %s/trace_latency.png, %s/command_to_thrust.png\n", dir.c_str(), dir.c_str());
}

struct ReportArgs {
  std::string file, plot_dir;
  bool json = false, no_plot = false, strict = false;
};

int runReport(ReportArgs& r, const std::string& source_dir) {
  const std::string& file = r.file;
  trace::TraceReadOptions read_options;
  read_options.allow_unfinished = !r.strict;
  // With --json, stdout holds the JSON only: the report's text and the plots' lines go to stderr.
  std::FILE* text = r.json ? stderr : stdout;
  const TraceData t = trace::TraceReader::read(file, read_options);  // warnings: printed in the report's text
  const TraceAnalysis a = trace::analyzeTrace(t);
  std::fputs(a.toText(t).c_str(), text);
  if (!r.no_plot) {
    if (r.plot_dir.empty()) r.plot_dir = fs::path(file).replace_extension("").string() + "_report";
    plot(a, r.plot_dir, source_dir, text);
  }
  if (r.json) std::printf("%s\n", a.toJson(t).c_str());
  std::fflush(stdout);
  return 0;
}

}  // namespace

int runTraceCommand(const std::vector<std::string>& args, const std::string& source_dir) {
  auto app = cli::makeApp("agi trace", "What a flight's execution trace says (agi fly --trace writes one).");
  app->require_subcommand(1);
  ExportArgs e;
  CLI::App* exp = app->add_subcommand("export", "the trace as Chrome Trace Event JSON (ui.perfetto.dev, "
                                                "chrome://tracing, speedscope)");
  exp->add_option("FILE", e.file, "the trace (e.g. out/race/flight.trace)")->required();
  exp->add_option("--format", e.format, "output format")->check(CLI::IsMember({"chrome"}))->type_name("chrome");
  exp->add_option("-o,--out", e.out, "output file (default: FILE with the extension .json)")->type_name("OUT.json");
  exp->add_flag("--no-sample-flows", [&e](std::int64_t) { e.options.sample_flows = false; },
                "no flow arrows from a sample to the tick that used it");
  ReportArgs r;
  CLI::App* rep = app->add_subcommand("report", "per-stage latencies, command-to-thrust times, overruns and drops, "
                                                "with CSVs and plots");
  rep->add_option("FILE", r.file, "the trace (e.g. out/race/flight.trace)")->required();
  rep->add_flag("--json", r.json, "one line of JSON on stdout (the text goes to stderr)");
  rep->add_option("--plot-dir", r.plot_dir, "where the CSVs and plots go (default: FILE without extension + _report)")
      ->type_name("DIR");
  rep->add_flag("--no-plot", r.no_plot, "no CSVs, no plots");
  rep->add_flag("--strict", r.strict, "refuse a file without footer (default: read it with a warning)");
  if (const std::optional<int> code = cli::parse(*app, args)) return *code;
  if (exp->parsed()) return runExport(e);
  return runReport(r, source_dir);
}

}  // namespace agi
