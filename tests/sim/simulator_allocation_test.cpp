// The simulator step must not allocate (DESIGN.md, RT path). This executable replaces the global operator new to
// count allocations while the simulator steps.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "modules/sim/simulator.hpp"
#include "tests/sim/test_model.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};

void* allocate(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace agi {
namespace {

long allocationsDuring(Simulator& sim, int steps) {
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < steps; ++i) sim.step();
  g_counting = false;
  return g_allocations.load();
}

TEST(AllocationCounter, CountsAnAllocation) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new double(1.0);
  g_counting = false;
  delete p;
  EXPECT_EQ(g_allocations.load(), 1);
}

TEST(Simulator, StepsWithoutAllocatingForEveryIntegratorAndCommandMode) {
  for (auto type : {IntegratorType::kEuler, IntegratorType::kSymplecticEuler, IntegratorType::kRk4}) {
    SimulatorParams params;
    params.integrator = type;
    Simulator sim(test::kingfisher(), params);
    const double f = sim.model().hoverThrustPerRotor();
    sim.setCommand(Command::rotorThrusts(0.0, Vector4(1.3 * f, 1.2 * f, 1.3 * f, 1.2 * f)));
    EXPECT_EQ(allocationsDuring(sim, 10000), 0) << toString(type);  // take-off, climb, yaw
    sim.setCommand(Command::collectiveThrustBodyRates(sim.time(), 4.0 * f, Vector3(1.0, -1.0, 0.5)));
    EXPECT_EQ(allocationsDuring(sim, 10000), 0) << toString(type);  // rates, fall, touchdown, rest
    g_counting = true;
    g_allocations = 0;
    sim.advanceTo(sim.time() + 1.0);
    sim.setCommand(Command::off(sim.time()));
    (void)sim.imu();
    (void)sim.state();
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << toString(type);
  }
}

}  // namespace
}  // namespace agi
