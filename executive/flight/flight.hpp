#pragma once
// A simulated flight as `agi fly CONFIG` runs it: the configuration file composed into a quadrotor model,
// a simulator, a pipeline, a pilot, an executive and a mission; flown to its end; summarised and logged.
//
// Configuration keys (one YAML file; relative paths resolve against the folder of that file):
//   quadrotor: path of a hardware/quads/*.yaml file
//   simulator: see modules/sim/README.md
//   executive: {rate_hz, realtime, rt: {cpu, priority, ...}} (see executive.hpp, rt_thread.hpp)
//   pilot:     see PilotParams
//   pipeline:  {estimator, sampler, controller, bridge}, each with its `type:`
//   backup_pipeline: optional, the same schema: what the guard switches to (or switch_pipeline asks for)
//   guard:     optional, see GuardParams (guard.hpp): box, watch, max_speed, max_tilt_deg, max_stale
//   mission:   {reference: {type: ...}, track: optional gates to judge, hover_before, hover_after, land, timeout,
//               max_error (2 m), arm_after, armed_idle}
// Verdict: completed only when the mission ran to its end, the vehicle rose at least half its take-off height,
// the position error over the reference stayed finite and within mission.max_error, and every gate was passed;
// any other ending names why (FlightVerdict.* tests).
//   vehicle:   optional, see vehicle_session.hpp: the vehicle lives in another process behind a serial line
//              (`agi firmware`): no simulator here, the pipelines' `bridge: {type: serial}`, measurements from the
//              link's feedback and the vehicle's mocap datagrams; real-time flights only
//   ipc:       optional, see ipc_session.hpp: the iceoryx daemon, the processes beside the flight (an external
//              estimator: a pipeline's `estimator: {type: ipc}`), what the tick publishes; real-time flights only
//   trace:     optional {drain_period_ms, block_records}: write the execution trace to <out>/flight.trace
//              (rt_tools/trace; `agi trace report|export`), as `agi fly --trace` does
//   record_inputs: optional, false by default: write the pilot's inputs to <out>/flight_inputs.bin for
//              `agi replay` (input_log.hpp; lockstep flights only), as `agi fly --record-inputs` does
#include <memory>
#include <optional>
#include <string>

#include "executive/runtime/executive.hpp"
#include "executive/ipc_links/detection_monitor.hpp"
#include "executive/flight/flight_log.hpp"
#include "executive/ipc_links/ipc_estimator.hpp"
#include "executive/ipc_links/ipc_session.hpp"
#include "executive/ipc_links/ipc_tap.hpp"
#include "executive/flight/mission.hpp"
#include "executive/flight/vehicle_session.hpp"
#include "modules/references/track.hpp"
#include "rt_tools/trace/trace_file.hpp"

namespace agi {

struct FlightSummary {
  std::string name;
  bool completed{false};
  std::string failure;          ///< why the flight did not complete (empty if it did)
  double rmse_m{NAN};           ///< position RMSE over the reference [m]
  double max_err_m{NAN};        ///< largest position error over the reference [m]
  double est_rmse_m{NAN};       ///< estimate's position error against the truth over the reference, RMSE [m]
  double est_att_rmse_deg{NAN}; ///< estimate's attitude error (angle of the rotation between them), RMSE [deg]
  double max_speed_mps{0.0};    ///< top speed over the reference [m/s]
  double peak_acc_mps2{0.0};    ///< largest |dv/dt| over the reference [m/s^2]
  double max_thrust_n{0.0};     ///< largest collective thrust (sum of the rotors' thrusts) over the reference [N]
  double max_rotor_command_n{0.0};  ///< largest single-rotor thrust commanded over the reference [N]
  std::size_t gates_passed{0};
  std::size_t gates_total{0};
  /// Command latency of this flight's own path to the rotors (dead time and first-order lag of a collective-thrust
  /// step, the latency stand run through that path: executive/flight/path_latency_stand.hpp); set by `agi
  /// compare`, NaN otherwise.
  double dead_time_ms{NAN};
  double tau_ms{NAN};
  std::string controller;       ///< the pipeline's cascade, e.g. "mpc+indi"
  rt::LatencyStats outer_time;  ///< outer controller compute time per call, whole flight
  rt::LatencyStats inner_time;  ///< inner controller compute time per call (count 0 without one)
  std::string guard;            ///< why the guard tripped (empty when it did not)
  unsigned pipeline_switches{0};
  double reference_duration_s{NAN};
  double flight_time_s{NAN};    ///< take-off to touchdown [s]
  unsigned long ticks{0};
  double wall_time_s{0.0};
  std::string log_dir;
  std::string inputs_file;      ///< the input log (empty when not recorded)
  std::string trace_file;       ///< the execution trace (empty when not traced)
  // IPC flights (ipc: section): the processes beside the flight and the primary's IPC estimator.
  std::string ipc_processes;    ///< "estimator: 2 starts (last: killed by signal 9 (Killed)); ..." (empty: none)
  std::uint64_t ipc_estimates{0};     ///< estimates taken from the other process
  std::uint64_t ipc_stale_ticks{0};   ///< ticks that found the newest one older than max_age
  unsigned returns_to_primary{0};     ///< switch_pipeline(primary) after a stale trip, once estimates were fresh
  std::string detections;             ///< DetectionMonitor::summary() (empty without ipc.perception)
  // Vehicle flights (vehicle: section): the serial link and what each side did.
  std::string link_json;              ///< a JSON object (empty: no vehicle)
  std::string link_text;              ///< the same as lines for toText()

  std::string toJson() const;
  std::string toText() const;
};

struct FlightOptions {
  std::optional<bool> realtime;  ///< overrides executive.realtime
  std::string out_dir;           ///< where the log goes; empty: out/<config name>
  bool progress{true};           ///< progress lines on stderr
  bool record_inputs{false};     ///< write <out>/flight_inputs.bin (also the configuration's `record_inputs`)
  bool trace{false};             ///< write <out>/flight.trace (also the configuration's `trace:` section)
};

class Flight {
 public:
  /// Loads and validates everything; throws ConfigError naming file, key and value. A non-empty
  /// `pipeline_file` replaces the configuration's `pipeline` section (agi compare flies one mission with several).
  static std::unique_ptr<Flight> fromFile(const std::string& path, const std::string& pipeline_file = "");

  /// Flies the mission to its end (or failure) and writes the log. Lockstep by default; with `realtime` the tick
  /// runs on the real-time loop, paced to wall time, and this thread drains telemetry and runs the mission.
  FlightSummary run(const FlightOptions& options);

  Executive& executive() { return *executive_; }
  /// The vehicle lives in another process (a `vehicle:` section): real time only.
  bool hasVehicle() const { return vehicle_ != nullptr; }
  const Reference& reference() const { return mission_->reference(); }
  const QuadrotorModel& model() const { return model_; }
  /// The IPC set-up (ipc: section), or null.
  IpcSession* ipcSession() { return ipc_.get(); }

 private:
  Flight() = default;
  FlightSummary summarise(double wall_time_s) const;
  void runLockstep(const FlightOptions& options);
  void runRealtime(const FlightOptions& options);
  /// Non-RT, from the real-time run's loop: restarts dead processes, returns to the primary pipeline.
  void superviseIpc(double* fresh_since);
  void progress(const TickTelemetry& row) const;
  void summariseVehicle(FlightSummary* s) const;
  static FlightLogRow logRow(const TickTelemetry& row);

  // Declared first, destroyed last: the executive's ports (IPC estimator, tap, serial bridges) go before the
  // runtime, RouDi and the vehicle's link.
  std::unique_ptr<VehicleSession> vehicle_;
  QuadState initial_;  ///< where the vehicle stands at the start
  double takeoff_height_{1.0};  ///< the pilot's take-off height [m] (a flight that never rose half of it did not fly)
  std::unique_ptr<IpcSession> ipc_;
  std::unique_ptr<IpcTap> ipc_tap_;
  IpcEstimator* ipc_estimator_{nullptr};  ///< the primary pipeline's, when it is `type: ipc`
  std::unique_ptr<DetectionMonitor> detections_;  ///< ipc.perception: detections scored against the truth
  unsigned returns_to_primary_{0};
  std::string name_;
  std::string config_path_;    ///< the file fromFile() read, and the pipeline file that replaced its section
  std::string pipeline_file_;
  std::vector<std::string> opened_files_;  ///< what the loaders opened building this flight (the input log's files)
  bool record_inputs_{false};  ///< the configuration's `record_inputs`
  std::optional<trace::TraceWriterOptions> trace_;  ///< the configuration's `trace:` section
  QuadrotorModel model_;
  std::unique_ptr<Executive> executive_;
  std::unique_ptr<Mission> mission_;
  std::optional<Track> track_;
  std::unique_ptr<FlightLog> log_;
};

}  // namespace agi
