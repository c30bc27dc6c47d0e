// Synthetic camera frames and gate detection, per frame on one core (modules/perception), at 640 x 480 and
// 1920 x 1080 (the sizes of issue 6; the paper's Flightmare renders them on an RTX 2080 with 13 ms and 22 ms latency).
//   BM_RenderDepth/<w>/<h>/<view>: float depth frame of the six planar gates of the race track
//     (configs/tracks/race_uzh_7g.yaml poses, 1.5 m / 2.1 m square frames); view 0 = on the race line 5 m before
//     Gate2 with others behind it, view 1 = 1.2 m before Gate2 (the frame's box covers the whole image: worst case).
//   BM_RenderDepthNoisy: the same with depth noise (5 mm + 0.002 Z^2), BM_RenderZ16: Z16 millimetres with noise,
//   BM_RenderGrey: grey8 with ground texture and intensity noise (sigma 4).
//   BM_DetectGates: detection on a noisy float depth frame of view 0, plus association with the track's gates.
//   BM_FillFrameBaseline: writing +inf to every pixel of a float frame, the floor any depth render pays.
// Counter frames_per_s: frames per second on one core (target: >= 60 at 640 x 480, >= 30 at 1920 x 1080).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>
#include <limits>
#include <vector>

#include "modules/perception/gate_detector.hpp"
#include "modules/perception/gate_renderer.hpp"

namespace {

using agi::CameraModel;
using agi::CameraParams;
using agi::CameraPose;
using agi::GateFrame;
using agi::Matrix3;
using agi::Vector3;

/// The planar gates of configs/tracks/race_uzh_7g.yaml (position, rpy [deg] as Rz Ry Rx), a copy of its numbers so
/// that the benchmark reads no file.
std::vector<GateFrame> trackGates() {
  const double g[6][6] = {{-1.1, -1.6, 3.6, 0.0, -90.0, 0.0},  {9.2, 6.6, 1.0, 0.0, -90.0, -20.0},
                          {9.2, -4.0, 1.2, 0.0, -90.0, -130.0}, {-4.5, -6.0, 3.5, 0.0, -90.0, 180.0},
                          {-4.5, -6.0, 0.8, 0.0, -90.0, 0.0},   {4.75, -0.9, 1.2, 0.0, -90.0, 70.0}};
  std::vector<GateFrame> gates;
  const double d = M_PI / 180.0;
  for (const auto& x : g) {
    const Matrix3 r = (Eigen::AngleAxisd(x[5] * d, Vector3::UnitZ()) * Eigen::AngleAxisd(x[4] * d, Vector3::UnitY()) *
                       Eigen::AngleAxisd(x[3] * d, Vector3::UnitX()))
                          .toRotationMatrix();
    gates.push_back(GateFrame::square(Vector3(x[0], x[1], x[2]), r));
  }
  return gates;
}

CameraModel camera(int width, int height) {
  CameraParams p;
  p.intrinsics.width = width;
  p.intrinsics.height = height;
  p.intrinsics.fx = p.intrinsics.fy = 0.5 * width;  // 90 deg horizontal field of view
  p.intrinsics.cx = 0.5 * (width - 1);
  p.intrinsics.cy = 0.5 * (height - 1);
  return CameraModel(p);
}

/// Looking at Gate2 from `distance` before it along its normal.
CameraPose view(const CameraModel& cam, const std::vector<GateFrame>& gates, double distance) {
  const GateFrame& g = gates[1];
  const Vector3 eye = g.centre - distance * g.normal();
  const Vector3 d = g.centre - eye;
  agi::QuadState x = agi::QuadState::hoverAt(eye, std::atan2(d.y(), d.x()));
  return cam.poseInWorld(x);
}

double distanceOf(int view_index) { return view_index == 0 ? 5.0 : 1.2; }

void setCounters(benchmark::State& state) {
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
}

template <class Pixel>
void renderBench(benchmark::State& state, const agi::GateRendererParams& params) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const CameraModel cam = camera(w, h);
  const std::vector<GateFrame> gates = trackGates();
  const CameraPose pose = view(cam, gates, distanceOf(static_cast<int>(state.range(2))));
  agi::GateRenderer renderer(cam, params);
  std::vector<Pixel> pixels(static_cast<std::size_t>(w) * h);
  const agi::ImageView<Pixel> out = agi::ImageView<Pixel>::packed(pixels.data(), w, h);
  for (auto _ : state) {
    agi::Status s;
    if constexpr (std::is_same_v<Pixel, std::uint8_t>) {
      s = renderer.renderGrey(pose, gates, out);
    } else {
      s = renderer.renderDepth(pose, gates, out);
    }
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(pixels.data());
    benchmark::ClobberMemory();
  }
  setCounters(state);
}

agi::GateRendererParams noisyDepth() {
  agi::GateRendererParams p;
  p.depth_noise_std = 0.005;
  p.depth_noise_quadratic = 0.002;
  return p;
}

void BM_RenderDepth(benchmark::State& state) { renderBench<float>(state, {}); }
void BM_RenderDepthNoisy(benchmark::State& state) { renderBench<float>(state, noisyDepth()); }
void BM_RenderZ16(benchmark::State& state) { renderBench<std::uint16_t>(state, noisyDepth()); }
void BM_RenderGrey(benchmark::State& state) {
  agi::GateRendererParams p;
  p.grey_noise_std = 4.0;
  renderBench<std::uint8_t>(state, p);
}

void BM_DetectGates(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const CameraModel cam = camera(w, h);
  const std::vector<GateFrame> gates = trackGates();
  const CameraPose pose = view(cam, gates, distanceOf(static_cast<int>(state.range(2))));
  agi::GateRenderer renderer(cam, noisyDepth());
  std::vector<float> pixels(static_cast<std::size_t>(w) * h);
  const agi::DepthImage depth = agi::DepthImage::packed(pixels.data(), w, h);
  if (renderer.renderDepth(pose, gates, depth) != agi::Status::kOk) state.SkipWithError("render failed");
  agi::GateDetector detector(cam);
  agi::GateDetections detections;
  for (auto _ : state) {
    const agi::Status s = detector.detect(depth, &detections);
    detector.associate(pose, gates, &detections);
    benchmark::DoNotOptimize(s);
    benchmark::DoNotOptimize(detections);
  }
  state.counters["detections"] = detections.count;
  setCounters(state);
}

void BM_FillFrameBaseline(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  std::vector<float> pixels(static_cast<std::size_t>(w) * h);
  for (auto _ : state) {
    std::fill(pixels.begin(), pixels.end(), std::numeric_limits<float>::infinity());
    benchmark::DoNotOptimize(pixels.data());
    benchmark::ClobberMemory();
  }
  setCounters(state);
}

void sizesAndViews(benchmark::internal::Benchmark* b) {
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{1920, 1080}})
    for (int v = 0; v < 2; ++v) b->Args({w, h, v});
  b->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK(BM_RenderDepth)->Apply(sizesAndViews);
BENCHMARK(BM_RenderDepthNoisy)->Apply(sizesAndViews);
BENCHMARK(BM_RenderZ16)->Apply(sizesAndViews);
BENCHMARK(BM_RenderGrey)->Apply(sizesAndViews);
BENCHMARK(BM_DetectGates)->Apply(sizesAndViews);
BENCHMARK(BM_FillFrameBaseline)->Args({640, 480})->Args({1920, 1080})->Unit(benchmark::kMillisecond);
