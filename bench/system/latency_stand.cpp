#include "bench/system/latency_stand.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "executive/flight/path_latency_stand.hpp"
#include "modules/core/command.hpp"
#include "modules/core/params.hpp"
#include "modules/core/quadrotor.hpp"
#include "modules/core/state.hpp"
#include "modules/sim/command_delay.hpp"
#include "modules/sim/low_level_controller.hpp"
#include "modules/sim/rotor_model.hpp"
#include "modules/sim/simulator.hpp"
#include "rt_tools/command_line.hpp"
#include "rt_tools/json_text.hpp"
#include "rt_tools/latency_fit.hpp"

namespace agi {

namespace {

struct StandConfig {
  const char* name;
  const char* file;    ///< simulator section, relative to the repository root
  bool rotor_thrusts;  ///< command single-rotor thrusts (else collective thrust + zero body rates)
};

constexpr StandConfig kConfigs[] = {
    {"direct", "configs/common/simulator.yaml", true},
    {"betaflight", "configs/common/simulator_betaflight.yaml", false},
    {"offboard", "configs/common/simulator_offboard.yaml", false},
};

struct Result {
  std::string name;
  LatencyFit fit;
  std::optional<double> true_dead_time;  ///< [s]
  std::optional<double> true_tau;        ///< [s]
};

struct StandOptions {
  double idle{2.0};   ///< [N] collective
  double step{12.0};  ///< [N] collective
};

constexpr double kStepTime = 0.5;      ///< t0 [s]
constexpr double kRecordStart = 0.3;   ///< [s]
constexpr double kRecordAfter = 0.6;   ///< [s] after t0

Command standCommand(const StandConfig& c, double t, double thrust) {
  if (c.rotor_thrusts) return Command::rotorThrusts(t, Vector4::Constant(thrust / 4.0));
  return Command::collectiveThrustBodyRates(t, thrust, Vector3::Zero());
}

Result simulate(const StandConfig& c, const StandOptions& o, const QuadrotorModel& model,
                const std::string& source_dir, LagShape shape) {
  const ParamNode node = ParamNode::fromFile(source_dir + "/" + c.file);
  SimulatorParams params = SimulatorParams::fromParams(node);
  // The load cell: too heavy to lift, resting on the floor (header comment).
  params.ground = true;
  params.disturbance.added_mass = 0.9 * model.collectiveThrustMax() / kGravity - model.mass;
  std::unique_ptr<RotorModel> rotors =
      node.has("rotor_model") ? makeRotorModel(node.child("rotor_model"), model) : nullptr;
  std::unique_ptr<LowLevelController> llc =
      node.has("low_level_controller") ? makeLowLevelController(node.child("low_level_controller"), model, params.dt)
                                       : nullptr;
  node.finish();
  Simulator sim(model, params, std::move(rotors), std::move(llc));
  QuadState start;
  start.t = 0.0;
  if (sim.reset(start, RotorStart::kStopped) != Status::kOk) throw std::runtime_error("simulator reset failed");

  Result r;
  r.name = c.name;
  const auto* delayed = dynamic_cast<const DelayedLowLevelController*>(&sim.lowLevelController());
  r.true_dead_time = delayed ? delayed->delaySteps() * params.dt : 0.0;
  r.true_tau = model.motor_time_constant;

  std::vector<StepSample> samples;
  const double dt = params.dt;
  while (sim.time() < kStepTime + kRecordAfter - 0.5 * dt) {
    const double t = sim.time();
    const double thrust = t >= kStepTime - 0.5 * dt ? o.step : o.idle;
    if (sim.setCommand(standCommand(c, t, thrust)) != Status::kOk) throw std::runtime_error("command rejected");
    if (t >= kRecordStart - 0.5 * dt) samples.push_back({t, thrust, sim.state().f.sum()});
    if (sim.step() == Status::kFailed) throw std::runtime_error("simulator failed");
  }
  if (!sim.onGround()) throw std::runtime_error("the vehicle left the load cell");
  r.fit = fitLatency(samples, shape);
  return r;
}

std::string ms(const std::optional<double>& s) {
  if (!s) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", *s * 1000.0);
  return buf;
}

json::Json msOrNull(const std::optional<double>& s) { return s ? json::Json(*s * 1000.0) : json::Json(nullptr); }

}  // namespace

int runLatencyStandCommand(const std::vector<std::string>& args, const std::string& source_dir) {
  auto app = cli::makeApp("agi latency-stand",
                          "The paper's load-cell latency experiment per simulated configuration (direct, betaflight, "
                          "offboard), or on a CSV of a real stand: dead time and first-order lag.");
  StandOptions o;
  std::string csv;
  std::optional<LagShape> shape;
  bool json = false;
  app->add_option("--step", o.step, "collective thrust of the step [N] (at most 80 % of the rotors' maximum)")
      ->check(cli::positive())->type_name("N");
  app->add_option("--idle", o.idle, "collective thrust before the step [N] (0 < idle < step)")
      ->check(cli::positive())->type_name("N");
  std::string shape_name;
  app->add_option("--shape", shape_name, "what the lag is fitted on: thrust, or speed (sqrt of the force; default: "
                                         "speed in simulation, thrust on a CSV)")
      ->check(CLI::IsMember({"thrust", "speed"}))->type_name("thrust|speed");
  app->add_option("--csv", csv, "fit a real stand's recording: t [s], command [N], force [N], with a header")
      ->type_name("FILE");
  std::vector<std::string> paths;
  app->add_option("--path", paths, "a flight configuration with a vehicle: section: the stand through its real "
                                   "path (vehicle process, line, bridge, flight controller), repeatable")
      ->type_name("CONFIG");
  app->add_flag("--json", json, "the fits as one line of JSON on stdout (the table goes to stderr)");
  if (const std::optional<int> code = cli::parse(*app, args)) return *code;
  if (!shape_name.empty()) shape = shape_name == "thrust" ? LagShape::kThrust : LagShape::kRotorSpeed;

  std::vector<Result> results;
  if (!csv.empty()) {
    const LagShape s = shape.value_or(LagShape::kThrust);
    Result r;
    r.name = csv;
    r.fit = fitLatency(readLoadCellCsv(csv), s);
    results.push_back(r);
  } else if (!paths.empty()) {
    // Through each flight's own path (executive/flight/path_latency_stand.hpp): measured, nothing configured in.
    for (const std::string& config : paths) {
      if (!json) std::fprintf(stderr, "[agi latency-stand] %s: starting its vehicle, stepping the thrust\n", config.c_str());
      const std::string stem = std::filesystem::path(config).stem().string();
      const PathStandResult p = runPathLatencyStand(config, "out/latency_stand/" + stem);
      Result r;
      r.name = stem;
      r.fit = p.fit;
      results.push_back(r);
    }
  } else {
    const QuadrotorModel model = QuadrotorModel::fromFile(source_dir + "/hardware/quads/kingfisher.yaml");
    if (!(o.idle > 0.0 && o.step > o.idle && o.step <= 0.8 * model.collectiveThrustMax())) {
      std::fprintf(stderr, "agi latency-stand: --idle %g, --step %g: expected 0 < --idle < --step <= %.2f N (80 %% of "
                   "4 thrust_max)\n%s\n", o.idle, o.step, 0.8 * model.collectiveThrustMax(), cli::usageLine(*app).c_str());
      return 2;
    }
    for (const StandConfig& c : kConfigs)
      results.push_back(simulate(c, o, model, source_dir, shape.value_or(LagShape::kRotorSpeed)));
  }

  std::FILE* text = json ? stderr : stdout;  // with --json, stdout holds the JSON only
  std::fprintf(text, "%-22s %-7s %10s %10s %10s %10s %8s %8s %8s\n", "config", "shape", "dead [ms]", "true [ms]",
              "tau [ms]", "true [ms]", "F0 [N]", "F1 [N]", "rms");
  for (const Result& r : results) {
    std::fprintf(text, "%-22s %-7s %10s %10s %10s %10s %8.3f %8.3f %8.4f\n", r.name.c_str(),
                r.fit.shape == LagShape::kThrust ? "thrust" : "speed", ms(r.fit.dead_time).c_str(),
                ms(r.true_dead_time).c_str(), ms(r.fit.tau).c_str(), ms(r.true_tau).c_str(), r.fit.force0(),
                r.fit.force1(), r.fit.rms);
  }
  if (json) {
    json::Json configs = json::Json::array();
    for (const Result& r : results) {
      json::Json c;
      c["name"] = r.name;
      c["dead_time_ms"] = msOrNull(r.fit.dead_time);
      c["tau_ms"] = msOrNull(r.fit.tau);
      c["true_dead_time_ms"] = msOrNull(r.true_dead_time);
      c["true_tau_ms"] = msOrNull(r.true_tau);
      configs.push_back(c);
    }
    json::Json j;
    j["configs"] = configs;
    std::printf("%s\n", json::line(j).c_str());
  }
  return 0;
}

}  // namespace agi
