// Cost of one executive tick while tracking a fast reference, against the simulator steps it contains.
//   BM_ExecutiveTick: sensors -> pilot (estimator, sampler, geometric controller, bridge) -> 2 simulator steps
//                     (500 Hz tick, 1 kHz simulator), closed loop on a 10 m/s polynomial.
//   BM_SimulatorStepsPerTick: the same two simulator steps alone (the baseline); the difference is the forward
//                     pass.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "executive/executive.hpp"
#include "executive/mission_reference.hpp"
#include "modules/core/params.hpp"

namespace {

std::string root() {
  const char* dir = std::getenv("AGI_SOURCE_DIR");
  return dir != nullptr ? dir : ".";
}

struct Flying {
  std::unique_ptr<agi::Executive> executive;
  std::shared_ptr<const agi::Reference> reference;
};

Flying startFlying() {
  using namespace agi;
  const QuadrotorModel model = QuadrotorModel::fromFile(root() + "/hardware/quads/kingfisher.yaml");
  auto sim = std::make_unique<Simulator>(
      Simulator::fromParams(ParamNode::fromFile(root() + "/configs/common/simulator.yaml"), model));
  sim->reset(QuadState::hoverAt(Vector3(-5.0, 4.5, 0.0)));
  auto pipeline =
      Pipeline::fromParams(ParamNode::fromFile(root() + "/configs/common/geometric_pipeline.yaml"), model, sim.get());
  Flying f;
  f.executive = std::make_unique<Executive>(ExecutiveParams{}, std::move(sim),
                                            std::make_unique<Pilot>(PilotParams{}, model, std::move(pipeline)));
  f.reference = makeMissionReference(
      ParamNode::fromString("type: polynomial\nwaypoints: [[-5, 4.5, 1.0], [-1.1, -1.6, 3.6], [9.2, 6.6, 1.0], "
                            "[9.2, -4.0, 1.2], [-5, 4.5, 1.0]]\nv_max: 10\n",
                            "bench"),
      model, nullptr);
  Executive& ex = *f.executive;
  ex.tick();
  ex.submit(Task::arm());
  ex.submit(Task::takeoff());
  while (ex.pilot().state() != PilotState::kHover) ex.tick();
  ex.submit(Task::fly(f.reference));
  return f;
}

void BM_ExecutiveTick(benchmark::State& state) {
  Flying f = startFlying();
  for (auto _ : state) {
    if (f.executive->pilot().state() != agi::PilotState::kTracking) {
      state.PauseTiming();
      f = startFlying();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(f.executive->tick());
  }
  state.counters["ticks_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ExecutiveTick);

void BM_SimulatorStepsPerTick(benchmark::State& state) {
  Flying f = startFlying();
  agi::Simulator& sim = *f.executive->simulator();
  for (auto _ : state) {
    benchmark::DoNotOptimize(sim.step());
    benchmark::DoNotOptimize(sim.step());
  }
  state.counters["ticks_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatorStepsPerTick);

}  // namespace
