// Multi-rate schedule: the sampler and outer controller run every k-th tick, the rest of the pass every tick.
#include <gtest/gtest.h>

#include "test_flight_setup.hpp"

namespace agi {
namespace {

std::unique_ptr<Executive> makeMultiRate(double rate_hz, double outer_rate_hz) {
  ExecutiveParams params;
  params.rate_hz = rate_hz;
  params.outer_rate_hz = outer_rate_hz;
  return test::makeExecutive(params);
}

TEST(MultiRate, OuterControllerRunsEveryFifthTickAndTheCommandIsHeldBetween) {
  auto ex = makeMultiRate(500.0, 100.0);
  ASSERT_EQ(ex->params().outerDivisor(), 5u);
  ex->tick();
  ASSERT_TRUE(ex->submit(Task::arm()).accepted);
  ASSERT_TRUE(ex->submit(Task::takeoff()).accepted);
  int changes_off_outer = 0, outer_ticks = 0;
  Vector4 last = Vector4::Zero();
  while (ex->pilot().state() != PilotState::kHover && ex->time() < 10.0) {
    const bool outer = ex->ticks() % 5 == 0;
    ASSERT_TRUE(ex->tick());
    const Vector4 f = ex->pilot().lastPass().command.thrusts;
    // The first controlled tick computes at once (nothing to hold yet); from the first outer tick on, the
    // command may change only on outer ticks.
    if (ex->pilot().state() == PilotState::kTakeoff) {
      if (outer) ++outer_ticks;
      if (!outer && outer_ticks > 0 && f != last) ++changes_off_outer;
    }
    last = f;
  }
  EXPECT_EQ(ex->pilot().state(), PilotState::kHover) << "take-off completes at a 100 Hz outer rate";
  EXPECT_GT(outer_ticks, 50);
  EXPECT_EQ(changes_off_outer, 0) << "between outer ticks the command is held";
  test::runFor(*ex, 1.0);
  EXPECT_NEAR(ex->simulator()->state().p.z(), 1.0, 0.05);
}

TEST(MultiRate, AnOuterRateThatDoesNotDivideTheTickRateIsRefused) {
  const ParamNode n = ParamNode::fromString("rate_hz: 500\nouter_rate_hz: 300\n", "exec.yaml");
  try {
    ExecutiveParams::fromParams(n);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("exec.yaml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("outer_rate_hz"), std::string::npos) << m;
    EXPECT_NE(m.find("300"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace agi
