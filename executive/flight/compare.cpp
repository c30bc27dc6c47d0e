#include "executive/flight/compare.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "executive/flight/path_latency_stand.hpp"
#include "rt_tools/command_line.hpp"
#include "rt_tools/json_text.hpp"

namespace agi {
namespace {

std::string stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

std::string describeReference(const Flight& flight) {
  const Reference& ref = flight.reference();
  const Setpoint start = ref.start();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s, %.2f s from (%.2f, %.2f, %.2f)", ref.name(), ref.duration(),
                start.state.p.x(), start.state.p.y(), start.state.p.z());
  return buf;
}

std::string us(std::int64_t ns, std::uint64_t count) {
  if (count == 0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", static_cast<double>(ns) / 1e3);
  return buf;
}

void plot(const std::vector<ComparedFlight>& flights, const CompareOptions& options, std::FILE* text) {
  const std::string python = "/usr/bin/python3";
  const std::string script = options.source_dir + "/tools/plots/plot_compare.py";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(script)) {
    std::fprintf(stderr, "agi compare: no plot (%s or %s missing)\n", python.c_str(), script.c_str());
    return;
  }
  std::string cmd = python + " '" + script + "' '" + options.out_dir + "'";
  for (const ComparedFlight& f : flights) cmd += " '" + f.summary.log_dir + "'";
  cmd += " > /dev/null";
  if (std::system(cmd.c_str()) == 0) {
    std::fprintf(text, "plot: %s/compare.png\n", options.out_dir.c_str());
  } else {
    std::fprintf(stderr, "agi compare: plotting failed (is python3-matplotlib installed?)\n");
  }
}

}  // namespace

std::vector<ComparedFlight> runComparison(const CompareOptions& options) {
  struct Job {
    std::string config, pipeline;
  };
  std::vector<Job> jobs;
  for (const std::string& config : options.configs) {
    if (options.pipelines.empty()) {
      jobs.push_back({config, ""});
    } else {
      for (const std::string& pipeline : options.pipelines) jobs.push_back({config, pipeline});
    }
  }
  // Everything is loaded first, so that a bad file fails before minutes of flying.
  std::vector<std::unique_ptr<Flight>> loaded;
  for (const Job& job : jobs) loaded.push_back(Flight::fromFile(job.config, job.pipeline));

  std::vector<ComparedFlight> results;
  std::set<std::string> labels;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    std::string label = stem(jobs[i].config);
    if (!jobs[i].pipeline.empty()) label.append("@").append(stem(jobs[i].pipeline));
    while (!labels.insert(label).second) label.append("_").append(std::to_string(i));
    if (options.progress) {
      std::fprintf(stderr, "agi compare: [%zu/%zu] %s\n", i + 1, jobs.size(), label.c_str());
    }
    ComparedFlight result;
    result.config = jobs[i].config;
    result.pipeline = jobs[i].pipeline;
    result.reference = describeReference(*loaded[i]);
    FlightOptions fo;
    fo.out_dir = options.out_dir + "/" + label;
    fo.progress = false;
    // Lockstep: every flight sees the same simulated time, whatever the machine does; a vehicle in another
    // process runs in real time (it cannot be stepped).
    const bool vehicle = loaded[i]->hasVehicle();
    fo.realtime = vehicle;
    result.summary = loaded[i]->run(fo);
    result.summary.name = label;
    loaded[i].reset();  // frees the flight's log before the next one
    if (vehicle && options.latency_stand) {
      // The command latency of this flight's own path: the load-cell stand through the same vehicle process, line,
      // bridge and flight controller (path_latency_stand.hpp), after the flight.
      if (options.progress) std::fprintf(stderr, "agi compare: [%zu/%zu] %s: latency stand\n", i + 1, jobs.size(), label.c_str());
      const PathStandResult stand = runPathLatencyStand(jobs[i].config, fo.out_dir + "/latency_stand");
      result.summary.dead_time_ms = 1e3 * stand.fit.dead_time;
      result.summary.tau_ms = 1e3 * stand.fit.tau;
    }
    results.push_back(std::move(result));
  }
  return results;
}

std::string comparisonTable(const std::vector<ComparedFlight>& flights) {
  std::ostringstream os;
  char line[512];
  std::snprintf(line, sizeof line, "%-40s %-20s %-9s %8s %8s %8s %6s %8s %8s %9s %9s %9s %9s\n", "flight",
                "controller", "completed", "rmse[m]", "max[m]", "maxT[N]", "gates", "dead[ms]", "tau[ms]", "outer50",
                "outer99", "inner50", "inner99");
  os << line;
  for (const ComparedFlight& f : flights) {
    const FlightSummary& s = f.summary;
    std::string gates = "-";
    if (s.gates_total > 0) gates = std::to_string(s.gates_passed).append("/").append(std::to_string(s.gates_total));
    const auto ms = [](double v) {
      char b[32];
      if (std::isfinite(v)) {
        std::snprintf(b, sizeof b, "%.1f", v);
      } else {
        std::snprintf(b, sizeof b, "-");
      }
      return std::string(b);
    };
    std::snprintf(line, sizeof line, "%-40s %-20s %-9s %8.3f %8.3f %8.1f %6s %8s %8s %9s %9s %9s %9s\n",
                  s.name.c_str(), s.controller.c_str(), s.completed ? "yes" : "NO", s.rmse_m, s.max_err_m,
                  s.max_thrust_n, gates.c_str(), ms(s.dead_time_ms).c_str(), ms(s.tau_ms).c_str(),
                  us(s.outer_time.p50_ns, s.outer_time.count).c_str(),
                  us(s.outer_time.p99_ns, s.outer_time.count).c_str(),
                  us(s.inner_time.p50_ns, s.inner_time.count).c_str(),
                  us(s.inner_time.p99_ns, s.inner_time.count).c_str());
    os << line;
  }
  os << "(compute times in us per call: outer controller per outer tick, inner controller per tick; p50 and p99;\n"
        " dead time and time constant: the latency stand through each flight's own path, for flights whose vehicle\n"
        " lives in another process)\n";
  std::set<std::string> references;
  for (const ComparedFlight& f : flights) references.insert(f.reference);
  if (references.size() > 1) {
    os << "note: the flights did not fly the same reference:\n";
    for (const ComparedFlight& f : flights) os << "  " << f.summary.name << ": " << f.reference << "\n";
  }
  for (const ComparedFlight& f : flights) {
    if (!f.summary.completed) os << f.summary.name << ": " << f.summary.failure << "\n";
  }
  return os.str();
}

std::string comparisonJson(const std::vector<ComparedFlight>& flights) {
  json::Json list = json::Json::array();
  for (const ComparedFlight& f : flights) {
    json::Json one = json::Json::parse(f.summary.toJson());  // the summary as agi fly writes it, then the inputs
    one["config"] = f.config;
    one["pipeline"] = f.pipeline;
    list.push_back(std::move(one));
  }
  json::Json j;
  j["flights"] = std::move(list);
  return json::line(j);
}

int runCompareCommand(const std::vector<std::string>& args, const std::string& source_dir) {
  auto app = cli::makeApp("agi compare", "One mission, several pipelines (or several configurations): RMSE, max "
                                         "error, peak thrust, gates and controller compute p50/p99 in one table.");
  CompareOptions o;
  o.source_dir = source_dir;
  bool no_plot = false, quiet = false;
  bool no_stand = false;
  app->add_flag("--no-latency-stand", no_stand, "skip the latency stand after each flight with a vehicle process");
  app->add_option("CONFIG", o.configs, "the flights' YAML files (each CONFIG's mission is flown)")->required();
  app->add_option("--pipeline", o.pipelines, "a pipeline file flown on every CONFIG's mission, in place of its own "
                                             "(repeat for several; default: each CONFIG's own pipeline)")
      ->type_name("FILE")->allow_extra_args(false);
  app->add_flag("--json", o.json, "the summaries as one line of JSON on stdout (the table goes to stderr)");
  app->add_option("--out", o.out_dir, "logs go to DIR/<flight>/, the plot to DIR/compare.png")->type_name("DIR");
  app->add_flag("--no-plot", no_plot, "no DIR/compare.png");
  app->add_flag("--quiet", quiet, "no progress lines on stderr");
  if (const std::optional<int> code = cli::parse(*app, args)) return *code;
  o.latency_stand = !no_stand;
  o.plot = !no_plot;
  o.progress = !quiet;
  const std::vector<ComparedFlight> flights = runComparison(o);
  std::FILE* text = o.json ? stderr : stdout;  // with --json, stdout holds the JSON only
  std::fputs(comparisonTable(flights).c_str(), text);
  if (o.plot) plot(flights, o, text);
  if (o.json) std::printf("%s\n", comparisonJson(flights).c_str());
  for (const ComparedFlight& f : flights) {
    if (!f.summary.completed) return 1;
  }
  return 0;
}

}  // namespace agi
