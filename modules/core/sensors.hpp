#pragma once
// Measurements as modules receive them. Stamps are seconds on the executive's clock.
#include <cmath>

#include "modules/core/math.hpp"

namespace agi {

/// IMU sample: specific force (accelerometer) and body rates (gyro), both in the body frame.
struct ImuSample {
  double t{NAN};
  Vector3 acc{Vector3::Zero()};   ///< [m/s^2], specific force (gravity excluded: hover reads +g along body z)
  Vector3 gyro{Vector3::Zero()};  ///< [rad/s]
};

/// Pose measurement (motion capture, VIO): position in world, body-to-world attitude.
struct Pose {
  double t{NAN};
  Vector3 p{Vector3::Zero()};
  Quaternion q{Quaternion::Identity()};
};

}  // namespace agi
