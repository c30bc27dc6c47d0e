// A composed flight flown: lockstep or on the real-time loop, with its input log, trace and IPC processes; the
// log and summary written at the end.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "executive/flight/flight.hpp"
#include "executive/replay/input_log.hpp"
#include "rt_tools/trace/tracer.hpp"

namespace agi {

void Flight::runLockstep(const FlightOptions& options) {
  Executive& ex = *executive_;
  double next_report = 0.0;
  while (!mission_->done()) {
    mission_->update(ex);
    if (mission_->done()) break;
    const bool alive = ex.tick();
    const Pilot& pilot = ex.pilot();
    const ForwardPass& pass = pilot.lastPass();
    TickTelemetry r;
    r.t = ex.time() - ex.period();
    r.pilot = pilot.state();
    r.pipeline = pilot.activePipeline();
    r.guard = pilot.guardTrip();
    r.truth = ex.tickTruth();  // the state at r.t, which the estimate and the setpoint belong to
    r.estimate_p = pass.estimate.p;
    r.estimate_q = pass.estimate.q;
    r.reference = pass.setpoint;
    r.command = pass.command;
    r.rotor_speeds = ex.tickRotorSpeeds();
    log_->add(logRow(r));
    if (!alive) mission_->update(ex);  // records the crash
    if (options.progress && ex.time() >= next_report) {
      progress(r);
      next_report += 2.0;
    }
  }
}

void Flight::runRealtime(const FlightOptions& options) {
  // The tick runs on the RT thread; this thread is the non-RT side: it drains telemetry into the log, runs the
  // mission (tasks go through the executive's queue) and prints progress.
  Executive& ex = *executive_;
  const RtSetupReport& report = ex.startRealtime();
  if (options.progress) std::fprintf(stderr, "[agi fly] %s", report.toText().c_str());
  double next_report = 0.0;
  auto drain = [&] {
    ex.drainTelemetry([&](const TickTelemetry& r) {
      log_->add(logRow(r));
      if (detections_) detections_->poll(r.truth, r.t);
      if (options.progress && r.t >= next_report) {
        progress(r);
        next_report += 2.0;
      }
    });
  };
  double fresh_since = -1.0;  // monotonic [s] since the IPC estimator's estimates are fresh again after a trip
  while (!mission_->done()) {
    drain();
    mission_->update(ex);
    if (ipc_) superviseIpc(&fresh_since);
    if (vehicle_) vehicle_->poll(ex.status().t);
    if (!ex.realtimeRunning()) {  // the tick ended the loop: a crash
      mission_->update(ex);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (vehicle_) {
    // The vehicle flies on after the mission (a failsafe, a cut link): keep the tick (it sends the failsafe) and
    // the link watch running a little, so that the link loss and the flight controller's failsafe are seen.
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(vehicle_->params().linger);
    while (std::chrono::steady_clock::now() < until && ex.realtimeRunning()) {
      drain();
      vehicle_->poll(ex.status().t);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  ex.stopRealtime();
  drain();
  if (options.progress) {
    const RtLoopStats st = ex.loop()->stats();
    const ExecutiveEdgeStats es = ex.edgeStats();
    std::fprintf(stderr,
                 "[agi fly] real-time loop: %llu ticks, %llu overruns, %llu skipped periods, max wake-up latency "
                 "%.1f us, max compute %.1f us, watchdog trips %llu, task queue full %llu, telemetry dropped %llu\n",
                 static_cast<unsigned long long>(st.ticks), static_cast<unsigned long long>(st.overruns),
                 static_cast<unsigned long long>(st.skipped_periods), 1e-3 * static_cast<double>(st.max_latency_ns),
                 1e-3 * static_cast<double>(st.max_compute_ns), static_cast<unsigned long long>(st.watchdog_trips),
                 static_cast<unsigned long long>(es.task_queue_full),
                 static_cast<unsigned long long>(es.telemetry_dropped));
  }
}

void Flight::superviseIpc(double* fresh_since) {
  ipc_->poll();  // restarts a process that died (restart_after)
  const double after = ipc_->params().return_to_primary_after;
  if (ipc_estimator_ == nullptr || after <= 0.0) return;
  const std::int64_t now_ns = ipc::monotonicNowNs();
  const double now = static_cast<double>(now_ns) * 1e-9;
  const ExecutiveStatus st = executive_->status();
  const bool fresh = ipc_estimator_->fresh(now_ns);
  if (st.pipeline != PipelineId::kBackup || st.guard != GuardTrip::kStale || st.pilot != PilotState::kBackup ||
      !fresh) {
    *fresh_since = -1.0;
    return;
  }
  if (*fresh_since < 0.0) *fresh_since = now;
  if (now - *fresh_since < after) return;
  // The process is back and has been publishing for `after` s: the primary pipeline flies again (the pilot
  // refuses while its estimate would trip the guard at once; then this is tried again).
  if (executive_->submit(Task::switchPipeline(PipelineId::kPrimary)).accepted) ++returns_to_primary_;
  *fresh_since = -1.0;
}

void Flight::progress(const TickTelemetry& r) const {
  std::fprintf(stderr, "[agi fly] t = %6.2f s  pilot %-8s  p = (%6.2f, %6.2f, %5.2f)  |v| = %5.2f m/s\n", r.t,
               toString(r.pilot), r.truth.p.x(), r.truth.p.y(), r.truth.p.z(), r.truth.v.norm());
}

FlightSummary Flight::run(const FlightOptions& options) {
  Executive& ex = *executive_;
  if (options.realtime) ex.setRealtime(*options.realtime);
  const std::string dir = options.out_dir.empty() ? "out/" + name_ : options.out_dir;
  std::filesystem::create_directories(dir);
  // The input log (input_log.hpp): the executive tells the recorder every measurement, task and tick.
  std::unique_ptr<InputRecorder> recorder;
  if (options.record_inputs || record_inputs_) {
    if (ex.params().realtime)
      throw ConfigError(config_path_ + ": record_inputs: inputs are recorded in lockstep flights only (not --realtime)");
    recorder = std::make_unique<InputRecorder>(dir + "/flight_inputs.bin",
                                               RecordedConfig::ofOpenedFiles(config_path_, pipeline_file_, opened_files_),
                                               ex.params().rate_hz, ex.params().outerDivisor());
    ex.setInputObserver(recorder.get());
  }
  if (ipc_) {
    if (!ex.params().realtime) {
      throw ConfigError(config_path_ + ": ipc: a flight with other processes runs in real time (executive.realtime: "
                        "true, or agi fly --realtime): in lockstep the simulation outruns them");
    }
    ipc_->startProcesses(dir);
  }
  if (vehicle_) {
    if (!ex.params().realtime) {
      throw ConfigError(config_path_ + ": vehicle: a flight with its vehicle in another process runs in real time "
                        "(executive.realtime: true, or agi fly --realtime)");
    }
    if (options.progress) std::fprintf(stderr, "[agi fly] starting the vehicle process\n");
    vehicle_->start(dir, initial_);
  }
  // The execution trace: the ticking thread's ring (this thread in lockstep; the RT loop attaches its own) drained
  // by the writer's thread into <out>/flight.trace.
  std::unique_ptr<trace::TraceWriter> tracer;
  if (options.trace || trace_) {
    tracer = std::make_unique<trace::TraceWriter>(trace_.value_or(trace::TraceWriterOptions{}));
    tracer->setMetadata("config", config_path_);
    tracer->setMetadata("rate_hz", std::to_string(ex.params().rate_hz));
    tracer->setMetadata("period_ns", std::to_string(std::llround(ex.period() * 1e9)));
    tracer->setMetadata("realtime", ex.params().realtime ? "true" : "false");
    if (!ex.params().realtime) trace::Tracer::instance().attachThisThread("executive");
    tracer->start(dir + "/flight.trace");
  }
  const auto wall_start = std::chrono::steady_clock::now();
  if (ex.params().realtime) {
    runRealtime(options);
  } else {
    runLockstep(options);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  FlightSummary summary = summarise(wall);
  if (vehicle_) {
    vehicle_->stop();
    summariseVehicle(&summary);
  }
  if (ipc_) {
    ipc_->stopProcesses();
    for (const IpcProcessInfo& p : ipc_->processes()) {
      if (!summary.ipc_processes.empty()) summary.ipc_processes += "; ";
      summary.ipc_processes += p.name + ": " + std::to_string(p.starts) + (p.starts == 1 ? " start" : " starts");
      if (!p.last_exit.empty()) summary.ipc_processes += " (last death: " + p.last_exit + ")";
    }
    if (ipc_estimator_) {
      summary.ipc_estimates = ipc_estimator_->health().received.load();
      summary.ipc_stale_ticks = ipc_estimator_->health().stale_ticks.load();
    }
    summary.returns_to_primary = returns_to_primary_;
    if (detections_) {
      summary.detections = detections_->summary();
      std::string error;
      if (!detections_->writeCsv(dir + "/detections.csv", &error)) std::fprintf(stderr, "agi fly: %s\n", error.c_str());
    }
  }
  if (tracer) {
    tracer->setMetadata("overruns", std::to_string(ex.loop() ? ex.loop()->stats().overruns : 0));
    if (!ex.params().realtime) trace::Tracer::detachThisThread();
    if (!tracer->stop()) throw std::runtime_error("agi fly: trace: " + tracer->error());
    summary.trace_file = dir + "/flight.trace";
  }
  if (recorder) {
    ex.setInputObserver(nullptr);
    recorder->finish();
    summary.inputs_file = recorder->path();
  }

  log_->writeCsv(dir + "/flight_log.csv");
  if (std::isfinite(mission_->referenceStart())) {
    log_->writeTum(dir + "/trajectory.tum", mission_->referenceStart(), mission_->referenceEnd());
    log_->writeReferenceTum(dir + "/reference.tum", mission_->referenceStart(), mission_->referenceEnd());
  }
  summary.log_dir = dir;
  {
    std::FILE* f = std::fopen((dir + "/summary.json").c_str(), "w");
    if (f) {
      std::fprintf(f, "%s\n", summary.toJson().c_str());
      std::fclose(f);
    }
  }
  return summary;
}

}  // namespace agi
