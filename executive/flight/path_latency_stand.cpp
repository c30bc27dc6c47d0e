#include "executive/flight/path_latency_stand.hpp"

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>
#include <vector>

#include "executive/flight/vehicle_session.hpp"
#include "modules/bridges/bridge_registry.hpp"
#include "modules/core/params.hpp"
#include "modules/core/quadrotor.hpp"

namespace agi {
namespace {

// The host's load cell: the truth's rotor thrusts at each tick (the estimator inputs are not needed here).
class LoadCell final : public MeasurementSink {
 public:
  void truth(const QuadState& truth, const Vector4& /*rotor_speeds*/) override {
    force = truth.f.sum();
    valid = truth.f.allFinite();
  }
  void imu(const ImuSample&) override {}
  void pose(const Pose&) override {}
  void rotorSpeeds(const RotorSpeedSample&) override {}
  void battery(const BatterySample&) override {}
  double force{0.0};
  bool valid{false};
};

}  // namespace

PathStandResult runPathLatencyStand(const std::string& config, const std::string& log_dir,
                                    const PathStandParams& params) {
  const ParamNode root = ParamNode::fromFile(config);
  if (!root.has("vehicle")) {
    root.fail("vehicle", "a vehicle: section (the latency stand through a path needs the flight's vehicle process)");
  }
  const QuadrotorModel model = QuadrotorModel::fromFile(root.getPath("quadrotor"));
  VehicleParams vp = VehicleParams::fromParams(root.child("vehicle"));
  vp.args.push_back("--stand");
  vp.cut_link_at = -1.0;
  const ParamNode pipeline = root.childOrFile("pipeline");
  double rate_hz = 500.0;
  if (root.has("executive")) {
    const ParamNode ex = root.childOrFile("executive");
    rate_hz = ex.get<double>("rate_hz", rate_hz);
  }
  const double h = 1.0 / rate_hz;

  VehicleSession session(vp);
  BridgeTargets targets;
  targets.serial = &session.link();
  targets.serial_status = &session.status();
  targets.byte_sink = &session.link();
  targets.quadrotor = &model;
  std::unique_ptr<Bridge> bridge = makeBridge(pipeline.child("bridge"), targets);
  const bool per_rotor = std::string(bridge->name()) == "serial";
  std::filesystem::create_directories(log_dir);
  session.start(log_dir, QuadState::hoverAt(Vector3::Zero()));

  const double t_arm = params.disarmed_s;
  const double t_idle = t_arm + params.armed_s;
  const double t_step = t_idle + params.idle_s;
  const double t_end = t_step + params.record_after_s;
  auto command = [&](double t) {
    if (t < t_arm || t >= t_end) return Command::off(t);
    if (t < t_idle) return Command::rotorThrusts(t, Vector4::Constant(model.thrust_min));
    const double f = t < t_step ? params.idle_n : params.step_n;
    return per_rotor ? Command::rotorThrusts(t, Vector4::Constant(f / 4.0))
                     : Command::collectiveThrustBodyRates(t, f, Vector3::Zero());
  };
  LoadCell cell;
  std::vector<StepSample> samples;
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * h;
    std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                              std::chrono::duration<double>(t)));
    session.source().poll(t, cell);
    const Command c = command(t);
    bridge->send(c);  // as the pilot does: Command::off while disarmed
    const double collective = c.mode == CommandMode::kCollectiveThrustBodyRates ? c.collective_thrust : c.thrusts.sum();
    if (t >= t_step - params.record_before_s && t < t_end && cell.valid) {
      samples.push_back({t, std::max(collective, 0.0), cell.force});
    }
    if (t >= t_end + 0.3) break;  // disarmed frames for a moment, then stop
  }
  session.stop();
  PathStandResult r;
  r.config = config;
  r.samples = samples.size();
  const std::string& report = session.report();
  if (const std::size_t at = report.find("flight controller: "); at != std::string::npos) {
    const std::size_t from = at + std::string("flight controller: ").size();
    r.flight_controller = report.substr(from, report.find('\n', from) - from);
  }
  try {
    r.fit = fitLatency(samples, LagShape::kRotorSpeed, 1e-3, 0.5);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(config + ": latency stand: " + e.what() + " (" + std::to_string(samples.size()) +
                             " samples; the vehicle's report: " + report + ")");
  }
  return r;
}

}  // namespace agi
