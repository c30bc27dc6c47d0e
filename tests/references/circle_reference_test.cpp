#include "modules/references/circle_reference.hpp"

#include <gtest/gtest.h>

#include "modules/core/params.hpp"
#include "tests/references/test_support.hpp"

namespace agi {
namespace {

CirclePlan paperCircle() {
  CirclePlan plan;  // the paper's VIO circle: r = 4 m at 5 m/s
  plan.centre = Vector3(1.0, -2.0, 1.5);
  plan.radius = 4.0;
  plan.speed = 5.0;
  plan.laps = 2.0;
  plan.ramp_time = 2.0;
  return plan;
}

TEST(CircleReference, CruisesAtTheSpeedOnTheRadiusAndHeight) {
  const CircleReference ref(paperCircle(), test::kingfisher());
  const double omega = 5.0 / 4.0;
  EXPECT_NEAR(ref.duration(), 2.0 * 2.0 + (4.0 * M_PI - omega * 2.0) / omega, 1e-12);
  for (double t = 0.0; t <= ref.duration(); t += 0.05) {
    const FlatOutput x = ref.flatOutput(t);
    EXPECT_NEAR((x.p - Vector3(1.0, -2.0, 1.5)).head<2>().norm(), 4.0, 1e-12);
    EXPECT_NEAR(x.p.z(), 1.5, 1e-12);
    EXPECT_LE(x.v.norm(), 5.0 + 1e-12);
    if (t > 2.0 && t < ref.duration() - 2.0) {
      EXPECT_NEAR(x.v.norm(), 5.0, 1e-12);
      EXPECT_NEAR(x.a.norm(), 25.0 / 4.0, 1e-9);  // centripetal v^2 / r
    }
  }
  const FlatOutput start = ref.flatOutput(0.0), end = ref.flatOutput(ref.duration());
  EXPECT_LT(start.v.norm() + start.a.norm() + start.j.norm() + end.v.norm() + end.a.norm() + end.j.norm(), 1e-12);
  EXPECT_TRUE(start.p.isApprox(Vector3(5.0, -2.0, 1.5)));
  EXPECT_LT((end.p - start.p).norm(), 1e-9);  // whole laps end where they started
}

TEST(CircleReference, DerivativesMatchFiniteDifferencesAndAreContinuousAtTheRamps) {
  const CircleReference ref(paperCircle(), test::kingfisher());
  const double h = 1e-5;
  for (double t : {0.3, 1.0, 1.7, 3.0, 9.0, ref.duration() - 1.2}) {
    const FlatOutput x = ref.flatOutput(t), b = ref.flatOutput(t - h), a = ref.flatOutput(t + h);
    EXPECT_LT(((a.p - b.p) / (2 * h) - x.v).norm(), 1e-6);
    EXPECT_LT(((a.v - b.v) / (2 * h) - x.a).norm(), 1e-6);
    EXPECT_LT(((a.a - b.a) / (2 * h) - x.j).norm(), 1e-5);
    EXPECT_LT(((a.j - b.j) / (2 * h) - x.s).norm(), 1e-4);
  }
  for (double t : {2.0, ref.duration() - 2.0}) {
    const FlatOutput l = ref.flatOutput(t - 1e-9), r = ref.flatOutput(t + 1e-9);
    EXPECT_LT((l.s - r.s).norm(), 1e-6) << t;
    EXPECT_LT((l.j - r.j).norm(), 1e-6) << t;
  }
}

TEST(CircleReference, TangentialYawFollowsTheVelocity) {
  CirclePlan plan = paperCircle();
  plan.tangential_yaw = true;
  for (bool cw : {false, true}) {
    plan.clockwise = cw;
    const CircleReference ref(plan, test::kingfisher());
    Setpoint sp;
    ref.sample(5.0, &sp);
    EXPECT_NEAR(wrapAngle(yawOf(sp.state.q) - std::atan2(sp.state.v.y(), sp.state.v.x())), 0.0, 1e-9);
    EXPECT_NEAR(sp.state.w.z(), (cw ? -1.0 : 1.0) * 5.0 / 4.0 * std::cos(std::atan(25.0 / 4.0 / kGravity)), 1e-6);
  }
}

TEST(CircleReference, RejectsBadPlansNamingTheKey) {
  try {
    CirclePlan::fromParams(ParamNode::fromString("radius: -1\n", "circle.yaml"));
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'radius'"), std::string::npos) << e.what();
  }
  try {
    CirclePlan::fromParams(ParamNode::fromString("laps: 0.1\nspeed: 10\n", "circle.yaml"));
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'laps'"), std::string::npos) << e.what();
  }
}

TEST(CircleReference, SampleDoesNotAllocate) {
  const CircleReference ref(paperCircle(), test::kingfisher());
  Setpoint sp;
  const std::size_t before = test::allocationCount();
  for (double t = 0.0; t < ref.duration(); t += 0.01) ref.sample(t, &sp);
  EXPECT_EQ(test::allocationCount(), before);
  EXPECT_TRUE(sp.input.valid());
}

}  // namespace
}  // namespace agi
