// Gate detector (modules/perception/gate_detector.hpp): a gate straight ahead, the accuracy of the relative position
// over views along the race track with depth noise, Z16 frames, association with the expected gates, gates behind
// or out of view, cut-off and hidden gates, blobs, capacity and saturation, bad inputs, and no allocation per frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <vector>

#include "modules/core/params.hpp"
#include "modules/perception/gate_detector.hpp"
#include "modules/perception/gate_renderer.hpp"
#include "tests/perception/race_track_gates.hpp"
#include "tests/support/allocation_counter.hpp"

namespace agi {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// The default camera (640 x 480, 90 deg, 0.1 m ahead of the body origin).
struct Scene {
  CameraModel camera;
  GateRenderer renderer;
  GateDetector detector;
  std::vector<float> pixels;
  DepthImage depth;
  GateDetections detections;

  explicit Scene(const GateRendererParams& render = {}, const GateDetectorParams& detect = {},
                 const CameraParams& camera_params = {})
      : camera(camera_params),
        renderer(camera, render),
        detector(camera, detect),
        pixels(static_cast<std::size_t>(camera.width()) * camera.height()),
        depth(DepthImage::packed(pixels.data(), camera.width(), camera.height())) {}

  Status see(const CameraPose& pose, std::span<const GateFrame> gates) {
    EXPECT_EQ(renderer.renderDepth(pose, gates, depth), Status::kOk);
    return detector.detect(depth, &detections);
  }
};

/// Body attitude looking from `from` at `to` (yaw and pitch), then rolled and pitched by the given angles.
Quaternion lookAt(const Vector3& from, const Vector3& to, double roll = 0.0, double extra_pitch = 0.0) {
  const Vector3 d = to - from;
  const double yaw = std::atan2(d.y(), d.x());
  const double pitch = -std::atan2(d.z(), d.head<2>().norm());  // +pitch turns body x towards -z
  return Quaternion(Eigen::AngleAxisd(yaw, Vector3::UnitZ()) *
                    Eigen::AngleAxisd(pitch + extra_pitch, Vector3::UnitY()) *
                    Eigen::AngleAxisd(roll, Vector3::UnitX()));
}

TEST(GateDetector, GateStraightAheadAtFiveMetresIsFoundAtTheImageCentre) {
  Scene s;
  const QuadState state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0));
  const CameraPose pose = s.camera.poseInWorld(state);
  const std::vector<GateFrame> gates{GateFrame::upright(pose.position + Vector3(5.0, 0.0, 0.0), M_PI)};
  ASSERT_EQ(s.see(pose, gates), Status::kOk);
  ASSERT_EQ(s.detections.count, 1);
  const GateDetection& d = s.detections.items[0];
  EXPECT_NEAR(d.centre.u, s.camera.intrinsics().cx, 0.01);
  EXPECT_NEAR(d.centre.v, s.camera.intrinsics().cy, 0.01);
  EXPECT_LT((d.positionCamera() - Vector3(0.0, 0.0, 5.0)).norm(), 1e-3);
  EXPECT_LT((d.normalCamera() - Vector3(0.0, 0.0, -1.0)).norm(), 1e-6);
  EXPECT_NEAR(d.mean_depth, 5.0, 1e-5);
  EXPECT_NEAR(d.visible_fraction, 1.0, 0.02);
  EXPECT_GT(d.confidence, 0.98);
  EXPECT_FALSE(d.touches_border);
  EXPECT_FALSE(d.opening_blocked);
  // Corners: the outer corners at +-1.05 m project to +-67.2 px; the extreme pixel centres lie inside by < 1 px.
  const double half = 1.05 / 5.0 * 320.0;
  const PixelPoint expected[4] = {{319.5 - half, 239.5 - half},
                                  {319.5 + half, 239.5 - half},
                                  {319.5 + half, 239.5 + half},
                                  {319.5 - half, 239.5 + half}};  // clockwise on screen from the top-left
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(d.corners[i].u, expected[i].u, 1.0) << i;
    EXPECT_NEAR(d.corners[i].v, expected[i].v, 1.0) << i;
  }
}

/// One view of the race track: camera `distance` before gate `gate` along its normal, offset in the gate plane,
/// looking at the gate centre, rolled and pitched away from it.
struct TrackView {
  int gate;
  double distance, side, up, roll, pitch;
};

std::vector<TrackView> trackViews(int gates) {
  std::vector<TrackView> views;
  const double distances[] = {3.0, 5.0, 8.0, 12.0};
  const double offsets[][4] = {{0.0, 0.0, 0.0, 0.0}, {0.8, -0.3, 0.25, 0.05}, {-1.2, 0.5, -0.2, -0.08}};
  for (int g = 0; g < gates; ++g)
    for (double distance : distances)
      for (const auto& o : offsets) views.push_back({g, distance, o[0], o[1], o[2], o[3]});
  return views;
}

TEST(GateDetector, RelativePositionAlongTheRaceTrackIsWithinTheBoundWithNoise) {
  const std::vector<test::TrackGate> track = test::raceTrackGates();
  const std::vector<GateFrame> gates = test::framesOf(track);
  GateRendererParams noisy;
  noisy.depth_noise_std = 0.005;        // [m]
  noisy.depth_noise_quadratic = 0.002;  // [1/m]: 5.5 cm at 5 m, 29 cm at 12 m (1 sigma per pixel)
  Scene s(noisy);
  double worst_ratio = 0.0, worst_error = 0.0, sum_error = 0.0, worst_px = 0.0;
  std::map<double, double> worst_at;  // distance -> worst error
  int views = 0;
  for (const TrackView& view : trackViews(static_cast<int>(gates.size()))) {
    const GateFrame& g = gates[view.gate];
    // Approach against the passage direction z_G, offset along the gate's y (side) and x (up).
    const Vector3 eye = g.centre - view.distance * g.normal() + view.side * g.rotation.col(1) +
                        view.up * g.rotation.col(0);
    QuadState state = QuadState::hoverAt(eye);
    state.q = lookAt(eye, g.centre, view.roll, view.pitch);
    const CameraPose pose = s.camera.poseInWorld(state);
    ASSERT_TRUE(usable(s.see(pose, gates)));
    s.detector.associate(pose, gates, &s.detections);
    const GateDetection* found = nullptr;
    for (const GateDetection& d : s.detections.view())
      if (d.gate_index == view.gate) found = &d;
    ASSERT_NE(found, nullptr) << track[view.gate].name << " at " << view.distance << " m";
    // Every view sees its gate whole and unhidden: high confidence, nothing cut off.
    EXPECT_GT(found->confidence, 0.9) << track[view.gate].name << " at " << view.distance << " m";
    EXPECT_FALSE(found->touches_border);
    const Vector3 truth = pose.toCamera(g.centre);
    const double error = (found->positionCamera() - truth).norm();
    const double bound = 0.01 + 0.003 * truth.norm();
    EXPECT_LT(error, bound) << track[view.gate].name << " at " << view.distance << " m, side " << view.side;
    worst_ratio = std::max(worst_ratio, error / bound);
    worst_error = std::max(worst_error, error);
    worst_at[view.distance] = std::max(worst_at[view.distance], error);
    sum_error += error;
    // The image centre agrees with the projection of the true centre.
    const auto px = s.camera.project(truth);
    ASSERT_TRUE(px.has_value());
    worst_px = std::max(worst_px, std::hypot(found->centre.u - px->x(), found->centre.v - px->y()));
    ++views;
  }
  EXPECT_LT(worst_px, 1.0);
  std::printf("%d views: mean error %.4f m, worst %.4f m (%.2f of the bound), worst centre %.2f px; worst by distance:",
              views, sum_error / views, worst_error, worst_ratio, worst_px);
  for (const auto& [distance, error] : worst_at) std::printf(" %.0f m: %.4f m", distance, error);
  std::printf("\n");
}

TEST(GateDetector, FullHdCameraTiltedUpOnAQuadrotorPitchedForwardFindsTheGateAhead) {
  // Fast forward flight: body pitched 25 deg nose-down, camera tilted up 25 deg on its mount, so that the optical
  // axis is level again; a 1920 x 1080 frame. The gate 6 m ahead on that axis appears at the image centre.
  CameraParams cp;
  cp.intrinsics = {1920, 1080, 960.0, 960.0, 959.5, 539.5};
  cp.extrinsics.position = Vector3(0.1, 0.0, 0.03);
  cp.extrinsics.pitch_up = 25.0 * M_PI / 180.0;
  GateRendererParams noisy;
  noisy.depth_noise_std = 0.005;
  noisy.depth_noise_quadratic = 0.002;
  Scene s(noisy, {}, cp);
  QuadState state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0));
  state.q = Quaternion(Eigen::AngleAxisd(cp.extrinsics.pitch_up, Vector3::UnitY()));  // nose down
  const CameraPose pose = s.camera.poseInWorld(state);
  ASSERT_LT((pose.rotation.col(2) - Vector3::UnitX()).norm(), 1e-9);  // level optical axis
  const std::vector<GateFrame> gates{GateFrame::upright(pose.position + Vector3(6.0, 0.0, 0.0), M_PI)};
  ASSERT_EQ(s.see(pose, gates), Status::kOk);
  ASSERT_EQ(s.detections.count, 1);
  const GateDetection& d = s.detections.items[0];
  EXPECT_NEAR(d.centre.u, 959.5, 0.5);
  EXPECT_NEAR(d.centre.v, 539.5, 0.5);
  EXPECT_LT((d.positionCamera() - Vector3(0.0, 0.0, 6.0)).norm(), 0.01 + 0.003 * 6.0);
  EXPECT_GT(d.confidence, 0.95);
}

TEST(GateDetector, Z16FramesGiveTheSameDetections) {
  Scene s;
  const std::vector<GateFrame> gates = test::framesOf(test::raceTrackGates());
  const GateFrame& g = gates[1];
  const Vector3 eye = g.centre - 6.0 * g.normal() + 0.4 * g.rotation.col(1);
  QuadState state = QuadState::hoverAt(eye);
  state.q = lookAt(eye, g.centre, 0.1);
  const CameraPose pose = s.camera.poseInWorld(state);
  ASSERT_EQ(s.see(pose, gates), Status::kOk);
  std::vector<std::uint16_t> mm(640 * 480);
  const Depth16Image depth16 = Depth16Image::packed(mm.data(), 640, 480);
  ASSERT_EQ(s.renderer.renderDepth(pose, gates, depth16), Status::kOk);
  GateDetections from16;
  ASSERT_EQ(s.detector.detect(depth16, &from16), Status::kOk);
  ASSERT_EQ(from16.count, s.detections.count);
  ASSERT_GE(from16.count, 1);
  for (int i = 0; i < from16.count; ++i) {
    EXPECT_LT((from16.items[i].positionCamera() - s.detections.items[i].positionCamera()).norm(), 2e-3);
    EXPECT_NEAR(from16.items[i].centre.u, s.detections.items[i].centre.u, 0.5);
  }
}

TEST(GateDetector, AssociationPicksTheNearestExpectedGateWithAPosePrior) {
  Scene s;
  const std::vector<GateFrame> gates = test::framesOf(test::raceTrackGates());
  // Gates 4 and 5 of the track stand one above the other (Gate4 at 3.5 m, Gate5 at 0.8 m): view both.
  const Vector3 between = 0.5 * (gates[3].centre + gates[4].centre);
  const Vector3 eye = between - 9.0 * gates[4].normal();
  QuadState state = QuadState::hoverAt(eye);
  state.q = lookAt(eye, between);
  const CameraPose pose = s.camera.poseInWorld(state);
  ASSERT_EQ(s.see(pose, gates), Status::kOk);
  // A prior 0.3 m and 2 deg off still tells them apart.
  CameraPose prior = pose;
  prior.position += Vector3(0.2, -0.2, 0.1);
  prior.rotation = prior.rotation * Eigen::AngleAxisd(2.0 * M_PI / 180.0, Vector3::UnitY()).toRotationMatrix();
  s.detector.associate(prior, gates, &s.detections);
  std::vector<int> found;
  for (const GateDetection& d : s.detections.view()) {
    if (d.gate_index != 3 && d.gate_index != 4) continue;  // other gates of the track in the background
    found.push_back(d.gate_index);
    EXPECT_LT(d.association_distance, 0.7);
    EXPECT_GT(d.confidence, 0.9);
    // The upper gate appears above the lower one in the image.
    const bool upper = d.gate_index == 3;
    EXPECT_EQ(upper, d.centre.v < 239.5);
  }
  std::sort(found.begin(), found.end());
  EXPECT_EQ(found, (std::vector<int>{3, 4}));
  // A prior 20 m off associates nothing.
  prior.position += Vector3(0.0, 0.0, 20.0);
  s.detector.associate(prior, gates, &s.detections);
  ASSERT_GE(s.detections.count, 2);
  for (const GateDetection& d : s.detections.view()) EXPECT_EQ(d.gate_index, -1);
}

TEST(GateDetector, GatesBehindOrOutOfViewGiveNoDetection) {
  Scene s;
  const QuadState state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0));
  const CameraPose pose = s.camera.poseInWorld(state);
  const std::vector<GateFrame> gates{
      GateFrame::upright(Vector3(-6.0, 0.0, 2.0), 0.0),         // behind
      GateFrame::upright(Vector3(2.0, 8.0, 2.0), M_PI / 2.0),   // left, outside the field of view
      GateFrame::upright(Vector3(3.0, 0.0, 20.0), 0.0),         // far above
      GateFrame::upright(Vector3(80.0, 0.0, 2.0), 0.0),         // beyond the depth range
  };
  ASSERT_EQ(s.see(pose, gates), Status::kOk);
  EXPECT_EQ(s.detections.count, 0);
}

TEST(GateDetector, GateCutOffByTheImageBorderHasLowConfidence) {
  Scene s;
  const QuadState state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0));
  const CameraPose pose = s.camera.poseInWorld(state);
  // 45 deg to the left at 4 m: the centre on the left border, half the frame outside.
  const std::vector<GateFrame> gates{GateFrame::upright(pose.position + Vector3(4.0, 4.0, 0.0), -0.75 * M_PI)};
  ASSERT_EQ(s.see(pose, gates), Status::kOk);
  ASSERT_EQ(s.detections.count, 1);
  const GateDetection& d = s.detections.items[0];
  EXPECT_TRUE(d.touches_border);
  EXPECT_LT(d.visible_fraction, 0.7);
  EXPECT_LT(d.confidence, 0.7);
}

TEST(GateDetector, GatesInFrontOfOneAnotherAreSeparatedByDepth) {
  Scene s;
  const QuadState state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0));
  const CameraPose pose = s.camera.poseInWorld(state);
  // The near gate's top-left corner hides the far gate's bottom-right corner (both at 0.23-0.26 rad off-axis).
  const Vector3 o = pose.position;
  const std::vector<GateFrame> gates{GateFrame::upright(o + Vector3(4.0, 0.0, 0.0), M_PI),
                                     GateFrame::upright(o + Vector3(10.0, 3.3, 3.3), M_PI)};
  ASSERT_EQ(s.see(pose, gates), Status::kOk);
  s.detector.associate(pose, gates, &s.detections);
  ASSERT_EQ(s.detections.count, 2);
  const GateDetection& near = s.detections.items[0];  // the larger region comes first
  const GateDetection& far = s.detections.items[1];
  EXPECT_EQ(near.gate_index, 0);
  EXPECT_EQ(far.gate_index, 1);
  EXPECT_LT((near.positionCamera() - pose.toCamera(gates[0].centre)).norm(), 0.01);
  EXPECT_GT(near.confidence, 0.95);
  EXPECT_LT(far.visible_fraction, 0.95);  // partly hidden: its centre is biased, and it says so
  EXPECT_LT(far.confidence, near.confidence);
}

TEST(GateDetector, SolidBlobIsNotTakenForAGate) {
  Scene s;
  std::fill(s.pixels.begin(), s.pixels.end(), kInf);
  for (int v = 200; v < 300; ++v)
    for (int u = 250; u < 350; ++u) s.depth.at(u, v) = 4.0f;
  ASSERT_EQ(s.detector.detect(s.depth, &s.detections), Status::kOk);
  ASSERT_EQ(s.detections.count, 1);
  EXPECT_TRUE(s.detections.items[0].opening_blocked);
  EXPECT_LT(s.detections.items[0].confidence, 0.25);
}

TEST(GateDetector, ReportsAtMostSixteenAndCountsTheRest) {
  Scene s;
  const QuadState state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0));
  const CameraPose pose = s.camera.poseInWorld(state);
  std::vector<GateFrame> gates;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j)
      gates.push_back(GateFrame::upright(pose.position + Vector3(20.0, 3.0 * (i - 2), 3.0 * (j - 1.5)), M_PI));
  ASSERT_EQ(s.see(pose, gates), Status::kOk);
  EXPECT_EQ(s.detections.count, GateDetections::kCapacity);
  EXPECT_EQ(s.detections.dropped, 4);
  for (const GateDetection& d : s.detections.view()) EXPECT_GT(d.confidence, 0.9);
}

TEST(GateDetector, RunCapacityReachedIsSaturatedNotAFailure) {
  GateDetectorParams p;
  p.max_runs = 100;  // a frontal gate at 5 m has 2 runs per row through its sides
  Scene s({}, p);
  const QuadState state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0));
  const CameraPose pose = s.camera.poseInWorld(state);
  const std::vector<GateFrame> gates{GateFrame::upright(pose.position + Vector3(5.0, 0.0, 0.0), M_PI)};
  EXPECT_EQ(s.see(pose, gates), Status::kSaturated);
  ASSERT_EQ(s.detections.count, 1);  // the top of the frame, seen before the capacity ran out
  EXPECT_LT(s.detections.items[0].visible_fraction, 0.9);
}

TEST(GateDetector, BadInputsGiveNoDetections) {
  Scene s;
  s.detections.count = 3;
  EXPECT_EQ(s.detector.detect(ConstDepthImage::packed(s.pixels.data(), 320, 240), &s.detections),
            Status::kInvalidInput);
  EXPECT_EQ(s.detections.count, 0);
  EXPECT_EQ(s.detector.detect(s.depth, nullptr), Status::kInvalidInput);
}

TEST(GateDetector, FramesAllocateNothing) {
  GateRendererParams noisy;
  noisy.depth_noise_std = 0.01;
  Scene s(noisy);
  const std::vector<GateFrame> gates = test::framesOf(test::raceTrackGates());
  const Vector3 eye = gates[2].centre - 7.0 * gates[2].normal();
  QuadState state = QuadState::hoverAt(eye);
  state.q = lookAt(eye, gates[2].centre);
  const CameraPose pose = s.camera.poseInWorld(state);
  ASSERT_EQ(s.renderer.renderDepth(pose, gates, s.depth), Status::kOk);
  std::vector<std::uint16_t> mm(640 * 480);
  ASSERT_EQ(s.renderer.renderDepth(pose, gates, Depth16Image::packed(mm.data(), 640, 480)), Status::kOk);
  GateDetections from16;
  const test::AllocationScope scope;
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(s.detector.detect(s.depth, &s.detections), Status::kOk);
    s.detector.associate(pose, gates, &s.detections);
    ASSERT_EQ(s.detector.detect(ConstDepth16Image::packed(mm.data(), 640, 480), &from16), Status::kOk);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GE(s.detections.count, 1);
}

std::string errorOf(const std::string& yaml) {
  try {
    GateDetectorParams::fromParams(ParamNode::fromString(yaml, "detector.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(GateDetectorParams, ReadFromYamlAndBadValuesNameTheirKey) {
  const GateDetectorParams p = GateDetectorParams::fromParams(
      ParamNode::fromString("{max_depth: 30.0, min_pixels: 50, gate_inner: 2.4, gate_outer: 3.0}", "d.yaml"));
  EXPECT_DOUBLE_EQ(p.max_depth, 30.0);
  EXPECT_EQ(p.min_pixels, 50);
  EXPECT_DOUBLE_EQ(p.gate_inner, 2.4);
  EXPECT_NE(errorOf("{min_depth: 0.0}").find("key 'min_depth'"), std::string::npos);
  EXPECT_NE(errorOf("{max_depth: 0.05}").find("key 'max_depth'"), std::string::npos);
  EXPECT_NE(errorOf("{gate_outer: 1.0}").find("key 'gate_outer'"), std::string::npos);
  EXPECT_NE(errorOf("{min_pixels: 1}").find("key 'min_pixels'"), std::string::npos);
  EXPECT_NE(errorOf("{min_confidence: 2.0}").find("key 'min_confidence'"), std::string::npos);
  EXPECT_NE(errorOf("{threshold: 2.0}").find("threshold"), std::string::npos);
}

}  // namespace
}  // namespace agi
