#include "modules/controllers/thrust_allocation.hpp"

#include <gtest/gtest.h>

namespace agi {
namespace {

class ThrustAllocationTest : public ::testing::Test {
 protected:
  QuadrotorModel model_ = QuadrotorModel::fromFile("hardware/quads/kingfisher.yaml");
  ThrustAllocator alloc_{model_};

  void expectInsideLimits(const Vector4& f) const {
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(f(i), model_.thrust_min - 1e-9) << "rotor " << i;
      EXPECT_LE(f(i), model_.thrust_max + 1e-9) << "rotor " << i;
    }
  }
};

TEST_F(ThrustAllocationTest, FeasibleWrenchRoundTripsThroughTheAllocationMatrix) {
  const double t = 12.0;
  const Vector3 tau(0.05, -0.08, 0.01);
  const AllocationResult r = alloc_.allocate(t, tau);
  EXPECT_FALSE(r.saturated());
  const Vector4 w = model_.allocationMatrix() * r.thrusts;
  EXPECT_NEAR(w(0), t, 1e-12);
  EXPECT_NEAR((w.tail<3>() - tau).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.wrench - w).norm(), 0.0, 1e-12);
}

TEST_F(ThrustAllocationTest, LargeYawTorqueIsReducedFirstKeepingRollPitchAndCollective) {
  const double t = 20.0;
  const Vector3 tau(0.1, -0.1, 1.0);  // 1 N m of yaw needs ~16 N of differential thrust
  const AllocationResult r = alloc_.allocate(t, tau);
  EXPECT_TRUE(r.yaw_reduced);
  EXPECT_FALSE(r.collective_shifted);
  EXPECT_FALSE(r.roll_pitch_scaled);
  expectInsideLimits(r.thrusts);
  EXPECT_NEAR(r.wrench(0), t, 1e-9);
  EXPECT_NEAR(r.wrench(1), tau.x(), 1e-9);
  EXPECT_NEAR(r.wrench(2), tau.y(), 1e-9);
  EXPECT_GT(r.wrench(3), 0.0);  // as much yaw as fits, same sign
  EXPECT_LT(r.wrench(3), tau.z());
  // "As much as fits": some rotor sits at a limit.
  const bool at_limit = (r.thrusts.array() >= model_.thrust_max - 1e-9).any() ||
                        (r.thrusts.array() <= model_.thrust_min + 1e-9).any();
  EXPECT_TRUE(at_limit);
}

TEST_F(ThrustAllocationTest, RollTorqueAtFullThrustShiftsCollectiveAndKeepsRollPitch) {
  const double t = 4.0 * model_.thrust_max;  // every rotor at its maximum: any torque needs less collective
  const Vector3 tau(0.3, 0.0, 0.0);
  const AllocationResult r = alloc_.allocate(t, tau);
  EXPECT_TRUE(r.collective_shifted);
  EXPECT_FALSE(r.roll_pitch_scaled);
  expectInsideLimits(r.thrusts);
  EXPECT_NEAR(r.wrench(1), tau.x(), 1e-9);
  EXPECT_NEAR(r.wrench(2), 0.0, 1e-9);
  EXPECT_LT(r.wrench(0), t);
  EXPECT_GT(r.wrench(0), t - 8.0);
}

TEST_F(ThrustAllocationTest, RollTorqueBeyondTheThrustRangeIsScaledLast) {
  const Vector3 tau(5.0, 2.0, 0.3);  // far beyond (thrust_max - thrust_min) * arm
  const AllocationResult r = alloc_.allocate(15.0, tau);
  EXPECT_TRUE(r.roll_pitch_scaled);
  expectInsideLimits(r.thrusts);
  // Direction of the roll/pitch torque is kept, magnitude reduced.
  const Eigen::Vector2d got = r.wrench.segment<2>(1);
  const Eigen::Vector2d want = tau.head<2>();
  EXPECT_GT(got.norm(), 0.1);
  EXPECT_LT(got.norm(), want.norm());
  EXPECT_NEAR(got.normalized().dot(want.normalized()), 1.0, 1e-9);
}

TEST_F(ThrustAllocationTest, ThrustBelowMinimumIsRaisedToTheLimit) {
  const AllocationResult r = alloc_.allocate(0.0, Vector3::Zero());
  expectInsideLimits(r.thrusts);
  EXPECT_TRUE(r.collective_shifted);
  EXPECT_NEAR(r.wrench(0), model_.collectiveThrustMin(), 1e-9);
}

}  // namespace
}  // namespace agi
