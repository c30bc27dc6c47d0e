// Cost of one controller step (the paper's DFBC: 0.02 ms on a Jetson TX2, Sun et al. T-RO 2022, Sec. VI).
#include <benchmark/benchmark.h>

#include "modules/controllers/geometric_controller.hpp"

namespace {

// The reference airframe of hardware/quads/kingfisher.yaml, built in code so that the bench runs from any folder.
agi::QuadrotorModel kingfisher() {
  agi::QuadrotorModel m;
  m.name = "kingfisher";
  m.mass = 0.75;
  m.inertia = agi::Vector3(0.0025, 0.0021, 0.0043).asDiagonal();
  m.rotor_positions = {agi::Vector3(0.075, -0.10, 0.0), agi::Vector3(-0.075, 0.10, 0.0),
                       agi::Vector3(-0.075, -0.10, 0.0), agi::Vector3(0.075, 0.10, 0.0)};
  m.rotor_spin = {1, 1, -1, -1};
  m.thrust_map = agi::Vector3(1.51e-6, 0.0, 0.0);
  m.torque_coefficient = 0.0157;
  m.rotor_speed_min = 150.0;
  m.rotor_speed_max = 2500.0;
  m.thrust_min = 0.05;
  m.thrust_max = 8.5;
  m.motor_time_constant = 0.033;
  m.motor_time_constant_down = 0.033;
  m.body_rate_max = agi::Vector3(15.0, 15.0, 5.0);
  m.drag = agi::Vector3(0.26, 0.28, 0.42);
  return m;
}

// A tilted, rotating state some distance off a moving setpoint, so that every branch of the law does work.
void fill(agi::QuadState* x, agi::SetpointHorizon* h, std::size_t points, double dt) {
  *x = agi::QuadState::hoverAt(agi::Vector3(0.1, -0.2, 2.05), 0.3);
  x->q = x->q * agi::Quaternion(Eigen::AngleAxisd(0.4, agi::Vector3(1.0, 0.5, 0.0).normalized()));
  x->v = agi::Vector3(4.0, 1.0, -0.5);
  x->w = agi::Vector3(2.0, -1.0, 0.3);
  h->reset(points, dt);
  for (std::size_t i = 0; i < points; ++i) {
    const double t = dt * static_cast<double>(i);
    agi::Setpoint& sp = (*h)[i];
    sp.state = agi::QuadState::hoverAt(agi::Vector3(4.0 * t, 0.0, 2.0), 0.2, t);
    sp.state.v = agi::Vector3(4.0, 0.5, 0.0);
    sp.state.a = agi::Vector3(3.0 + 10.0 * t, -2.0, 1.0);
    sp.state.q = agi::Quaternion(Eigen::AngleAxisd(0.3, agi::Vector3::UnitY()));
    sp.state.w = agi::Vector3(0.5, 1.0, 0.1);
    sp.state.tau = agi::Vector3(0.01, -0.02, 0.001 * t);
  }
}

void runController(benchmark::State& bench, agi::GeometricOutput output) {
  agi::GeometricControllerParams p;
  p.output = output;
  agi::GeometricController c(p, kingfisher());
  agi::QuadState x;
  agi::SetpointHorizon h;
  fill(&x, &h, c.horizon().points, c.horizon().dt);
  agi::Command cmd;
  for (auto _ : bench) {
    benchmark::DoNotOptimize(c.compute(x, h, &cmd));
    benchmark::DoNotOptimize(cmd);
    x.p.x() += 1e-9;  // keep the input changing so nothing is hoisted out of the loop
  }
}

void BM_GeometricControllerRotorThrusts(benchmark::State& s) { runController(s, agi::GeometricOutput::kRotorThrusts); }
void BM_GeometricControllerCollectiveThrustBodyRates(benchmark::State& s) {
  runController(s, agi::GeometricOutput::kCollectiveThrustBodyRates);
}

void BM_ThrustAllocationSaturated(benchmark::State& bench) {
  const agi::ThrustAllocator alloc(kingfisher());
  double t = 30.0;
  for (auto _ : bench) {
    benchmark::DoNotOptimize(alloc.allocate(t, agi::Vector3(0.4, -0.3, 0.5)));
    t += 1e-9;
  }
}

BENCHMARK(BM_GeometricControllerRotorThrusts);
BENCHMARK(BM_GeometricControllerCollectiveThrustBodyRates);
BENCHMARK(BM_ThrustAllocationSaturated);

}  // namespace
