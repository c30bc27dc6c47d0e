#include "modules/controllers/thrust_allocation.hpp"

#include <algorithm>
#include <limits>

namespace agi {
namespace {
// Slack for the box tests: thrusts are compared in N, rounding of B^-1 products is far below this.
constexpr double kTolerance = 1e-9;
}  // namespace

ThrustAllocator::ThrustAllocator(const QuadrotorModel& model)
    : b_(model.allocationMatrix()),
      b_inv_(model.allocationInverse()),
      f_min_(model.thrust_min),
      f_max_(model.thrust_max) {}

bool ThrustAllocator::feasible(const Vector4& f) const {
  return (f.array() >= f_min_ - kTolerance).all() && (f.array() <= f_max_ + kTolerance).all();
}

double ThrustAllocator::maxScale(const Vector4& base, const Vector4& dir) const {
  double s = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (dir(i) > 0.0) s = std::min(s, (f_max_ - base(i)) / dir(i));
    if (dir(i) < 0.0) s = std::min(s, (f_min_ - base(i)) / dir(i));
  }
  return std::clamp(s, 0.0, 1.0);
}

bool ThrustAllocator::shiftInterval(const Vector4& base, const Vector4& dir, double* lo, double* hi) const {
  *lo = -std::numeric_limits<double>::infinity();
  *hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    if (!(dir(i) > 0.0)) return false;  // collective must raise every rotor (true for any usable layout)
    *lo = std::max(*lo, (f_min_ - base(i)) / dir(i));
    *hi = std::min(*hi, (f_max_ - base(i)) / dir(i));
  }
  return *lo <= *hi;
}

AllocationResult ThrustAllocator::allocate(double collective_thrust, const Vector3& torque) const {
  AllocationResult r;
  const Vector4 dir_t = b_inv_.col(0);
  const Vector4 f_t = dir_t * collective_thrust;
  const Vector4 f_rp = b_inv_.col(1) * torque.x() + b_inv_.col(2) * torque.y();
  const Vector4 f_yaw = b_inv_.col(3) * torque.z();

  r.thrusts = f_t + f_rp + f_yaw;
  if (!feasible(r.thrusts)) {
    const Vector4 base = f_t + f_rp;
    double lo = 0.0, hi = 0.0;
    if (feasible(base)) {
      // 1. Only yaw has to give.
      const double s = maxScale(base, f_yaw);
      r.yaw_reduced = s < 1.0;
      r.thrusts = base + s * f_yaw;
    } else if (shiftInterval(f_rp, dir_t, &lo, &hi)) {
      // 2. Roll/pitch fit at some collective thrust: take the nearest one, then give back what yaw fits.
      r.collective_shifted = true;
      const Vector4 shifted = f_rp + dir_t * std::clamp(collective_thrust, lo, hi);
      const double s = maxScale(shifted, f_yaw);
      r.yaw_reduced = s < 1.0 && torque.z() != 0.0;
      r.thrusts = shifted + s * f_yaw;
    } else {
      // 3. The roll/pitch spread alone exceeds the box: largest scale s of f_rp for which an interval of
      // collective thrust exists. Pairwise condition (f_min - s rp_i)/d_i <= (f_max - s rp_j)/d_j.
      r.collective_shifted = true;
      r.roll_pitch_scaled = true;
      r.yaw_reduced = torque.z() != 0.0;  // no room is left for yaw at the scale where roll/pitch just fit
      double s = 1.0;
      const bool positive = (dir_t.array() > 0.0).all();
      for (int i = 0; i < 4 && positive; ++i) {
        for (int j = 0; j < 4; ++j) {
          const double k = f_rp(j) / dir_t(j) - f_rp(i) / dir_t(i);
          if (k > 0.0) s = std::min(s, (f_max_ / dir_t(j) - f_min_ / dir_t(i)) / k);
        }
      }
      s = positive ? std::clamp(s, 0.0, 1.0) : 0.0;
      const Vector4 scaled = s * f_rp;
      // At this scale the interval is a single point; rounding may make it marginally empty.
      shiftInterval(scaled, dir_t, &lo, &hi);
      r.thrusts = scaled + dir_t * (lo <= hi ? std::clamp(collective_thrust, lo, hi) : 0.5 * (lo + hi));
    }
    // 4. Only rounding (or a layout without a positive collective direction) can be left outside the box.
    r.thrusts = r.thrusts.cwiseMax(f_min_).cwiseMin(f_max_);
  }
  r.wrench = b_ * r.thrusts;
  return r;
}

}  // namespace agi
