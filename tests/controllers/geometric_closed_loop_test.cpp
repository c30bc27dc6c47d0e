// Closed-loop checks of the geometric controller against a minimal plant written here (rigid body, linear body
// drag, first-order motors with the model's time constants), independent of modules/sim.
#include <gtest/gtest.h>

#include <cmath>

#include "modules/controllers/geometric_controller.hpp"

namespace agi {
namespace {

class TinyPlant {
 public:
  explicit TinyPlant(const QuadrotorModel& m) : m_(m), b_(m.allocationMatrix()) {}

  /// Advances by h with rotor commands f_cmd held; motors first-order (exact), body by symplectic Euler.
  void step(const Vector4& f_cmd, double h) {
    const Vector4 target = f_cmd.cwiseMax(m_.thrust_min).cwiseMin(m_.thrust_max);
    for (int i = 0; i < 4; ++i) {
      const double tau = target(i) >= x.f(i) ? m_.motor_time_constant : m_.motor_time_constant_down;
      x.f(i) += (1.0 - std::exp(-h / tau)) * (target(i) - x.f(i));
    }
    const Vector4 wrench = b_ * x.f;
    const Matrix3 rot = x.q.toRotationMatrix();
    const Vector3 drag = -rot * m_.drag.asDiagonal() * rot.transpose() * x.v;
    x.a = (rot.col(2) * wrench(0) + drag) / m_.mass + kGravityVector;
    const Vector3 tau = wrench.tail<3>();
    const Vector3 alpha = m_.inertia.inverse() * (tau - x.w.cross(m_.inertia * x.w));
    x.v += h * x.a;
    x.p += h * x.v;
    x.w += h * alpha;
    x.q = (x.q * quatExp(h * x.w)).normalized();
    x.t += h;
  }

  QuadState x;

 private:
  QuadrotorModel m_;
  Matrix4 b_;
};

/// Circle of radius r [m] at speed v [m/s] about (0, 0, 2), heading fixed at 0, with feed-forward from flatness:
/// p = c + r (cos wt, sin wt, 0), a = -w^2 (p - c); z_b along m a - m g + drag (fixed point, drag depends on R);
/// body rates and torque by central differences of the attitude.
class CircleReference {
 public:
  CircleReference(const QuadrotorModel& m, double radius, double speed)
      : m_(m), r_(radius), omega_(speed / radius) {}

  Setpoint sample(double t) const {
    Setpoint sp;
    sp.state = kinematics(t);
    const double h = 1e-4;
    const Vector3 w0 = rates(t), wp = rates(t + h), wm = rates(t - h);
    sp.state.w = w0;
    const Vector3 alpha = (wp - wm) / (2.0 * h);
    sp.state.tau = m_.inertia * alpha + w0.cross(m_.inertia * w0);
    return sp;
  }

 private:
  QuadState kinematics(double t) const {
    QuadState s;
    s.t = t;
    const double c = std::cos(omega_ * t), sn = std::sin(omega_ * t);
    s.p = Vector3(r_ * c, r_ * sn, 2.0);
    s.v = Vector3(-r_ * omega_ * sn, r_ * omega_ * c, 0.0);
    s.a = Vector3(-r_ * omega_ * omega_ * c, -r_ * omega_ * omega_ * sn, 0.0);
    Matrix3 rot = Matrix3::Identity();
    for (int it = 0; it < 5; ++it) {  // thrust direction depends on drag, which depends on the attitude
      const Vector3 f = m_.mass * (s.a - kGravityVector) + rot * m_.drag.asDiagonal() * rot.transpose() * s.v;
      const Vector3 z = f.normalized();
      const Vector3 y = z.cross(Vector3::UnitX()).normalized();
      rot.col(0) = y.cross(z);
      rot.col(1) = y;
      rot.col(2) = z;
    }
    s.q = Quaternion(rot);
    return s;
  }
  Vector3 rates(double t) const {
    const double h = 1e-4;
    return quatLog(kinematics(t - h).q.conjugate() * kinematics(t + h).q) / (2.0 * h);
  }

  QuadrotorModel m_;
  double r_;
  double omega_;
};

class GeometricClosedLoopTest : public ::testing::Test {
 protected:
  QuadrotorModel model_ = QuadrotorModel::fromFile("hardware/quads/kingfisher.yaml");
  static constexpr double kSimStep = 0.0005;    // plant [s]
  static constexpr double kControlStep = 0.001;  // controller at 1 kHz, command held in between

  /// Flies `duration` seconds; returns the position RMSE over [skip, duration].
  template <class RefFn>
  double fly(GeometricController& c, TinyPlant& plant, RefFn ref, double duration, double skip, double* max_err) {
    const HorizonSpec spec = c.horizon();
    SetpointHorizon h;
    Command cmd;
    double sum = 0.0, max = 0.0;
    int n = 0;
    const int ticks = static_cast<int>(std::lround(duration / kControlStep));
    const int sub = static_cast<int>(std::lround(kControlStep / kSimStep));
    for (int k = 0; k < ticks; ++k) {
      const double t = k * kControlStep;
      h.reset(spec.points, spec.dt);
      for (std::size_t i = 0; i < spec.points; ++i) h[i] = ref(t + static_cast<double>(i) * spec.dt);
      plant.x.t = t;
      EXPECT_TRUE(usable(c.compute(plant.x, h, &cmd)));
      if (t >= skip) {
        const double e = (plant.x.p - h[0].state.p).norm();
        sum += e * e;
        max = std::max(max, e);
        ++n;
      }
      for (int s = 0; s < sub; ++s) plant.step(cmd.thrusts, kSimStep);
    }
    if (max_err != nullptr) *max_err = max;
    return std::sqrt(sum / std::max(n, 1));
  }
};

TEST_F(GeometricClosedLoopTest, RecoversFromAnOffsetAndTiltedStart) {
  GeometricController c({}, model_);
  TinyPlant plant(model_);
  plant.x = QuadState::hoverAt(Vector3(1.0, -1.0, 1.5), 0.5);
  plant.x.q = plant.x.q * Quaternion(Eigen::AngleAxisd(0.4, Vector3::UnitX()));
  plant.x.f = Vector4::Constant(model_.hoverThrustPerRotor());
  const auto hover = [](double t) {
    Setpoint sp;
    sp.state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0), 0.0, t);
    return sp;
  };
  double max_err = 0.0;
  fly(c, plant, hover, 12.0, 6.0, &max_err);  // yaw is the slow axis: K_att/K_rate = 3/8 1/s
  EXPECT_LT(max_err, 0.01);
  EXPECT_LT(plant.x.v.norm(), 0.01);
  EXPECT_LT(std::abs(yawOf(plant.x.q)), 0.01);
}

TEST_F(GeometricClosedLoopTest, TracksA4mCircleAt5mpsWithinFiveCentimetres) {
  const CircleReference circle(model_, 4.0, 5.0);
  const auto ref = [&](double t) { return circle.sample(t); };
  double rmse[2];
  for (int lag = 0; lag < 2; ++lag) {
    GeometricControllerParams p;
    p.motor_lag_compensation = lag == 1;
    GeometricController c(p, model_);
    TinyPlant plant(model_);
    plant.x = circle.sample(0.0).state;  // start on the reference, hovering rotors
    plant.x.f = Vector4::Constant(model_.hoverThrustPerRotor());
    rmse[lag] = fly(c, plant, ref, 12.0, 2.0, nullptr);
  }
  RecordProperty("rmse_without_lag_compensation", std::to_string(rmse[0]));
  RecordProperty("rmse_with_lag_compensation", std::to_string(rmse[1]));
  std::printf("circle r=4 m, 5 m/s: position RMSE %.4f m (no lead), %.4f m (motor-lag lead)\n", rmse[0], rmse[1]);
  EXPECT_LT(rmse[1], 0.05);
  EXPECT_LE(rmse[1], rmse[0]);
}

TEST_F(GeometricClosedLoopTest, MotorLagLeadCutsTheErrorOfAFastThrustChange) {
  // Vertical bounce z = 2 + A sin(w t), 1 Hz: collective thrust swings between ~1.4 N and ~13 N, so the 33 ms
  // motor lag shows directly in the height error unless the lead anticipates it.
  const double amp = 0.2, w = 2.0 * M_PI;
  const auto bounce = [&](double t) {
    Setpoint sp;
    sp.state = QuadState::hoverAt(Vector3(0.0, 0.0, 2.0 + amp * std::sin(w * t)), 0.0, t);
    sp.state.v.z() = amp * w * std::cos(w * t);
    sp.state.a.z() = -amp * w * w * std::sin(w * t);
    return sp;
  };
  double rmse[2];
  for (int lag = 0; lag < 2; ++lag) {
    GeometricControllerParams p;
    p.motor_lag_compensation = lag == 1;
    GeometricController c(p, model_);
    TinyPlant plant(model_);
    plant.x = bounce(0.0).state;
    plant.x.f = Vector4::Constant(model_.hoverThrustPerRotor());
    rmse[lag] = fly(c, plant, bounce, 6.0, 2.0, nullptr);
  }
  std::printf("vertical bounce 0.2 m at 1 Hz: height RMSE %.4f m (no lead), %.4f m (motor-lag lead)\n", rmse[0],
              rmse[1]);
  EXPECT_LT(rmse[1], 0.25 * rmse[0]);
}

}  // namespace
}  // namespace agi
