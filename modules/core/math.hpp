#pragma once
// Small geometric helpers shared by every module.
//
// Conventions (DESIGN.md): world z up; body x forward, z along thrust; Hamilton quaternions, body-to-world,
// written w,x,y,z in files and messages. Eigen stores x,y,z,w internally: the only conversions are here.
#include <Eigen/Dense>

namespace agi {

using Vector3 = Eigen::Vector3d;
using Vector4 = Eigen::Vector4d;
using Matrix3 = Eigen::Matrix3d;
using Matrix4 = Eigen::Matrix4d;
using Quaternion = Eigen::Quaterniond;

/// Standard gravity [m/s^2] (ISO 80000-3); world frame gravity is (0, 0, -kGravity).
inline constexpr double kGravity = 9.80665;
inline const Vector3 kGravityVector{0.0, 0.0, -kGravity};

/// Quaternion from w,x,y,z (the order used in every file and message).
inline Quaternion quatFromWxyz(double w, double x, double y, double z) { return Quaternion(w, x, y, z); }
inline Quaternion quatFromWxyz(const Vector4& wxyz) { return Quaternion(wxyz(0), wxyz(1), wxyz(2), wxyz(3)); }
/// w,x,y,z vector of a quaternion.
inline Vector4 quatToWxyz(const Quaternion& q) { return Vector4(q.w(), q.x(), q.y(), q.z()); }

/// Skew-symmetric matrix: skew(a) * b == a.cross(b).
inline Matrix3 skew(const Vector3& a) {
  Matrix3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// Time derivative of a body-to-world quaternion for body rates w: q_dot = 1/2 q (x) [0, w].
inline Vector4 quatDerivativeWxyz(const Quaternion& q, const Vector3& w) {
  const Quaternion qd = q * Quaternion(0.0, w.x(), w.y(), w.z());
  return 0.5 * Vector4(qd.w(), qd.x(), qd.y(), qd.z());
}

/// Exponential map of a rotation vector (axis * angle) to a unit quaternion; exact for small angles too.
inline Quaternion quatExp(const Vector3& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle < 1e-9) {
    const Vector3 half = 0.5 * rotation_vector;
    return Quaternion(1.0, half.x(), half.y(), half.z()).normalized();
  }
  const Vector3 axis = rotation_vector / angle;
  const double s = std::sin(0.5 * angle);
  return Quaternion(std::cos(0.5 * angle), s * axis.x(), s * axis.y(), s * axis.z());
}

/// Logarithmic map of a unit quaternion to a rotation vector in (-pi, pi].
inline Vector3 quatLog(const Quaternion& q_in) {
  Quaternion q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Vector3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-12) return 2.0 * v;
  return 2.0 * std::atan2(s, q.w()) * v / s;
}

/// Heading of a body-to-world rotation: angle of the body x axis projected onto the world xy plane.
inline double yawOf(const Quaternion& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

/// Rotation about world z by yaw.
inline Quaternion quatFromYaw(double yaw) { return Quaternion(std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)); }

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

}  // namespace agi
