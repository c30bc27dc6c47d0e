#include "modules/references/reference_queue.hpp"

#include <gtest/gtest.h>

#include "modules/references/circle_reference.hpp"
#include "modules/references/hover_reference.hpp"
#include "modules/references/polynomial_reference.hpp"
#include "tests/references/test_support.hpp"

namespace agi {
namespace {

TEST(ReferenceQueue, ChainsStartTimesAndHoldsHoverAtTheLastEndPoint) {
  const QuadrotorModel& model = test::kingfisher();
  ReferenceQueue queue;
  Setpoint sp;
  EXPECT_FALSE(queue.sample(0.0, &sp));
  auto hover = std::make_shared<HoverReference>(Vector3(4.0, 0.0, 1.0), 0.0, model, 2.0);
  PolynomialPlan plan;
  plan.waypoints = {Vector3(4.0, 0.0, 1.0), Vector3(6.0, 3.0, 2.0)};
  plan.yaw = 0.8;
  auto poly = std::make_shared<PolynomialReference>(plan, model);
  ASSERT_TRUE(queue.push(hover, 10.0));
  ASSERT_TRUE(queue.push(poly, 11.0));  // starts when the hover ends, not at 11
  EXPECT_EQ(queue.size(), 2u);
  EXPECT_DOUBLE_EQ(queue.startTimeAt(10.5), 10.0);
  EXPECT_DOUBLE_EQ(queue.startTimeAt(12.5), 12.0);
  EXPECT_DOUBLE_EQ(queue.endTime(), 12.0 + poly->duration());
  EXPECT_EQ(queue.at(12.1), poly.get());

  ASSERT_TRUE(queue.sample(12.0 + 0.5 * poly->duration(), &sp));
  Setpoint direct;
  poly->sample(0.5 * poly->duration(), &direct);
  EXPECT_TRUE(sp.state.p.isApprox(direct.state.p));
  EXPECT_DOUBLE_EQ(sp.state.t, 12.0 + 0.5 * poly->duration());  // absolute time

  const double after = queue.endTime() + 3.0;
  EXPECT_TRUE(queue.active(queue.endTime() - 1e-3));
  EXPECT_FALSE(queue.active(after));
  ASSERT_TRUE(queue.sample(after, &sp));
  EXPECT_LT((sp.state.p - Vector3(6.0, 3.0, 2.0)).norm(), 1e-9);
  EXPECT_EQ(sp.state.v, Vector3::Zero());
  EXPECT_EQ(sp.state.a, Vector3::Zero());
  EXPECT_NEAR(yawOf(sp.state.q), 0.8, 1e-9);
  EXPECT_DOUBLE_EQ(sp.state.t, after);

  // Pushing after everything ended starts afresh at now.
  auto circle = std::make_shared<CircleReference>(CirclePlan{}, model);
  ASSERT_TRUE(queue.push(circle, after));
  EXPECT_EQ(queue.size(), 1u);
  EXPECT_DOUBLE_EQ(queue.startTimeAt(after), after);
}

TEST(ReferenceQueue, IsBoundedAndSamplingDoesNotAllocate) {
  ReferenceQueue queue;
  auto hover = std::make_shared<HoverReference>(Vector3::Zero(), 0.0, test::kingfisher(), 1.0);
  for (std::size_t i = 0; i < ReferenceQueue::kCapacity; ++i) EXPECT_TRUE(queue.push(hover, 0.0));
  EXPECT_FALSE(queue.push(hover, 0.0));
  Setpoint sp;
  const std::size_t before = test::allocationCount();
  for (double t = 0.0; t < 20.0; t += 0.01) queue.sample(t, &sp);
  EXPECT_EQ(test::allocationCount(), before);
  queue.replace(hover, 100.0);
  EXPECT_EQ(queue.size(), 1u);
  EXPECT_DOUBLE_EQ(queue.endTime(), 101.0);
}

}  // namespace
}  // namespace agi
