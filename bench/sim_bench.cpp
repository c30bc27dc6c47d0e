// Simulator step cost, per integrator, against the bare rigid body it is built on.
//   BM_SimulatorStep/<integrator>: one full 1 kHz update (low-level controller for rotor-thrust commands, motors,
//     quadratic rotors, body drag, rigid body, quaternion normalised), hovering with a slight tilt so that no
//     term is trivially zero.
//   BM_RigidBodyRk4Baseline: only the RK4 step of RigidBody with a held wrench (what the full step adds to).
// Counter steps_per_s is the rate of simulated steps on one core.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "modules/core/quadrotor.hpp"
#include "modules/sim/simulator.hpp"

namespace {

agi::QuadrotorModel kingfisher() {
  // Run from the repository root, or point AGI_SOURCE_DIR at it.
  const char* root = std::getenv("AGI_SOURCE_DIR");
  static const agi::QuadrotorModel model = agi::QuadrotorModel::fromFile(
      std::string(root != nullptr ? root : ".") + "/hardware/quads/kingfisher.yaml");
  return model;
}

void simulatorStep(benchmark::State& state, agi::IntegratorType integrator) {
  agi::SimulatorParams params;
  params.integrator = integrator;
  params.ground = false;
  agi::Simulator sim(kingfisher(), params);
  agi::QuadState start = agi::QuadState::hoverAt(agi::Vector3(0.0, 0.0, 10.0));
  start.q = agi::quatExp(agi::Vector3(0.02, -0.01, 0.3));
  start.v = agi::Vector3(1.0, 0.5, 0.0);
  sim.reset(start, agi::RotorStart::kHover);
  const double hover = sim.model().hoverThrustPerRotor();
  const agi::Command command = agi::Command::rotorThrusts(0.0, agi::Vector4(hover * 1.01, hover * 0.99, hover, hover));
  sim.setCommand(command);
  long long n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sim.step());
    benchmark::ClobberMemory();
    // Restart every 10 s of simulated time so that the open-loop tumble stays in a flyable envelope; a reset
    // costs about one step, so it shifts the rate by 1e-4.
    if (++n % 10000 == 0) {
      sim.reset(start, agi::RotorStart::kHover);
      sim.setCommand(command);
    }
  }
  benchmark::DoNotOptimize(sim.state().p);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
}

void BM_SimulatorStepEuler(benchmark::State& state) { simulatorStep(state, agi::IntegratorType::kEuler); }
void BM_SimulatorStepSymplecticEuler(benchmark::State& state) {
  simulatorStep(state, agi::IntegratorType::kSymplecticEuler);
}
void BM_SimulatorStepRk4(benchmark::State& state) { simulatorStep(state, agi::IntegratorType::kRk4); }

void BM_RigidBodyRk4Baseline(benchmark::State& state) {
  const agi::QuadrotorModel model = kingfisher();
  agi::RigidBody body(model);
  body.setWrench(agi::Vector3(0.0, 0.0, model.mass * agi::kGravity * 1.001), agi::Vector3(1e-4, -1e-4, 1e-5));
  agi::RigidBody::Vector x = agi::RigidBody::Vector::Zero();
  x(agi::RigidBody::kQ) = 1.0;
  x(agi::RigidBody::kV) = 1.0;
  const agi::Rk4Integrator<13> rk4;
  for (auto _ : state) {
    rk4.step(body, 0.001, x);
    benchmark::DoNotOptimize(x);
    benchmark::ClobberMemory();
  }
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_SimulatorStepEuler);
BENCHMARK(BM_SimulatorStepSymplecticEuler);
BENCHMARK(BM_SimulatorStepRk4);
BENCHMARK(BM_RigidBodyRk4Baseline);
