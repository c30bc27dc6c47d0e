// Gate renderer (modules/perception/gate_renderer.hpp): a gate straight ahead renders where and as deep as it is,
// the z-buffer, agreement with a double-precision ray-rectangle reference over random views of the race track,
// gates behind or beside the camera, Z16 and grey frames, noise statistics and seeds, strides, bad inputs, and no
// allocation per frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "modules/core/params.hpp"
#include "modules/perception/gate_renderer.hpp"
#include "tests/perception/race_track_gates.hpp"
#include "tests/support/allocation_counter.hpp"

namespace agi {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// Camera at the body origin (no mount offset) so that poses are easy to state.
CameraModel centredCamera(int width = 640, int height = 480) {
  CameraParams p;
  p.intrinsics.width = width;
  p.intrinsics.height = height;
  p.intrinsics.fx = p.intrinsics.fy = 0.5 * width;  // 90 deg horizontal field of view
  p.intrinsics.cx = 0.5 * (width - 1);
  p.intrinsics.cy = 0.5 * (height - 1);
  p.extrinsics.position = Vector3::Zero();
  return CameraModel(p);
}

/// A gate 5 m straight ahead of a camera hovering at (0, 0, 2) with yaw 0.
struct StraightAhead {
  CameraModel camera = centredCamera();
  CameraPose pose = camera.poseInWorld(QuadState::hoverAt(Vector3(0.0, 0.0, 2.0)));
  std::vector<GateFrame> gates{GateFrame::upright(Vector3(5.0, 0.0, 2.0), M_PI)};
};

/// Depth of pixel (u, v) by intersecting its ray with every gate's frame in double precision (+inf: none).
double referenceDepth(const CameraModel& camera, const CameraPose& pose, const std::vector<GateFrame>& gates,
                      const GateRendererParams& params, int u, int v) {
  const Vector3 d = camera.ray(Eigen::Vector2d(u, v));
  double best = std::numeric_limits<double>::infinity();
  for (const GateFrame& g : gates) {
    const Vector3 c = pose.toCamera(g.centre);
    const Matrix3 r = pose.rotation.transpose() * g.rotation;
    const double t = r.col(2).dot(c) / r.col(2).dot(d);
    if (!(t > params.near && t < params.far)) continue;
    const Vector3 local = r.transpose() * (t * d - c);
    const double gx = std::abs(local.x()), gy = std::abs(local.y());
    const bool on = gx <= 0.5 * g.outer_height && gy <= 0.5 * g.outer_width &&
                    (gx >= 0.5 * g.inner_height || gy >= 0.5 * g.inner_width);
    if (on) best = std::min(best, t);
  }
  return best;
}

TEST(GateRenderer, GateStraightAheadAtFiveMetresIsCentredAndFiveMetresDeep) {
  StraightAhead s;
  GateRenderer renderer(s.camera);
  std::vector<float> pixels(640 * 480, 0.0f);
  const DepthImage depth = DepthImage::packed(pixels.data(), 640, 480);
  ASSERT_EQ(renderer.renderDepth(s.pose, s.gates, depth), Status::kOk);

  // Every pixel of the frame is 5 m deep (the frame is fronto-parallel), the opening and the outside are empty.
  double su = 0.0, sv = 0.0;
  long long hits = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const float z = depth.at(u, v);
      if (z == kInf) continue;
      EXPECT_NEAR(z, 5.0f, 1e-5f);
      su += u;
      sv += v;
      ++hits;
    }
  ASSERT_GT(hits, 0);
  EXPECT_NEAR(su / hits, s.camera.intrinsics().cx, 1e-9);
  EXPECT_NEAR(sv / hits, s.camera.intrinsics().cy, 1e-9);
  // Expected pixel count: frame area over the area of a pixel at 5 m, (5 / 320)^2 m^2, within the border pixels.
  const double expected = s.gates[0].frameArea() / std::pow(5.0 / 320.0, 2);
  EXPECT_NEAR(static_cast<double>(hits), expected, 0.02 * expected);

  // Pixel rows through the centre: the opening spans +-0.75 m = +-48 px, the frame to +-1.05 m = +-67.2 px.
  EXPECT_EQ(depth.at(320, 240), kInf);
  EXPECT_EQ(depth.at(320 + 40, 240), kInf);
  EXPECT_FLOAT_EQ(depth.at(320 + 55, 240), 5.0f);
  EXPECT_FLOAT_EQ(depth.at(320 - 58, 240), 5.0f);
  EXPECT_FLOAT_EQ(depth.at(320, 240 - 60), 5.0f);
  EXPECT_EQ(depth.at(320 + 70, 240), kInf);
  EXPECT_EQ(depth.at(5, 5), kInf);
}

TEST(GateRenderer, NearerGateHidesTheOneBehind) {
  StraightAhead s;
  s.gates.push_back(GateFrame::upright(Vector3(9.0, 0.0, 2.0), 0.0));  // same line of sight, 4 m further
  GateRenderer renderer(s.camera);
  std::vector<float> pixels(640 * 480);
  const DepthImage depth = DepthImage::packed(pixels.data(), 640, 480);
  ASSERT_EQ(renderer.renderDepth(s.pose, s.gates, depth), Status::kOk);
  EXPECT_FLOAT_EQ(depth.at(320 + 55, 240), 5.0f);  // on both frames: the nearer wins
  // Through the near opening, the far frame: its bar at 0.9 m off-centre lies at 0.9 / 9 * 320 = 32 px.
  EXPECT_NEAR(depth.at(320 + 32, 240), 9.0f, 1e-5f);
  // Reversing the order of the gates changes nothing.
  std::vector<GateFrame> reversed(s.gates.rbegin(), s.gates.rend());
  std::vector<float> other(640 * 480);
  ASSERT_EQ(renderer.renderDepth(s.pose, reversed, DepthImage::packed(other.data(), 640, 480)), Status::kOk);
  EXPECT_EQ(pixels, other);
}

TEST(GateRenderer, AgreesWithARayRectangleReferenceOverRandomViewsOfTheTrack) {
  const std::vector<GateFrame> gates = test::framesOf(test::raceTrackGates());
  const CameraModel camera = centredCamera(320, 240);
  GateRendererParams params;
  GateRenderer renderer(camera, params);
  std::vector<float> pixels(320 * 240);
  const DepthImage depth = DepthImage::packed(pixels.data(), 320, 240);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-8.0, 12.0), y(-9.0, 9.0), z(0.3, 5.0), angle(-M_PI, M_PI), tilt(-0.5, 0.5);
  long long compared = 0, hits = 0, disagreements = 0;
  double worst_depth_error = 0.0;
  for (int view = 0; view < 40; ++view) {
    QuadState state = QuadState::hoverAt(Vector3(x(rng), y(rng), z(rng)));
    state.q = quatExp(Vector3(tilt(rng), tilt(rng), angle(rng)));
    const CameraPose pose = camera.poseInWorld(state);
    ASSERT_EQ(renderer.renderDepth(pose, gates, depth), Status::kOk);
    for (int v = 0; v < 240; ++v)
      for (int u = 0; u < 320; ++u) {
        const double ref = referenceDepth(camera, pose, gates, params, u, v);
        const float got = depth.at(u, v);
        ++compared;
        if (std::isinf(ref) != (got == kInf)) {
          ++disagreements;  // a pixel centre within float rounding of a frame edge
          continue;
        }
        if (std::isinf(ref)) continue;
        ++hits;
        worst_depth_error = std::max(worst_depth_error, std::abs(got - ref) / ref);
      }
  }
  EXPECT_GT(hits, compared / 100);  // the views do see gates
  EXPECT_LT(disagreements, compared / 100000) << disagreements << " of " << compared;
  EXPECT_LT(worst_depth_error, 2e-5);  // float rounding
  std::printf("%lld pixels compared, %lld on gates, %lld disagree; worst relative depth error %.2e\n", compared, hits,
              disagreements, worst_depth_error);
}

TEST(GateRenderer, GatesBehindOrBesideTheCameraLeaveTheFrameEmpty) {
  const CameraModel camera = centredCamera();
  const CameraPose pose = camera.poseInWorld(QuadState::hoverAt(Vector3(0.0, 0.0, 2.0)));
  GateRenderer renderer(camera);
  std::vector<float> pixels(640 * 480, 0.0f);
  const DepthImage depth = DepthImage::packed(pixels.data(), 640, 480);
  const std::vector<GateFrame> gates{
      GateFrame::upright(Vector3(-5.0, 0.0, 2.0), 0.0),        // behind
      GateFrame::upright(Vector3(0.5, 6.0, 2.0), M_PI / 2.0),  // to the left, past the 45 deg half field of view
      GateFrame::upright(Vector3(0.0, 0.0, 2.0), 0.0),         // the camera in the gate's plane: edge-on
  };
  for (const GateFrame& g : gates) {
    ASSERT_EQ(renderer.renderDepth(pose, std::span<const GateFrame>(&g, 1), depth), Status::kOk);
    for (float z : pixels) ASSERT_EQ(z, kInf);
  }
}

TEST(GateRenderer, GateReachingBehindTheCameraRendersItsPartInFront) {
  // A gate plane along the line of sight, starting 1 m ahead and reaching 1.1 m behind: only the part in front.
  const CameraModel camera = centredCamera();
  const CameraPose pose = camera.poseInWorld(QuadState::hoverAt(Vector3(0.0, 0.0, 2.0)));
  GateRenderer renderer(camera);
  std::vector<float> pixels(640 * 480);
  const DepthImage depth = DepthImage::packed(pixels.data(), 640, 480);
  const GateFrame gate = GateFrame::upright(Vector3(0.0, -1.0, 2.0), M_PI / 2.0);  // normal along world y, 1 m right
  ASSERT_EQ(renderer.renderDepth(pose, std::span<const GateFrame>(&gate, 1), depth), Status::kOk);
  long long hits = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      if (depth.at(u, v) == kInf) continue;
      ++hits;
      EXPECT_GT(u, 319);  // the gate is on the right (world -y is image right)
      EXPECT_LE(depth.at(u, v), 1.05f + 1e-4f);
    }
  EXPECT_GT(hits, 1000);
}

TEST(GateRenderer, Z16FrameHoldsMillimetresAndZeroWhereEmpty) {
  StraightAhead s;
  GateRenderer renderer(s.camera);
  std::vector<std::uint16_t> pixels(640 * 480, 7);
  const Depth16Image depth = Depth16Image::packed(pixels.data(), 640, 480);
  ASSERT_EQ(renderer.renderDepth(s.pose, s.gates, depth), Status::kOk);
  EXPECT_EQ(depth.at(320 + 55, 240), 5000);
  EXPECT_EQ(depth.at(320, 240), 0);
  EXPECT_EQ(depth.at(0, 0), 0);
}

TEST(GateRenderer, GreyFrameShowsBrightFramesOverTheGroundAndTheSky) {
  StraightAhead s;
  GateRendererParams params;
  GateRenderer renderer(s.camera, params);
  std::vector<std::uint8_t> pixels(640 * 480);
  const GreyImage grey = GreyImage::packed(pixels.data(), 640, 480);
  ASSERT_EQ(renderer.renderGrey(s.pose, s.gates, grey), Status::kOk);
  EXPECT_EQ(grey.at(320 + 55, 240), params.gate_intensity);
  EXPECT_EQ(grey.at(320, 10), params.sky_intensity);  // above the horizon
  // Below the horizon, the ground's two levels, both darker than the frames.
  bool dark = false, light = false;
  for (int u = 0; u < 640; ++u) {
    const std::uint8_t g = grey.at(u, 470);
    dark = dark || g == params.ground_dark;
    light = light || g == params.ground_light;
    EXPECT_TRUE(g == params.ground_dark || g == params.ground_light);
  }
  EXPECT_TRUE(dark && light);
}

TEST(GateRenderer, DepthNoiseHasTheConfiguredStandardDeviation) {
  StraightAhead s;
  GateRendererParams params;
  params.depth_noise_std = 0.01;
  params.depth_noise_quadratic = 0.002;  // at 5 m: 0.01 + 0.05 = 0.06 m
  GateRenderer renderer(s.camera, params);
  std::vector<float> pixels(640 * 480);
  const DepthImage depth = DepthImage::packed(pixels.data(), 640, 480);
  ASSERT_EQ(renderer.renderDepth(s.pose, s.gates, depth), Status::kOk);
  double sum = 0.0, sq = 0.0;
  long long n = 0;
  for (float z : pixels) {
    if (z == kInf) continue;
    sum += z - 5.0;
    sq += (z - 5.0) * (z - 5.0);
    ++n;
  }
  ASSERT_GT(n, 8000);
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4.0 * 0.06 / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(sd, 0.06, 0.06 * 4.0 / std::sqrt(2.0 * n));
}

TEST(GateRenderer, SameSeedSameFramesAndTheStreamMovesOn) {
  StraightAhead s;
  GateRendererParams params;
  params.grey_noise_std = 8.0;
  params.seed = 42;
  GateRenderer a(s.camera, params), b(s.camera, params);
  std::vector<std::uint8_t> fa(640 * 480), fb(640 * 480), fa2(640 * 480);
  ASSERT_EQ(a.renderGrey(s.pose, s.gates, GreyImage::packed(fa.data(), 640, 480)), Status::kOk);
  ASSERT_EQ(b.renderGrey(s.pose, s.gates, GreyImage::packed(fb.data(), 640, 480)), Status::kOk);
  EXPECT_EQ(fa, fb);
  ASSERT_EQ(a.renderGrey(s.pose, s.gates, GreyImage::packed(fa2.data(), 640, 480)), Status::kOk);
  EXPECT_NE(fa, fa2);  // the next frame's noise differs
  a.reseed(42);
  ASSERT_EQ(a.renderGrey(s.pose, s.gates, GreyImage::packed(fa2.data(), 640, 480)), Status::kOk);
  EXPECT_EQ(fa, fa2);
  // The grey noise has the configured spread on the frame pixels (gate level 220, far from the clamps).
  double sum = 0.0, sq = 0.0;
  long long n = 0;
  std::vector<float> depth(640 * 480);
  GateRenderer plain(s.camera);
  ASSERT_EQ(plain.renderDepth(s.pose, s.gates, DepthImage::packed(depth.data(), 640, 480)), Status::kOk);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (depth[i] == kInf) continue;
    const double e = fa[i] - 220.0;
    sum += e;
    sq += e * e;
    ++n;
  }
  const double sd = std::sqrt(sq / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sd, std::sqrt(64.0 + 1.0 / 12.0), 0.3);  // plus the rounding to integers
}

TEST(PixelNoise, TableIsASymmetricUnitGaussian) {
  const PixelNoise noise;
  double sum = 0.0, sq = 0.0, fourth = 0.0;
  for (float x : noise.table()) {
    sum += x;
    sq += x * x;
    fourth += std::pow(x, 4);
  }
  const double n = PixelNoise::kLevels;
  EXPECT_NEAR(sum / n, 0.0, 1e-6);
  EXPECT_NEAR(sq / n, 1.0, 1e-6);
  EXPECT_NEAR(fourth / n, 3.0, 0.05);  // the Gaussian kurtosis, tails cut at ~3.7 sigma
  EXPECT_LT(noise.table().front(), -3.5f);
}

TEST(PixelNoise, SamplesHaveUnitVarianceAndNoCorrelationBetweenNeighbours) {
  PixelNoise noise(9);
  double sum = 0.0, sq = 0.0, lag = 0.0, prev = 0.0;
  const int n = 1'000'000;
  for (int i = 0; i < n; ++i) {
    const double x = noise.next();
    sum += x;
    sq += x * x;
    lag += x * prev;
    prev = x;
  }
  EXPECT_NEAR(sum / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(sq / n, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(lag / n, 0.0, 5.0 / std::sqrt(n));
}

TEST(GateRenderer, WritesOnlyThePixelsOfARowWhenTheStrideIsLarger) {
  StraightAhead s;
  GateRenderer renderer(s.camera);
  const int stride = 700;  // 60 padding pixels per row
  std::vector<float> pixels(static_cast<std::size_t>(stride) * 480, -1.0f);
  const DepthImage depth{pixels.data(), 640, 480, stride * static_cast<std::ptrdiff_t>(sizeof(float))};
  ASSERT_EQ(renderer.renderDepth(s.pose, s.gates, depth), Status::kOk);
  for (int v = 0; v < 480; ++v)
    for (int u = 640; u < stride; ++u) ASSERT_EQ(pixels[static_cast<std::size_t>(v) * stride + u], -1.0f);
  EXPECT_FLOAT_EQ(depth.at(320 + 55, 240), 5.0f);
}

TEST(GateRenderer, BadInputsAreRefusedAndLeaveTheFrameAlone) {
  StraightAhead s;
  GateRenderer renderer(s.camera);
  std::vector<float> pixels(640 * 480, -1.0f);
  EXPECT_EQ(renderer.renderDepth(s.pose, s.gates, DepthImage::packed(pixels.data(), 320, 240)),
            Status::kInvalidInput);
  EXPECT_EQ(renderer.renderDepth(s.pose, s.gates, DepthImage{pixels.data(), 640, 480, 100}), Status::kInvalidInput);
  EXPECT_EQ(renderer.renderDepth(s.pose, s.gates, DepthImage{nullptr, 640, 480, 2560}), Status::kInvalidInput);
  CameraPose bad = s.pose;
  bad.position.x() = NAN;
  EXPECT_EQ(renderer.renderDepth(bad, s.gates, DepthImage::packed(pixels.data(), 640, 480)), Status::kInvalidInput);
  std::vector<GateFrame> bad_gate = s.gates;
  bad_gate[0].inner_width = 3.0;  // wider than the frame
  EXPECT_EQ(renderer.renderDepth(s.pose, bad_gate, DepthImage::packed(pixels.data(), 640, 480)),
            Status::kInvalidInput);
  for (float z : pixels) ASSERT_EQ(z, -1.0f);
}

TEST(GateRenderer, FramesAllocateNothing) {
  const std::vector<GateFrame> gates = test::framesOf(test::raceTrackGates());
  const CameraModel camera = centredCamera();
  GateRendererParams params;
  params.depth_noise_std = 0.01;
  params.grey_noise_std = 5.0;
  GateRenderer renderer(camera, params);
  std::vector<float> depth(640 * 480);
  std::vector<std::uint16_t> depth16(640 * 480);
  std::vector<std::uint8_t> grey(640 * 480);
  QuadState state = QuadState::hoverAt(Vector3(-3.0, -1.0, 2.0), -0.5);
  const CameraPose pose = camera.poseInWorld(state);
  const test::AllocationScope scope;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(renderer.renderDepth(pose, gates, DepthImage::packed(depth.data(), 640, 480)), Status::kOk);
    ASSERT_EQ(renderer.renderDepth(pose, gates, Depth16Image::packed(depth16.data(), 640, 480)), Status::kOk);
    ASSERT_EQ(renderer.renderGrey(pose, gates, GreyImage::packed(grey.data(), 640, 480)), Status::kOk);
  }
  EXPECT_EQ(scope.count(), 0u);
}

std::string errorOf(const std::string& yaml) {
  try {
    GateRendererParams::fromParams(ParamNode::fromString(yaml, "renderer.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(GateRendererParams, ReadFromYamlAndBadValuesNameTheirKey) {
  const GateRendererParams p = GateRendererParams::fromParams(
      ParamNode::fromString("{far: 30.0, depth_noise_quadratic: 0.003, grey_noise_std: 4.0, seed: 5}", "r.yaml"));
  EXPECT_DOUBLE_EQ(p.far, 30.0);
  EXPECT_DOUBLE_EQ(p.depth_noise_quadratic, 0.003);
  EXPECT_EQ(p.seed, 5u);
  EXPECT_NE(errorOf("{near: 0.0}").find("key 'near'"), std::string::npos);
  EXPECT_NE(errorOf("{far: 0.01}").find("key 'far'"), std::string::npos);
  EXPECT_NE(errorOf("{gate_intensity: 300}").find("key 'gate_intensity'"), std::string::npos);
  EXPECT_NE(errorOf("{depth_noise_std: -1.0}").find("key 'depth_noise_std'"), std::string::npos);
  EXPECT_NE(errorOf("{seed: -2}").find("key 'seed'"), std::string::npos);
  EXPECT_NE(errorOf("{colour: 3}").find("colour"), std::string::npos);
}

}  // namespace
}  // namespace agi
