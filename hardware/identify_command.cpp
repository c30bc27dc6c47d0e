// `agi identify` (declared in hardware/hardware_command.hpp): thrust-stand identification as a command.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "rt_tools/command_line.hpp"

#include "hardware/hardware_command.hpp"
#include "hardware/identify/identify.hpp"
#include "hardware/identify/synthetic_stand.hpp"

namespace agi {

namespace {

// Plots are drawn by a Python script with Debian's matplotlib, after the fit; skipped with a note without them.
void plotIdentify(const std::string& csv, const std::string& dir, bool quiet) {
  const std::string python = "/usr/bin/python3";
  const std::string script = std::string(AGI_HARDWARE_SOURCE_DIR) + "/tools/plots/plot_identify.py";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(script)) {
    std::fprintf(stderr, "agi identify: no plot (%s or %s missing)\n", python.c_str(), script.c_str());
    return;
  }
  const std::string cmd = python + " '" + script + "' '" + csv + "' '" + dir + "/identify.json' '" + dir +
                          "/identify.png' > /dev/null";
  if (std::system(cmd.c_str()) == 0) {
    if (!quiet) std::printf("  plot: %s/identify.png\n", dir.c_str());
  } else {
    std::fprintf(stderr, "agi identify: plotting failed (is python3-matplotlib installed?)\n");
  }
}

}  // namespace

int runIdentifyCommand(const std::vector<std::string>& args) {
  CLI::App app{"Thrust and torque coefficients and the motor time constant from a thrust-stand CSV (columns t [s], "
               "command, rotor_speed [rad/s], thrust [N], torque [N m]), in the quadrotor file's keys.",
               "agi identify"};
  app.set_help_all_flag("--help-all", "Print this help and exit");
  std::string csv;
  bool json = false, no_plot = false;
  std::string out = "out/identify";
  std::string synthesize;
  std::uint64_t seed = hardware::SyntheticStandOptions{}.seed;
  hardware::StepFitOptions fit;
  app.add_option("STAND", csv, "thrust-stand record (CSV with a header row)");
  app.add_flag("--json", json, "write only one line of JSON to stdout (default: off, the text report)");
  app.add_option("--out", out, "folder for identify.json and identify.png")->capture_default_str();
  app.add_flag("--no-plot", no_plot, "do not draw identify.png (default: draw it)");
  app.add_option("--min-step", fit.min_step, "a command change above this fraction of the command range is a step")
      ->check(cli::inRange(1e-3, 1.0))
      ->capture_default_str();
  app.add_option("--tau-max", fit.tau_max, "largest motor time constant searched [s]")
      ->check(cli::inRange(2e-3, 5.0))
      ->capture_default_str();
  app.add_option("--synthesize", synthesize,
                 "write a synthetic record (kingfisher c_t, c_q, tau 35 ms, dead time 3 ms, seeded noise: the "
                 "tests' generator) to this file and exit (default: off)");
  app.add_option("--seed", seed, "noise seed for --synthesize")
      ->check(cli::integerAtLeast(0))
      ->capture_default_str();
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (!synthesize.empty()) {
    hardware::SyntheticStandOptions o;
    o.seed = seed;
    const auto samples = hardware::synthesizeStand(o);
    hardware::writeStandCsv(synthesize, samples);
    std::printf("wrote %s: %zu samples\n", synthesize.c_str(), samples.size());
    return 0;
  }
  if (csv.empty()) {
    std::fprintf(stderr, "agi identify: expected STAND.csv (or --synthesize FILE); see --help\n");
    return 2;
  }
  const auto samples = hardware::readStandCsv(csv);
  const hardware::IdentifyResult result = hardware::identifyStand(samples, fit);
  const std::string js = hardware::identifyJson(result, csv);
  if (json) {
    std::printf("%s\n", js.c_str());
  } else {
    std::printf("%s", hardware::formatIdentify(result, csv).c_str());
  }
  if (!no_plot) {
    std::filesystem::create_directories(out);
    std::ofstream(out + "/identify.json") << js << "\n";
    plotIdentify(csv, out, json);
  }
  return 0;
}

}  // namespace agi
