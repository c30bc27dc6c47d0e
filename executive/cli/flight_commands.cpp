// `agi fly`, `agi plan`, `agi check`: a configuration flown, its reference described, or only loaded.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "executive/cli/commands.hpp"
#include "executive/flight/flight.hpp"
#include "modules/core/bounded_file.hpp"
#include "modules/references/reference_report.hpp"
#include "modules/references/sampled_reference.hpp"
#include "modules/references/trajectory_csv.hpp"
#include "rt_tools/command_line.hpp"
#include "rt_tools/json_text.hpp"

namespace agi::cli {
namespace {

// Plots are made by a Python script with Debian's matplotlib, after the flight, off any real-time path.
void plotFlight(const std::string& dir, std::FILE* text) {
  const std::string python = "/usr/bin/python3";
  const std::string script = std::string(AGI_SOURCE_DIR) + "/tools/plots/plot_flight.py";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(script)) {
    std::fprintf(stderr, "agi fly: no plot (%s or %s missing)\n", python.c_str(), script.c_str());
    return;
  }
  const std::string cmd = python + " '" + script + "' '" + dir + "' > /dev/null";
  if (std::system(cmd.c_str()) == 0) {
    std::fprintf(text, "  plot: %s/flight.png\n", dir.c_str());
  } else {
    std::fprintf(stderr, "agi fly: plotting failed (is python3-matplotlib installed?)\n");
  }
}

}  // namespace

int runFly(const std::vector<std::string>& args) {
  auto app = makeApp("agi fly", "A simulated flight through the executive: the configuration's mission flown to its "
                                "end, its summary printed, its log written.");
  std::string config;
  FlightOptions options;
  bool json = false, quiet = false, no_plot = false, realtime = false;
  app->add_option("CONFIG", config, "the flight's YAML (e.g. configs/race.yaml)")->required();
  app->add_flag("--json", json, "the summary as one line of JSON on stdout (the text goes to stderr)");
  app->add_flag("--realtime", realtime, "tick on the real-time loop, paced to wall time (default: the "
                                        "configuration's executive.realtime)");
  app->add_flag("--quiet", quiet, "no progress lines on stderr");
  app->add_flag("--no-plot", no_plot, "no DIR/flight.png");
  app->add_option("--out", options.out_dir, "where the log goes (default: out/<config name>)")->type_name("DIR");
  app->add_flag("--record-inputs", options.record_inputs,
                "the pilot's inputs to DIR/flight_inputs.bin, for agi replay (lockstep flights only)");
  app->add_flag("--trace", options.trace, "the execution trace to DIR/flight.trace, for agi trace");
  if (const std::optional<int> code = parse(*app, args)) return *code;
  if (realtime) options.realtime = true;
  options.progress = !quiet;

  auto flight = Flight::fromFile(config);
  const FlightSummary summary = flight->run(options);
  std::FILE* text = json ? stderr : stdout;  // with --json, stdout holds the JSON only
  std::fputs(summary.toText().c_str(), text);
  if (!no_plot) plotFlight(summary.log_dir, text);
  if (json) std::printf("%s\n", summary.toJson().c_str());
  return summary.completed ? 0 : 1;
}

int runPlan(const std::vector<std::string>& args) {
  auto app = makeApp("agi plan", "What the configuration's reference asks of the vehicle (duration, speed, "
                                 "acceleration, thrust, body rates, height), before flying it; optionally as CSV.");
  std::string config, csv;
  double dt = 0.01;
  bool json = false;
  app->add_option("CONFIG", config, "the flight's YAML (e.g. configs/race.yaml)")->required();
  app->add_option("--csv", csv, "write the sampled reference to FILE (the 30-column trajectory CSV)")
      ->type_name("FILE");
  // Faster than the executive's highest rate (10 kHz) samples nothing new; the CSV must stay readable as a sampled
  // reference (kConfigFileLimit), which bounds the rows below.
  app->add_option("--dt", dt, "sample period of the CSV [s]")->check(inRange(1e-4, 1.0))->type_name("S");
  app->add_flag("--json", json, "the figures as one line of JSON on stdout (the text goes to stderr)");
  if (const std::optional<int> code = parse(*app, args)) return *code;

  auto flight = Flight::fromFile(config);
  const Reference& ref = flight->reference();
  const ReferenceReport report = reportReference(ref, flight->model());
  std::FILE* text = json ? stderr : stdout;
  std::fprintf(text, "reference of %s (%s):\n%s", config.c_str(), ref.name(), report.toText(flight->model()).c_str());
  std::size_t rows = 0;
  if (!csv.empty()) {
    const double span = std::isfinite(ref.duration()) ? ref.duration() : 10.0;
    const double samples = std::floor(span / dt + 1e-9) + 1.0;
    if (samples > static_cast<double>(kMaxPlanRows)) {
      std::fprintf(stderr,
                   "agi plan: --dt: %g s over the reference's %.3f s gives %.0f rows: expected at most %zu rows "
                   "(a CSV a sampled reference reads back, at most 64 MiB), so --dt >= %.6f s\n%s\n",
                   dt, span, samples, kMaxPlanRows, span / static_cast<double>(kMaxPlanRows - 1),
                   usageLine(*app).c_str());
      return 2;
    }
    std::vector<Setpoint> points;
    points.reserve(static_cast<std::size_t>(samples));
    // t from the index, not summed: no drift and a known count.
    for (std::size_t i = 0; i < static_cast<std::size_t>(samples); ++i) {
      Setpoint s;
      ref.sample(std::min(static_cast<double>(i) * dt, span), &s);
      points.push_back(s);
    }
    writeTrajectoryCsv(csv, SampledReference::rowsFromSetpoints(points, flight->model()));
    rows = points.size();
    std::fprintf(text, "  written: %s (%zu rows, every %.3f s)\n", csv.c_str(), rows, dt);
  }
  if (json) {
    json::Json j;
    j["config"] = config;
    j["reference"] = ref.name();
    j["duration_s"] = report.duration;
    j["max_speed_mps"] = report.max_speed;
    j["max_acceleration_mps2"] = report.max_acceleration;
    j["min_collective_thrust_n"] = report.min_collective_thrust;
    j["max_collective_thrust_n"] = report.max_collective_thrust;
    j["min_rotor_thrust_n"] = report.min_rotor_thrust;
    j["max_rotor_thrust_n"] = report.max_rotor_thrust;
    j["max_body_rate_radps"] = {report.max_body_rate.x(), report.max_body_rate.y(), report.max_body_rate.z()};
    j["min_height_m"] = report.min_height;
    j["samples"] = report.samples;
    j["csv"] = json::stringOrNull(csv);
    j["csv_rows"] = rows;
    std::printf("%s\n", json::line(j).c_str());
  }
  return 0;
}

int runCheck(const std::vector<std::string>& args) {
  auto app = makeApp("agi check", "Load and validate configurations without flying them (the first bad value stops "
                                  "with its file, key, value and what was expected).");
  std::vector<std::string> configs;
  app->add_option("CONFIG", configs, "the flights' YAML files")->required();
  if (const std::optional<int> code = parse(*app, args)) return *code;
  for (const std::string& config : configs) {
    Flight::fromFile(config);
    std::printf("%s: ok\n", config.c_str());
  }
  return 0;
}

}  // namespace agi::cli
