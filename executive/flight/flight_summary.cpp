// What a flight did: its summary computed from the log, as text and as JSON.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include "executive/flight/flight.hpp"
#include "rt_tools/json_text.hpp"

namespace agi {

std::string FlightSummary::toJson() const {
  // Key names and order are what readers and tests know (flight.hpp); NaN (nothing flown) is written as null.
  json::Json j;
  j["name"] = name;
  j["completed"] = completed;
  j["failure"] = json::stringOrNull(failure);
  j["rmse_m"] = rmse_m;
  j["max_err_m"] = max_err_m;
  j["est_rmse_m"] = est_rmse_m;
  j["est_att_rmse_deg"] = est_att_rmse_deg;
  j["max_speed_mps"] = max_speed_mps;
  j["max_speed_kmh"] = max_speed_mps * 3.6;
  j["peak_acc_mps2"] = peak_acc_mps2;
  j["peak_acc_g"] = peak_acc_mps2 / kGravity;
  j["gates_passed"] = gates_passed;
  j["gates_total"] = gates_total;
  j["dead_time_ms"] = dead_time_ms;
  j["tau_ms"] = tau_ms;
  j["reference_duration_s"] = reference_duration_s;
  j["flight_time_s"] = flight_time_s;
  j["max_thrust_n"] = max_thrust_n;
  j["max_rotor_command_n"] = max_rotor_command_n;
  j["controller"] = controller;
  j["outer_time"] = json::Json::parse(outer_time.toJson());  // rt_tools' own text, re-read
  j["inner_time"] = json::Json::parse(inner_time.toJson());
  j["guard"] = json::stringOrNull(guard);
  j["pipeline_switches"] = pipeline_switches;
  j["ticks"] = ticks;
  j["wall_time_s"] = wall_time_s;
  j["log_dir"] = log_dir;
  j["inputs"] = json::stringOrNull(inputs_file);
  j["trace"] = json::stringOrNull(trace_file);
  j["ipc_processes"] = json::stringOrNull(ipc_processes);
  j["ipc_estimates"] = ipc_estimates;
  j["ipc_stale_ticks"] = ipc_stale_ticks;
  j["returns_to_primary"] = returns_to_primary;
  j["detections"] = json::stringOrNull(detections);
  j["link"] = link_json.empty() ? json::Json(nullptr) : json::Json::parse(link_json);
  return json::line(j);
}

std::string FlightSummary::toText() const {
  char timing[256];
  const auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1e3; };
  if (inner_time.count > 0) {
    std::snprintf(timing, sizeof timing, "outer p50 %.1f us, p99 %.1f us; inner p50 %.2f us, p99 %.2f us",
                  us(outer_time.p50_ns), us(outer_time.p99_ns), us(inner_time.p50_ns), us(inner_time.p99_ns));
  } else {
    std::snprintf(timing, sizeof timing, "p50 %.1f us, p99 %.1f us", us(outer_time.p50_ns), us(outer_time.p99_ns));
  }
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "flight %s: %s%s\n"
                "  position error over the reference: RMSE %.3f m, max %.3f m\n"
                "  estimation error over the reference: position RMSE %.4f m, attitude RMSE %.3f deg\n"
                "  gates passed: %zu of %zu\n"
                "  controller %s: compute %s; peak thrust %.1f N\n"
                "  top speed %.2f m/s (%.1f km/h), peak acceleration %.2f m/s^2 (%.2f g)\n"
                "  reference %.2f s, flight (take-off to touchdown) %.2f s\n"
                "  ticks %lu, wall time %.3f s (%.0fx real time)\n"
                "  log: %s\n",
                name.c_str(), completed ? "completed" : "NOT completed", failure.empty() ? "" : (" (" + failure + ")").c_str(),
                rmse_m, max_err_m, est_rmse_m, est_att_rmse_deg, gates_passed, gates_total, controller.c_str(), timing, max_thrust_n, max_speed_mps, max_speed_mps * 3.6, peak_acc_mps2,
                peak_acc_mps2 / kGravity, reference_duration_s, flight_time_s, ticks, wall_time_s,
                wall_time_s > 0.0 ? flight_time_s / wall_time_s : 0.0, log_dir.c_str());
  std::string text = buf;
  if (std::isfinite(dead_time_ms)) {
    std::snprintf(buf, sizeof buf,
                  "  command latency (the latency stand through this flight's path): dead time %.1f ms, time "
                  "constant %.1f ms\n",
                  dead_time_ms, tau_ms);
    text += buf;
  }
  if (!inputs_file.empty()) text += "  inputs: " + inputs_file + " (agi replay " + inputs_file + ")\n";
  if (!trace_file.empty()) text += "  trace: " + trace_file + " (agi trace report " + trace_file + ")\n";
  if (!ipc_processes.empty()) {
    text += "  ipc: " + ipc_processes + "; estimates taken " + std::to_string(ipc_estimates) + ", stale ticks " +
            std::to_string(ipc_stale_ticks) + ", returns to the primary " + std::to_string(returns_to_primary) + "\n";
  }
  if (!detections.empty()) text += "  detections: " + detections + "\n";
  text += link_text;
  return text;
}

FlightSummary Flight::summarise(double wall_time_s) const {
  FlightSummary s;
  s.name = name_;
  s.ticks = executive_->status().ticks;
  s.wall_time_s = wall_time_s;
  s.reference_duration_s = mission_->reference().duration();
  const Pipeline& pipeline = executive_->pilot().primary();  // the backup is the guard's business
  s.controller = pipeline.cascadeName();
  s.outer_time = pipeline.outerTimes().summarize();
  s.inner_time = pipeline.innerTimes().summarize();
  s.guard = executive_->pilot().guardReason();
  s.pipeline_switches = executive_->pilot().pipelineSwitches();
  const double t0 = mission_->referenceStart();
  const double t1 = mission_->referenceEnd();
  double sum_sq = 0.0;
  double est_sq = 0.0;
  double att_sq = 0.0;
  std::size_t n = 0;
  double max_err = 0.0;
  std::optional<GateJudge> judge;
  if (track_) judge.emplace(*track_);
  for (const FlightLogRow& r : log_->rows()) {
    if (!(r.t >= t0 && r.t <= t1)) continue;
    const double e = (r.truth.p - r.reference.state.p).norm();
    sum_sq += e * e;
    est_sq += (r.estimate_p - r.truth.p).squaredNorm();
    const double att = r.estimate_q.normalized().angularDistance(r.truth.q.normalized());
    att_sq += att * att;
    ++n;
    max_err = std::max(max_err, e);
    s.max_speed_mps = std::max(s.max_speed_mps, r.truth.v.norm());
    s.peak_acc_mps2 = std::max(s.peak_acc_mps2, r.truth.a.norm());
    s.max_thrust_n = std::max(s.max_thrust_n, r.truth.f.sum());
    if (r.command.mode == CommandMode::kRotorThrusts) {
      s.max_rotor_command_n = std::max(s.max_rotor_command_n, r.command.thrusts.maxCoeff());
    }
    if (judge) judge->add(r.truth.p);
  }
  if (n > 0) {
    s.rmse_m = std::sqrt(sum_sq / static_cast<double>(n));
    s.est_rmse_m = std::sqrt(est_sq / static_cast<double>(n));
    s.est_att_rmse_deg = std::sqrt(att_sq / static_cast<double>(n)) * 180.0 / std::numbers::pi;
    s.max_err_m = max_err;
  }
  if (judge) {
    s.gates_passed = judge->passed();
    s.gates_total = judge->total();
  }
  s.flight_time_s = mission_->landedTime() - mission_->takeoffTime();
  s.failure = mission_->failure();
  if (s.failure.empty() && !mission_->done()) s.failure = "mission did not finish";
  if (s.failure.empty() && n == 0) s.failure = "the reference was never flown";
  // An honest verdict: the vehicle flew (rose at least half its take-off height), the error was finite and
  // within the mission's bound.
  double highest = -std::numeric_limits<double>::infinity();
  for (const FlightLogRow& r : log_->rows()) highest = std::max(highest, r.truth.p.z());
  if (s.failure.empty() && !(highest - initial_.p.z() >= 0.5 * takeoff_height_)) {
    char why[160];
    std::snprintf(why, sizeof why, "the vehicle never took off (highest %.2f m above its start, take-off height %.2f m)",
                  highest - initial_.p.z(), takeoff_height_);
    s.failure = why;
  }
  if (s.failure.empty() && !(std::isfinite(s.rmse_m) && std::isfinite(s.max_err_m))) {
    s.failure = "the position error over the reference is not finite";
  }
  if (s.failure.empty() && s.max_err_m > mission_->params().max_error) {
    char why[160];
    std::snprintf(why, sizeof why, "position error %.3f m over the reference beyond the bound %.3f m (mission.max_error)",
                  s.max_err_m, mission_->params().max_error);
    s.failure = why;
  }
  if (s.failure.empty() && judge && s.gates_passed < s.gates_total) {
    s.failure = "passed " + std::to_string(s.gates_passed) + " of " + std::to_string(s.gates_total) + " gates";
  }
  s.completed = s.failure.empty();
  return s;
}

void Flight::summariseVehicle(FlightSummary* s) const {
  const links::SerialLinkCounters c = vehicle_->link().counters();
  const VehicleLinkLoss loss = vehicle_->source().linkLoss();
  const links::MocapReceiverCounters m = vehicle_->mocapCounters();
  const auto u = [](std::uint64_t v) { return std::to_string(v); };
  const auto number = [](double v) { return std::isfinite(v) ? json::Json(v) : json::Json(nullptr); };
  json::Json j;
  j["tx_bytes"] = c.tx_bytes;
  j["tx_frames"] = c.tx_frames;
  j["tx_dropped"] = c.tx_dropped;
  j["tx_write_errors"] = c.tx_write_errors;
  j["rx_bytes"] = c.rx_bytes;
  j["rx_frames"] = c.rx_frames;
  j["rx_dropped"] = c.rx_dropped;
  j["rx_corrupt"] = c.rx_corrupt;
  j["rx_garbage_bytes"] = c.rx_garbage_bytes;
  j["feedback"] = c.feedback;
  j["feedback_unsynced"] = c.unsynced;
  j["timesync_echoes"] = c.timesync_echoes;
  j["imu_fed"] = vehicle_->source().imuFed();
  j["mocap_packets"] = m.packets;
  j["mocap_bad"] = m.bad;
  if (m.bad > 0) j["mocap_last_bad"] = bridges::to_string(m.last_bad);
  j["poses_fed"] = vehicle_->source().posesFed();
  j["mocap_unsynced"] = vehicle_->source().mocapUnsynced();
  j["link_lost"] = loss.lost;
  j["link_lost_detected_t"] = number(loss.detected_t);
  j["last_feedback_t"] = number(loss.last_feedback_t);
  j["cut_by_host_at"] = number(vehicle_->cutByHost() ? vehicle_->cutAt() : NAN);
  // The vehicle's flight controller as its process names it ("  flight controller: ..." in its exit report).
  std::string controller;
  const std::string& report = vehicle_->report();
  if (const std::size_t at = report.find("flight controller: "); at != std::string::npos) {
    const std::size_t from = at + std::string("flight controller: ").size();
    controller = report.substr(from, report.find('\n', from) - from);
  }
  j["flight_controller"] = controller.empty() ? json::Json(nullptr) : json::Json(controller);
  j["vehicle_exit"] = vehicle_->exitDescription();
  j["vehicle_report"] = report;
  s->link_json = json::line(j);
  std::string t = "  serial link: host -> vehicle " + u(c.tx_bytes) + " B in " + u(c.tx_frames) + " frames (" +
                  u(c.tx_dropped) + " dropped, " + u(c.tx_write_errors) + " write errors); vehicle -> host " +
                  u(c.rx_bytes) + " B, " + u(c.rx_frames) + " frames (" + u(c.rx_corrupt) + " corrupt, " +
                  u(c.rx_garbage_bytes) + " garbage bytes, " + u(c.rx_dropped) + " dropped); feedback " +
                  u(c.feedback) + " (" + u(c.unsynced) + " before time sync), time-sync echoes " +
                  u(c.timesync_echoes) + "\n";
  t += "  mocap: " + u(m.packets) + " datagrams (" + u(m.bad) + " bad" +
       (m.bad > 0 ? std::string(", the newest: ") + bridges::to_string(m.last_bad) : std::string()) +
       "), poses fed " + u(vehicle_->source().posesFed()) + "\n";
  if (loss.lost) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "  link LOST: detected on the host at t = %.3f s (last feedback read at t = %.3f s)%s\n",
                  loss.detected_t, loss.last_feedback_t, vehicle_->cutByHost() ? " (cut by the host)" : "");
    t += buf;
  }
  if (!controller.empty()) t += "  flight controller: " + controller + "\n";
  t += "  vehicle process: " + vehicle_->exitDescription() + "\n";
  if (!vehicle_->report().empty()) t += "  vehicle report: " + vehicle_->report() + "\n";
  s->link_text = t;
}

}  // namespace agi
