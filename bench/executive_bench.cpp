// Cost of one executive tick while tracking a fast reference, against the simulator steps it contains.
//   BM_ExecutiveTick: sensors -> pilot (estimator, sampler, geometric controller, bridge) -> 2 simulator steps
//                     (500 Hz tick, 1 kHz simulator), closed loop on a 10 m/s polynomial.
//   BM_SimulatorStepsPerTick: the same two simulator steps alone (the baseline); the difference is the forward
//                     pass.
//   BM_ExecutiveTickTraced: BM_ExecutiveTick with every tracepoint of the tick recording (rt_tools/trace) and a
//                     drain thread emptying the ring as a flight's trace writer does; against BM_ExecutiveTick in the
//                     same run this is the tracer's overhead (issue 7: at most 3 % of the forward pass).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "executive/executive.hpp"
#include "executive/mission_reference.hpp"
#include "modules/core/params.hpp"
#include "rt_tools/trace/tracer.hpp"

namespace {

std::string root() {
  const char* dir = std::getenv("AGI_SOURCE_DIR");
  return dir != nullptr ? dir : ".";
}

struct Flying {
  std::unique_ptr<agi::Executive> executive;
  std::shared_ptr<const agi::Reference> reference;
};

/// `pipeline`: a file under configs/common; `sensors`: simulated IMU and motion capture (EKF pipelines need them).
Flying startFlying(const std::string& pipeline_file = "geometric_pipeline.yaml", bool sensors = false) {
  using namespace agi;
  const QuadrotorModel model = QuadrotorModel::fromFile(root() + "/hardware/quads/kingfisher.yaml");
  auto sim = std::make_unique<Simulator>(
      Simulator::fromParams(ParamNode::fromFile(root() + "/configs/common/simulator.yaml"), model));
  sim->reset(QuadState::hoverAt(Vector3(-5.0, 4.5, 0.0)));
  const double dt = sim->params().dt;
  auto pipeline = Pipeline::fromParams(ParamNode::fromFile(root() + "/configs/common/" + pipeline_file), model,
                                       sim.get(), 1.0 / ExecutiveParams{}.rate_hz);
  Flying f;
  f.executive = std::make_unique<Executive>(ExecutiveParams{}, std::move(sim),
                                            std::make_unique<Pilot>(PilotParams{}, model, std::move(pipeline)));
  if (sensors) {
    f.executive->setSensors(std::make_unique<SensorSuite>(
        SensorSuite::fromParams(ParamNode::fromFile(root() + "/configs/common/sensors.yaml"), dt)));
  }
  f.reference = makeMissionReference(
      ParamNode::fromString("type: polynomial\nwaypoints: [[-5, 4.5, 1.0], [-1.1, -1.6, 3.6], [9.2, 6.6, 1.0], "
                            "[9.2, -4.0, 1.2], [-5, 4.5, 1.0]]\nv_max: 10\n",
                            "bench"),
      model, nullptr);
  Executive& ex = *f.executive;
  while (!ex.submit(Task::arm()).accepted) ex.tick();  // an EKF needs a few samples before it estimates
  ex.submit(Task::takeoff());
  while (ex.pilot().state() != PilotState::kHover) ex.tick();
  ex.submit(Task::fly(f.reference));
  return f;
}

void tickLoop(benchmark::State& state, const std::string& pipeline, bool sensors) {
  Flying f = startFlying(pipeline, sensors);
  for (auto _ : state) {
    if (f.executive->pilot().state() != agi::PilotState::kTracking) {
      state.PauseTiming();
      f = startFlying(pipeline, sensors);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(f.executive->tick());
  }
  state.counters["ticks_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                     benchmark::Counter::kIsRate);
}

void BM_ExecutiveTick(benchmark::State& state) { tickLoop(state, "geometric_pipeline.yaml", false); }
BENCHMARK(BM_ExecutiveTick);

/// tickLoop with the calling thread traced and a drain thread (every 2 ms, as the trace writer).
void tracedTickLoop(benchmark::State& state, const std::string& pipeline, bool sensors) {
  auto& tracer = agi::trace::Tracer::instance();
  tracer.attachThisThread("bench", std::size_t{1} << 16);
  tracer.setEnabled(true);
  std::atomic<bool> stop{false};
  std::uint64_t drained = 0;
  std::thread drain([&] {
    while (!stop.load(std::memory_order_relaxed)) {
      drained += tracer.drain([](const agi::trace::ThreadRing&, const agi::trace::Record*, std::size_t) {});
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  tickLoop(state, pipeline, sensors);
  stop = true;
  drain.join();
  tracer.setEnabled(false);
  std::uint64_t dropped = 0;
  tracer.forEachRing([&](const agi::trace::ThreadRing& r) { dropped += r.dropped(); });
  // Take-off ticks of a restart are in the count too: an approximate figure.
  state.counters["records_per_tick"] =
      static_cast<double>(drained) / static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
  state.counters["dropped"] = static_cast<double>(dropped);
  agi::trace::Tracer::detachThisThread();
}

void BM_ExecutiveTickTraced(benchmark::State& state) { tracedTickLoop(state, "geometric_pipeline.yaml", false); }
BENCHMARK(BM_ExecutiveTickTraced);

// The paper's cascade on the EKF with simulated sensors (race_ekf_bem.yaml's pipeline, quadratic rotors): a
// forward pass that does real work, untraced and traced.
void BM_ExecutiveTickEkfNmpcIndi(benchmark::State& state) { tickLoop(state, "ekf_nmpc_indi_pipeline.yaml", true); }
BENCHMARK(BM_ExecutiveTickEkfNmpcIndi);
void BM_ExecutiveTickEkfNmpcIndiTraced(benchmark::State& state) {
  tracedTickLoop(state, "ekf_nmpc_indi_pipeline.yaml", true);
}
BENCHMARK(BM_ExecutiveTickEkfNmpcIndiTraced);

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
