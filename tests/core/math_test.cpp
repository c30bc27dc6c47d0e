#include "modules/core/math.hpp"

#include <gtest/gtest.h>

namespace agi {
namespace {

TEST(QuatExp, AndQuatLogAreInversesForRotationsBelowPi) {
  const Vector3 vectors[] = {{0.3, -0.2, 0.1}, {1.0, 2.0, -0.5}, {0.0, 0.0, 3.0}, {1e-10, -2e-10, 3e-10},
                             {-2.0, 0.5, 1.0}};
  for (const Vector3& r : vectors) {
    ASSERT_LT(r.norm(), M_PI);
    const Quaternion q = quatExp(r);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((quatLog(q) - r).norm(), 1e-12) << r.transpose();
  }
}

TEST(QuatExp, RotatesAboutTheAxisByTheAngle) {
  const Quaternion q = quatExp(Vector3(0.0, 0.0, M_PI / 2.0));
  EXPECT_LT((q * Vector3::UnitX() - Vector3::UnitY()).norm(), 1e-15);
}

TEST(QuatLog, TakesTheShortestRotationForANegatedQuaternion) {
  const Vector3 r(0.4, -0.3, 0.2);
  Quaternion q = quatExp(r);
  q.coeffs() = -q.coeffs();
  EXPECT_LT((quatLog(q) - r).norm(), 1e-12);
}

TEST(QuatDerivative, MatchesAFiniteDifferenceOfTheRotatingQuaternion) {
  const Quaternion q0 = quatExp(Vector3(0.3, -0.7, 1.1));
  const Vector3 w(1.5, -2.0, 0.7);
  const double h = 1e-6;
  // Body rates: q(t) = q0 (x) exp(w t).
  const Vector4 numeric = (quatToWxyz(q0 * quatExp(w * h)) - quatToWxyz(q0 * quatExp(-w * h))) / (2.0 * h);
  EXPECT_LT((quatDerivativeWxyz(q0, w) - numeric).norm(), 1e-9);
}

TEST(QuatWxyz, RoundTripKeepsTheScalarFirst) {
  const Quaternion q = quatFromWxyz(0.5, 0.5, -0.5, 0.5);
  EXPECT_EQ(q.w(), 0.5);
  EXPECT_EQ(q.y(), -0.5);
  EXPECT_EQ(quatToWxyz(q), Vector4(0.5, 0.5, -0.5, 0.5));
}

TEST(YawOf, RecoversTheHeadingOfAYawRotation) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.5}) EXPECT_NEAR(yawOf(quatFromYaw(yaw)), yaw, 1e-14);
}

TEST(YawOf, IgnoresRollAndPitchAppliedAfterTheHeading) {
  // Z-Y-X Euler angles: R = Rz(yaw) Ry(pitch) Rx(roll).
  const double yaw = 1.2;
  const Quaternion q = quatFromYaw(yaw) * Quaternion(Eigen::AngleAxisd(0.3, Vector3::UnitY())) *
                       Quaternion(Eigen::AngleAxisd(-0.4, Vector3::UnitX()));
  EXPECT_NEAR(yawOf(q), yaw, 1e-14);
}

TEST(Skew, TimesAVectorIsTheCrossProduct) {
  const Vector3 a(1.0, -2.0, 3.0), b(0.5, 4.0, -1.0);
  EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(WrapAngle, MapsIntoMinusPiExcludedToPi) {
  EXPECT_NEAR(wrapAngle(3.0 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(0.5 + 4.0 * M_PI), 0.5, 1e-12);
}

}  // namespace
}  // namespace agi
