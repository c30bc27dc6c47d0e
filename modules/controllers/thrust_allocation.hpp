#pragma once
// Single-rotor thrust allocation with priorities (the last stage of the geometric controller, Sun et al.,
// IEEE T-RO 2022, Sec. III-B; priorities as in Faessler et al., RA-L 2017, "thrust mixing, saturation").
//
//   f = B^-1 [T; tau]                      B: allocation matrix of QuadrotorModel ([T; tau] = B f)
//
// Inputs: collective thrust T [N] along body z, body torque tau [N m] (body frame).
// Output: rotor thrusts f [N] in the rotor order of the quadrotor file, inside [thrust_min, thrust_max].
// When the unconstrained f leaves the box, the wrench is degraded in this order, each step only as far as needed:
//   1. scale the yaw torque tau_z down (yaw matters least for position tracking);
//   2. with roll/pitch torque kept, shift the collective thrust T to the nearest feasible value
//      (then give back as much yaw torque as now fits);
//   3. scale the roll/pitch torque down until some collective thrust fits, take the nearest such T;
//   4. clamp (only rounding is left at this point).
// Every step is linear in one scalar, so the feasible range of that scalar is an interval computed in closed form:
// no iteration, no allocation.
#include "modules/core/math.hpp"
#include "modules/core/quadrotor.hpp"

namespace agi {

struct AllocationResult {
  Vector4 thrusts{Vector4::Zero()};  ///< [N], rotor order
  Vector4 wrench{Vector4::Zero()};   ///< [T; tau] actually realised, B * thrusts
  bool yaw_reduced{false};
  bool collective_shifted{false};
  bool roll_pitch_scaled{false};
  bool saturated() const { return yaw_reduced || collective_shifted || roll_pitch_scaled; }
};

class ThrustAllocator {
 public:
  /// Precomputes B and B^-1 from the model (the model is validated: B is invertible).
  explicit ThrustAllocator(const QuadrotorModel& model);

  /// Rotor thrusts for collective thrust T [N] and body torque tau [N m]. Real-time safe.
  AllocationResult allocate(double collective_thrust, const Vector3& torque) const;

  const Matrix4& allocation() const { return b_; }
  const Matrix4& allocationInverse() const { return b_inv_; }

 private:
  bool feasible(const Vector4& f) const;
  /// Largest s in [0, 1] with base + s * dir inside the box (base must be inside).
  double maxScale(const Vector4& base, const Vector4& dir) const;
  /// Interval [lo, hi] of c such that base + c * dir is inside the box (dir entries > 0); false when empty.
  bool shiftInterval(const Vector4& base, const Vector4& dir, double* lo, double* hi) const;

  Matrix4 b_;
  Matrix4 b_inv_;
  double f_min_;
  double f_max_;
};

}  // namespace agi
