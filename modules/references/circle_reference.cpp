#include "modules/references/circle_reference.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include "modules/core/params.hpp"

namespace agi {

std::optional<std::pair<std::string, std::string>> CirclePlan::validationError() const {
  using E = std::pair<std::string, std::string>;
  if (!centre.allFinite()) return E{"centre", "a finite centre [m]"};
  if (!(radius > 0.0) || !std::isfinite(radius)) return E{"radius", "a positive radius [m]"};
  if (!(speed > 0.0) || !std::isfinite(speed)) return E{"speed", "a positive speed [m/s]"};
  if (!(ramp_time > 0.0) || !std::isfinite(ramp_time)) return E{"ramp_time", "a positive ramp time [s]"};
  if (!(laps > 0.0) || !std::isfinite(laps)) return E{"laps", "a positive number of laps"};
  // The two ramps together cover speed * ramp_time of arc.
  if (2.0 * M_PI * radius * laps < speed * ramp_time)
    return E{"laps", "enough laps for the ramps (2 pi radius laps >= speed ramp_time = " +
                         std::to_string(speed * ramp_time) + " m)"};
  if (!std::isfinite(start_angle)) return E{"start_angle", "a finite angle [rad]"};
  if (!std::isfinite(yaw)) return E{"yaw", "a finite heading [rad]"};
  return std::nullopt;
}

CirclePlan CirclePlan::fromParams(const ParamNode& node) {
  CirclePlan plan;
  plan.centre = node.get<Vector3>("centre", plan.centre);
  plan.radius = node.get<double>("radius", plan.radius);
  plan.speed = node.get<double>("speed", plan.speed);
  plan.laps = node.get<double>("laps", plan.laps);
  plan.ramp_time = node.get<double>("ramp_time", plan.ramp_time);
  plan.start_angle = node.get<double>("start_angle", plan.start_angle);
  plan.clockwise = node.get<bool>("clockwise", plan.clockwise);
  const std::string yaw_mode = node.get<std::string>("yaw_mode", "constant");
  node.require(yaw_mode == "constant" || yaw_mode == "tangential", "yaw_mode", "'constant' or 'tangential'");
  plan.tangential_yaw = yaw_mode == "tangential";
  plan.yaw = node.get<double>("yaw", plan.yaw);
  if (const auto err = plan.validationError()) node.fail(err->first, err->second);
  return plan;
}

CircleReference::CircleReference(const CirclePlan& plan, const QuadrotorModel& model)
    : plan_(plan), flatness_(model), omega_(plan.speed / plan.radius) {
  if (const auto err = plan.validationError())
    throw ConfigError("circle plan: key '" + err->first + "': expected " + err->second);
  cruise_time_ = (2.0 * M_PI * plan.laps - omega_ * plan.ramp_time) / omega_;
  duration_ = 2.0 * plan.ramp_time + cruise_time_;
}

namespace {
/// psi and its first four derivatives while ramping up, at x = t / T_r in [0, 1].
void rampUp(double x, double omega, double ramp, double d[5]) {
  const double x2 = x * x, x3 = x2 * x, x4 = x3 * x;
  d[0] = omega * ramp * x4 * x * (7.0 - 14.0 * x + 10.0 * x2 - 2.5 * x3);
  d[1] = omega * x4 * (35.0 - 84.0 * x + 70.0 * x2 - 20.0 * x3);
  d[2] = omega / ramp * x3 * (140.0 - 420.0 * x + 420.0 * x2 - 140.0 * x3);
  d[3] = omega / (ramp * ramp) * x2 * (420.0 - 1680.0 * x + 2100.0 * x2 - 840.0 * x3);
  d[4] = omega / (ramp * ramp * ramp) * x * (840.0 - 5040.0 * x + 8400.0 * x2 - 4200.0 * x3);
}
}  // namespace

FlatOutput CircleReference::flatOutput(double t) const {
  const double tc = std::clamp(t, 0.0, duration_);
  const double tr = plan_.ramp_time;
  double psi[5];
  if (tc < tr) {
    rampUp(tc / tr, omega_, tr, psi);
  } else if (tc <= tr + cruise_time_) {
    psi[0] = 0.5 * omega_ * tr + omega_ * (tc - tr);
    psi[1] = omega_;
    psi[2] = psi[3] = psi[4] = 0.0;
  } else {
    // Mirror of the ramp up about the end: u = duration - t.
    double up[5];
    rampUp((duration_ - tc) / tr, omega_, tr, up);
    psi[0] = 2.0 * M_PI * plan_.laps - up[0];
    psi[1] = up[1];
    psi[2] = -up[2];
    psi[3] = up[3];
    psi[4] = -up[4];
  }
  const double dir = plan_.clockwise ? -1.0 : 1.0;
  const double phi = plan_.start_angle + dir * psi[0];
  const double p1 = dir * psi[1], p2 = dir * psi[2], p3 = dir * psi[3], p4 = dir * psi[4];
  using C = std::complex<double>;
  const C i(0.0, 1.0);
  const C e = plan_.radius * std::exp(i * phi);
  const C d1 = i * p1 * e;
  const C d2 = (i * p2 - p1 * p1) * e;
  const C d3 = (i * p3 - 3.0 * p1 * p2 - i * p1 * p1 * p1) * e;
  const C d4 = (i * p4 - 4.0 * p1 * p3 - 3.0 * p2 * p2 - 6.0 * i * p1 * p1 * p2 + p1 * p1 * p1 * p1) * e;
  FlatOutput x;
  x.p = plan_.centre + Vector3(e.real(), e.imag(), 0.0);
  x.v = Vector3(d1.real(), d1.imag(), 0.0);
  x.a = Vector3(d2.real(), d2.imag(), 0.0);
  x.j = Vector3(d3.real(), d3.imag(), 0.0);
  x.s = Vector3(d4.real(), d4.imag(), 0.0);
  if (plan_.tangential_yaw) {
    x.yaw = phi + dir * 0.5 * M_PI;
    x.yaw_rate = p1;
    x.yaw_acceleration = p2;
  } else {
    x.yaw = plan_.yaw;
  }
  return x;
}

void CircleReference::sample(double t, Setpoint* out) const {
  const double tc = std::clamp(t, 0.0, duration_);
  flatness_.compute(tc, flatOutput(tc), out);
}

}  // namespace agi
