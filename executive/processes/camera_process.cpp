#include "executive/processes/camera_process.hpp"

#include "rt_tools/command_line.hpp"

#include <signal.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>

#include "ipc/publisher.hpp"
#include "ipc/runtime.hpp"
#include "executive/processes/process_signals.hpp"
#include "ipc/subscriber.hpp"
#include "ipc/topics.hpp"
#include "modules/core/params.hpp"
#include "rt_tools/latency_stats.hpp"

namespace agi {
namespace {

timespec toTimespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  return ts;
}

}  // namespace

Status renderCameraFrame(GateRenderer& renderer, std::span<const GateFrame> gates, ipc::ImageEncoding encoding,
                         const Vector3& p, const Quaternion& q, double t, std::uint64_t frame_id,
                         std::int64_t source_stamp_ns, ipc::CameraFrame* frame) {
  const CameraModel& camera = renderer.camera();
  const CameraIntrinsics& k = camera.intrinsics();
  if (!frame->setImage(static_cast<std::uint32_t>(k.width), static_cast<std::uint32_t>(k.height), encoding)) {
    return Status::kInvalidInput;
  }
  if (!p.allFinite() || !q.coeffs().allFinite()) return Status::kInvalidInput;
  const CameraPose pose = camera.poseInWorld(p, q.normalized());
  frame->frame_id = frame_id;
  frame->t = t;
  frame->fx = k.fx;
  frame->fy = k.fy;
  frame->cx = k.cx;
  frame->cy = k.cy;
  frame->camera_p = {pose.position.x(), pose.position.y(), pose.position.z()};
  const Quaternion q_wc(pose.rotation);
  frame->camera_q = {q_wc.w(), q_wc.x(), q_wc.y(), q_wc.z()};
  frame->header.source_stamp_ns = source_stamp_ns;
  const auto step = static_cast<std::ptrdiff_t>(frame->step);
  switch (encoding) {
    case ipc::ImageEncoding::kDepth32f:
      return renderer.renderDepth(pose, gates, DepthImage{reinterpret_cast<float*>(frame->data), k.width, k.height, step});
    case ipc::ImageEncoding::kDepth16:
      return renderer.renderDepth(pose, gates,
                                  Depth16Image{reinterpret_cast<std::uint16_t*>(frame->data), k.width, k.height, step});
    case ipc::ImageEncoding::kGrey8:
      return renderer.renderGrey(pose, gates, GreyImage{frame->data, k.width, k.height, step});
    case ipc::ImageEncoding::kNone:
      break;
  }
  return Status::kInvalidInput;
}

std::optional<int> parseProcessArgs(const std::vector<std::string>& args, const char* command, ProcessArgs* out) {
  const std::string name = std::string("agi ") + command;
  auto app = cli::makeApp(name, std::string(command) == "camera"
                                    ? "Synthetic depth frames of the track's gates from the pose in the executive's "
                                      "telemetry, on the camera topic; counts and latencies on exit."
                                    : "Gate detections in the camera frames (zero-copy), on the detections topic; "
                                      "counts and latencies on exit.");
  app->add_option("CONFIG", out->config, "camera, perception and monitor YAML (e.g. configs/perception/race_640.yaml)")
      ->required();
  app->add_option("--duration", out->duration_s, "stop after S seconds (0: at SIGINT or SIGTERM)")
      ->check(cli::inRange(0.0, 1e6))->type_name("S");
  app->add_flag("--json", out->json, "the counts as one line of JSON on stdout at exit (status lines go to stderr)");
  return cli::parse(*app, args);
}

int runCameraCommand(const std::vector<std::string>& args) {
  ProcessArgs a;
  if (const std::optional<int> code = parseProcessArgs(args, "camera", &a)) return *code;
  const std::string& config = a.config;
  const double duration_s = a.duration_s;
  const bool json = a.json;
  const CameraSetup setup = CameraSetup::fromFile(config);
  GateRenderer renderer{CameraModel(setup.camera), setup.renderer};

  installStopHandlers();
  const ipc::RuntimeStatus st = ipc::Runtime::init("agi-camera");
  if (!st.ok()) {
    std::fprintf(stderr, "agi camera: %s\n", st.message.c_str());
    return 2;
  }
  ipc::Subscriber<ipc::Telemetry> telemetry(ipc::topics::kTelemetry, {.queue_capacity = 2, .history_request = 1});
  ipc::Publisher<ipc::CameraFrame> publisher(ipc::topics::kCamera);
  const auto& k = setup.camera.intrinsics;
  std::fprintf(json ? stderr : stdout, "agi camera: %d x %d %s at %.1f Hz, %zu gates of %s; waiting for telemetry\n", k.width, k.height,
              ipc::toString(setup.encoding), setup.rate_hz, setup.gates.size(), setup.track.name.c_str());
  std::fflush(stdout);

  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / setup.rate_hz));
  const auto pose_timeout_ns = static_cast<std::int64_t>(setup.pose_timeout_s * 1e9);
  rt::LatencyRecorder render_times(1 << 16, 100000);
  ipc::Telemetry newest;
  bool have_pose = false;
  std::uint64_t frames = 0, no_pose = 0, render_failures = 0, overruns = 0;
  const std::int64_t start_ns = ipc::monotonicNowNs();
  std::int64_t deadline = start_ns;
  std::int64_t first_frame_ns = 0, last_frame_ns = 0;
  while (stopSignal() == 0) {
    deadline += period_ns;
    const timespec ts = toTimespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && stopSignal() == 0) {
    }
    if (stopSignal() != 0) break;
    const std::int64_t now = ipc::monotonicNowNs();
    if (duration_s > 0.0 && now - start_ns >= static_cast<std::int64_t>(duration_s * 1e9)) break;
    if (now - deadline > period_ns) {  // late by more than a period: skip the missed frames, keep the phase
      ++overruns;
      deadline += ((now - deadline) / period_ns) * period_ns;
    }
    if (telemetry.takeNewest(&newest)) have_pose = true;
    const Vector3 p(newest.truth_p[0], newest.truth_p[1], newest.truth_p[2]);
    const Quaternion q = quatFromWxyz(newest.truth_q[0], newest.truth_q[1], newest.truth_q[2], newest.truth_q[3]);
    if (!have_pose || telemetry.ageNs(now) > pose_timeout_ns || !p.allFinite() || !q.coeffs().allFinite()) {
      ++no_pose;
      continue;
    }
    auto frame = publisher.loan();
    if (!frame) continue;  // pool dry: counted by the publisher
    const std::int64_t t0 = ipc::monotonicNowNs();
    const Status s = renderCameraFrame(renderer, setup.gates, setup.encoding, p, q, newest.t, frames + 1,
                                       newest.header.stamp_ns, frame.get());
    render_times.record(ipc::monotonicNowNs() - t0);
    if (!usable(s)) {
      ++render_failures;
      continue;  // the loan goes back unpublished
    }
    frame.publish();
    ++frames;
    last_frame_ns = ipc::monotonicNowNs();
    if (frames == 1) first_frame_ns = last_frame_ns;
  }
  const double span_s = frames > 1 ? 1e-9 * static_cast<double>(last_frame_ns - first_frame_ns) : 0.0;
  const double rate = span_s > 0.0 ? static_cast<double>(frames - 1) / span_s : 0.0;
  const rt::LatencyStats r = render_times.summarize();
  std::fprintf(json ? stderr : stdout, "agi camera: %llu frames (%.2f Hz), %llu ticks without a fresh pose, %llu render failures, %llu loan "
              "failures, %llu overruns; render p50 %.3f ms p99 %.3f ms max %.3f ms\n",
              static_cast<unsigned long long>(frames), rate, static_cast<unsigned long long>(no_pose),
              static_cast<unsigned long long>(render_failures),
              static_cast<unsigned long long>(publisher.loanFailures()), static_cast<unsigned long long>(overruns),
              1e-6 * static_cast<double>(r.p50_ns), 1e-6 * static_cast<double>(r.p99_ns),
              1e-6 * static_cast<double>(r.max_ns));
  if (json) {
    std::printf("{\"frames\": %llu, \"rate_hz\": %.3f, \"no_pose\": %llu, \"render_failures\": %llu, "
                "\"loan_failures\": %llu, \"overruns\": %llu, \"render_p50_ms\": %.4f, \"render_p99_ms\": %.4f}\n",
                static_cast<unsigned long long>(frames), rate, static_cast<unsigned long long>(no_pose),
                static_cast<unsigned long long>(render_failures),
                static_cast<unsigned long long>(publisher.loanFailures()), static_cast<unsigned long long>(overruns),
                1e-6 * static_cast<double>(r.p50_ns), 1e-6 * static_cast<double>(r.p99_ns));
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace agi
