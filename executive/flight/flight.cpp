// A flight composed from its configuration file: every section loaded and validated before anything runs.
#include "executive/flight/flight.hpp"

#include <filesystem>

#include "executive/flight/mission_reference.hpp"

namespace agi {

std::unique_ptr<Flight> Flight::fromFile(const std::string& path, const std::string& pipeline_file) {
  registerIpcEstimator();  // `type: ipc` pipelines (idempotent)
  ParamFileLog opened;  // the files the loaders open: what an input log records
  const ParamNode root = ParamNode::fromFile(path);
  std::unique_ptr<Flight> f(new Flight());
  f->name_ = std::filesystem::path(path).stem().string();
  f->config_path_ = path;
  f->pipeline_file_ = pipeline_file;
  f->record_inputs_ = root.get<bool>("record_inputs", false);
  if (root.has("trace")) f->trace_ = trace::TraceWriterOptions::fromParams(root.child("trace"));
  // IPC first: the daemon and this process's registration must exist before a pipeline subscribes.
  if (root.has("ipc")) f->ipc_ = std::make_unique<IpcSession>(IpcSessionParams::fromParams(root.child("ipc")));
  f->model_ = QuadrotorModel::fromFile(root.getPath("quadrotor"));
  // A vehicle elsewhere (vehicle_session.hpp): its simulator and sensors live in its own process.
  if (root.has("vehicle")) f->vehicle_ = std::make_unique<VehicleSession>(VehicleParams::fromParams(root.child("vehicle")));
  std::unique_ptr<Simulator> simulator;
  if (!f->vehicle_) {
    simulator = std::make_unique<Simulator>(Simulator::fromParams(root.childOrFile("simulator"), f->model_));
  }
  // Simulated sensors (optional): without them every estimator gets the simulator's true state only.
  std::unique_ptr<SensorSuite> sensors;
  if (root.has("sensors") && simulator) {
    sensors = std::make_unique<SensorSuite>(SensorSuite::fromParams(root.childOrFile("sensors"), simulator->params().dt));
  }
  BridgeTargets targets;
  targets.simulator = simulator.get();
  targets.quadrotor = &f->model_;  // the flight's vehicle model: every bridge's thrust map and mass
  if (f->vehicle_) {
    targets.serial = &f->vehicle_->link();
    targets.serial_status = &f->vehicle_->status();
    targets.byte_sink = &f->vehicle_->link();  // sbus frames and offboard packets go over the same line
  }
  const ExecutiveParams exec_params = ExecutiveParams::fromParams(root.childOrFile("executive"));
  const PilotParams pilot_params = PilotParams::fromParams(root.childOrFile("pilot"));
  const ParamNode own_pipeline = root.childOrFile("pipeline");  // read even when replaced: root.finish() checks
  auto pipeline = Pipeline::fromParams(pipeline_file.empty() ? own_pipeline : ParamNode::fromFile(pipeline_file),
                                       f->model_, targets, 1.0 / exec_params.rate_hz);
  // Guard and backup pipeline (both optional; guard.hpp, pilot.hpp).
  std::unique_ptr<Pipeline> backup;
  if (root.has("backup_pipeline"))
    backup = Pipeline::fromParams(root.childOrFile("backup_pipeline"), f->model_, targets,
                                  1.0 / exec_params.rate_hz);
  std::optional<GuardParams> guard;
  std::optional<ParamNode> guard_node;
  if (root.has("guard")) {
    guard_node.emplace(root.childOrFile("guard"));
    guard = GuardParams::fromParams(*guard_node);
    guard_node->require(guard->watch == PipelineId::kPrimary || backup, "watch",
                        "primary: there is no backup_pipeline whose estimate the guard could watch");
  }

  const ParamNode mission = root.child("mission");
  if (mission.has("track")) f->track_ = Track::fromFile(mission.getPath("track"));
  std::shared_ptr<const Reference> reference =
      makeMissionReference(mission.child("reference"), f->model_, f->track_ ? &*f->track_ : nullptr);
  const MissionParams mission_params = MissionParams::fromParams(mission);
  mission.finish();
  root.finish();

  // The vehicle starts on the ground below the reference's start, facing its heading.
  const Setpoint start = reference->start();
  const double ground = simulator ? simulator->params().ground_height : 0.0;  // a vehicle elsewhere: z = 0
  QuadState initial = QuadState::hoverAt(Vector3(start.state.p.x(), start.state.p.y(), ground), yawOf(start.state.q));
  if (simulator && !usable(simulator->reset(initial))) {
    throw ConfigError(path + ": the simulator rejected the initial state");
  }
  f->initial_ = initial;
  // The guard watches from take-off on: the box must hold the start on the ground and the take-off above it.
  if (guard) {
    const Vector3 lifted = initial.p + Vector3(0.0, 0.0, pilot_params.takeoff_height);
    guard_node->child("box").require(guard->contains(initial.p) && guard->contains(lifted), "min",
                                     "a box that holds the start on the ground and the take-off above it");
  }

  f->takeoff_height_ = pilot_params.takeoff_height;
  auto pilot = std::make_unique<Pilot>(pilot_params, f->model_, std::move(pipeline), std::move(backup), guard);
  f->executive_ = std::make_unique<Executive>(exec_params, std::move(simulator), std::move(pilot));
  if (f->vehicle_) f->executive_->setMeasurementSource(&f->vehicle_->source());
  if (sensors) {
    sensors->reset();
    f->executive_->setSensors(std::move(sensors));
  }
  if (f->ipc_) {
    IpcTapOptions tap;
    tap.sensors = f->ipc_->params().publish_sensors;
    tap.commands = f->ipc_->params().publish_commands;
    tap.telemetry = f->ipc_->params().publish_telemetry;
    tap.instance = f->ipc_->params().instance.c_str();
    f->ipc_tap_ = std::make_unique<IpcTap>(tap);
    f->executive_->setTickTap(f->ipc_tap_.get());
    f->ipc_estimator_ = dynamic_cast<IpcEstimator*>(&f->executive_->pilot().primary().estimator());
    if (!f->ipc_->params().perception.empty()) {
      f->detections_ = std::make_unique<DetectionMonitor>(CameraSetup::fromFile(f->ipc_->params().perception));
    }
  }
  f->mission_ = std::make_unique<Mission>(mission_params, std::move(reference));
  // Room for the whole mission at the tick rate: the log never reallocates during the flight.
  f->log_ = std::make_unique<FlightLog>(static_cast<std::size_t>(mission_params.timeout * exec_params.rate_hz) + 16);
  f->opened_files_ = opened.files();
  return f;
}

FlightLogRow Flight::logRow(const TickTelemetry& r) {
  FlightLogRow row;
  row.t = r.t;
  row.pilot = r.pilot;
  row.truth = r.truth;
  row.estimate_p = r.estimate_p;
  row.estimate_q = r.estimate_q;
  row.reference = r.reference;
  row.command = r.command;
  row.rotor_speeds = r.rotor_speeds;
  row.pipeline = r.pipeline;
  row.guard = r.guard;
  return row;
}

}  // namespace agi
