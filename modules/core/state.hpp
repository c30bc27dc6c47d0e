#pragma once
// The quadrotor state of the paper (Agilicious, Sec. "Software", state definition):
//   x = [p, q, v, w, a, tau, j, s, b_w, b_a, f_d, f]
// p position [m] (world), q attitude (body-to-world), v velocity [m/s] (world), w body rates [rad/s] (body),
// a linear acceleration [m/s^2] (world), tau body torque [N m] (body), j jerk [m/s^3] and s snap [m/s^4] (world),
// b_w gyro bias [rad/s] and b_a accelerometer bias [m/s^2] (body), f_d disturbance force [N] (world),
// f single-rotor thrusts [N] in the rotor order of the quadrotor file. t is the time stamp [s].
#include <cmath>

#include "modules/core/math.hpp"

namespace agi {

struct QuadState {
  double t{NAN};
  Vector3 p{Vector3::Zero()};
  Quaternion q{Quaternion::Identity()};
  Vector3 v{Vector3::Zero()};
  Vector3 w{Vector3::Zero()};
  Vector3 a{Vector3::Zero()};
  Vector3 tau{Vector3::Zero()};
  Vector3 j{Vector3::Zero()};
  Vector3 s{Vector3::Zero()};
  Vector3 bw{Vector3::Zero()};
  Vector3 ba{Vector3::Zero()};
  Vector3 fd{Vector3::Zero()};
  Vector4 f{Vector4::Zero()};

  /// A state at rest at p, with heading yaw.
  static QuadState hoverAt(const Vector3& position, double yaw = 0.0, double time = 0.0) {
    QuadState x;
    x.t = time;
    x.p = position;
    x.q = quatFromYaw(yaw);
    return x;
  }

  /// Stamped and all kinematic entries finite (the check every consumer makes before trusting an estimate).
  bool valid() const {
    return std::isfinite(t) && p.allFinite() && q.coeffs().allFinite() && v.allFinite() && w.allFinite() &&
           std::abs(q.norm() - 1.0) < 1e-3;
  }
};

}  // namespace agi
