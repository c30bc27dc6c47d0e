#include "ipc/convert.hpp"

namespace agi::ipc {
namespace {

Vec3 arr(const Vector3& v) { return {v.x(), v.y(), v.z()}; }
Vec4 arr(const Vector4& v) { return {v(0), v(1), v(2), v(3)}; }
QuatWxyz arr(const Quaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
Vector3 vec(const Vec3& a) { return {a[0], a[1], a[2]}; }
Vector4 vec(const Vec4& a) { return {a[0], a[1], a[2], a[3]}; }
Quaternion quat(const QuatWxyz& a) { return quatFromWxyz(a[0], a[1], a[2], a[3]); }

}  // namespace

void toIpc(const QuadState& x, StateEstimate& out) noexcept {
  out.t = x.t;
  out.p = arr(x.p);
  out.q = arr(x.q);
  out.v = arr(x.v);
  out.w = arr(x.w);
  out.a = arr(x.a);
  out.bw = arr(x.bw);
  out.ba = arr(x.ba);
  out.fd = arr(x.fd);
}

QuadState fromIpc(const StateEstimate& m) noexcept {
  QuadState x;
  x.t = m.t;
  x.p = vec(m.p);
  x.q = quat(m.q);
  x.v = vec(m.v);
  x.w = vec(m.w);
  x.a = vec(m.a);
  x.bw = vec(m.bw);
  x.ba = vec(m.ba);
  x.fd = vec(m.fd);
  return x;
}

ImuReading toIpc(const ImuSample& s) noexcept { return {s.t, arr(s.acc), arr(s.gyro)}; }

ImuSample fromIpc(const ImuReading& r) noexcept {
  ImuSample s;
  s.t = r.t;
  s.acc = vec(r.acc);
  s.gyro = vec(r.gyro);
  return s;
}

void toIpc(const Pose& pose, PoseSample& out) noexcept {
  out.t = pose.t;
  out.p = arr(pose.p);
  out.q = arr(pose.q);
}

Pose fromIpc(const PoseSample& m) noexcept {
  Pose pose;
  pose.t = m.t;
  pose.p = vec(m.p);
  pose.q = quat(m.q);
  return pose;
}

void toIpc(const RotorSpeedSample& s, RotorSpeeds& out) noexcept {
  out.t = s.t;
  out.speeds = arr(s.speeds);
}

RotorSpeedSample fromIpc(const RotorSpeeds& m) noexcept {
  RotorSpeedSample s;
  s.t = m.t;
  s.speeds = vec(m.speeds);
  return s;
}

void toIpc(const Command& c, CommandMsg& out) noexcept {
  out.t = c.t;
  out.mode = static_cast<std::uint32_t>(c.mode);
  out.thrusts = arr(c.thrusts);
  out.collective_thrust = c.collective_thrust;
  out.body_rates = arr(c.body_rates);
}

Command fromIpc(const CommandMsg& m) noexcept {
  Command c;
  c.t = m.t;
  switch (m.mode) {
    case static_cast<std::uint32_t>(CommandMode::kRotorThrusts): c.mode = CommandMode::kRotorThrusts; break;
    case static_cast<std::uint32_t>(CommandMode::kCollectiveThrustBodyRates):
      c.mode = CommandMode::kCollectiveThrustBodyRates;
      break;
    default: c.mode = CommandMode::kNone; break;
  }
  c.thrusts = vec(m.thrusts);
  c.collective_thrust = m.collective_thrust;
  c.body_rates = vec(m.body_rates);
  return c;
}

}  // namespace agi::ipc
