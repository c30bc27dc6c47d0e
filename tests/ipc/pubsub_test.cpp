// Publishers and subscribers between two processes: the test process runs RouDi (ScopedRouDi) and a
// single-process runtime; a child forked before RouDi starts registers with it as a normal iceoryx client.
#include <gtest/gtest.h>

#include <unistd.h>

#include <limits>
#include <memory>
#include <vector>

#include "forked_child.hpp"
#include "ipc/publisher.hpp"
#include "ipc/roudi.hpp"
#include "ipc/runtime.hpp"
#include "ipc/subscriber.hpp"
#include "ipc/topics.hpp"
#include "ipc/waiter.hpp"
#include "ipc_test_util.hpp"

namespace agi::ipc {
namespace {

using test::ForkedChild;

constexpr const char* kPing = "ipc-test-ping";
constexpr const char* kPong = "ipc-test-pong";

/// In the child: takes each sample on `in` (zero-copy view) and publishes its bytes on `out` (a fresh loan).
template <class T>
struct Echo {
  explicit Echo(const Topic<T>& t) : in(t.withInstance(kPing), {4, 0}), out(t.withInstance(kPong)) {}
  int step() {
    auto v = in.takeNextView();
    if (!v) return 0;
    auto s = out.loan();
    if (!s) return 0;
    std::memcpy(static_cast<void*>(s.get()), v.get(), sizeof(T));
    s.publish();
    return 1;
  }
  Subscriber<T> in;
  Publisher<T> out;
};

int echoEverything() {
  if (!Runtime::init(Runtime::uniqueName("ipc-test-echo")).ok()) return 10;
  Echo<StateEstimate> e1(topics::kStateEstimate);
  Echo<ImuBatch> e2(topics::kImu);
  Echo<PoseSample> e3(topics::kPose);
  Echo<RotorSpeeds> e4(topics::kRotorSpeeds);
  Echo<CommandMsg> e5(topics::kCommand);
  Echo<Telemetry> e6(topics::kTelemetry);
  Echo<CameraFrame> e7(topics::kCamera);
  Echo<DetectionList> e8(topics::kDetections);
  // Until the parent says stop (or 60 s).
  for (int idle = 0; idle < 60000;) {
    const int n = e1.step() + e2.step() + e3.step() + e4.step() + e5.step() + e6.step() + e7.step() + e8.step();
    if (n > 0) continue;
    if (ForkedChild::awaitSignal(0.001)) return 0;
    ++idle;
  }
  return 11;
}

/// In the parent: publishes one patterned sample of T to the echo and checks what comes back.
template <class T>
void roundTrip(const Topic<T>& topic, std::uint32_t seed, pid_t echo_pid) {
  SCOPED_TRACE(topic.event);
  Publisher<T> pub(topic.withInstance(kPing));
  Subscriber<T> sub(topic.withInstance(kPong), {4, 0});
  ASSERT_TRUE(test::eventually([&] { return pub.hasSubscribers() && sub.connected(); }));
  auto s = pub.loan();
  ASSERT_TRUE(s);
  test::fillBody(s.get(), seed);
  s->header.source_stamp_ns = 1234567;
  const std::int64_t before = monotonicNowNs();
  ASSERT_TRUE(s.publish());
  typename Subscriber<T>::View back;
  ASSERT_TRUE(test::eventually([&] { return bool(back = sub.takeNextView()); }));
  const std::int64_t after = monotonicNowNs();
  // The payload crossed twice unchanged, every byte of it.
  auto expected = std::make_unique<T>();
  test::fillBody(expected.get(), seed);
  EXPECT_EQ(std::memcmp(test::body(back.get()), test::body(expected.get()), test::bodySize<T>()), 0);
  // The header is the echo's: its first sample, its pid, stamped between our publish and our take.
  EXPECT_EQ(back->header.sequence, 1u);
  EXPECT_EQ(back->header.publisher_pid, static_cast<std::uint32_t>(echo_pid));
  EXPECT_EQ(back->header.type_id, T::kTypeId);
  EXPECT_GE(back->header.stamp_ns, before);
  EXPECT_LE(back->header.stamp_ns, after);
  EXPECT_EQ(back->header.source_stamp_ns, 1234567);  // the producer's measurement time travels with the data
  EXPECT_EQ(sub.stats().received, 1u);
  EXPECT_EQ(sub.stats().lost, 0u);
}

TEST(IpcPubSub, EveryMessageTypeRoundTripsBetweenTwoProcesses) {
  ForkedChild echo(echoEverything);
  ScopedRouDi roudi(test::testRouDi());
  echo.go();
  ASSERT_TRUE(Runtime::init("ipc-test-round-trip").ok());
  EXPECT_TRUE(Runtime::inProcess());
  roundTrip(topics::kStateEstimate, 1, echo.pid());
  roundTrip(topics::kImu, 2, echo.pid());
  roundTrip(topics::kPose, 3, echo.pid());
  roundTrip(topics::kRotorSpeeds, 4, echo.pid());
  roundTrip(topics::kCommand, 5, echo.pid());
  roundTrip(topics::kTelemetry, 6, echo.pid());
  roundTrip(topics::kCamera, 7, echo.pid());
  roundTrip(topics::kDetections, 8, echo.pid());
  echo.signal();
  EXPECT_EQ(echo.wait(30.0), 0) << echo.output();
}

TEST(IpcPubSub, SequenceNumbersAndStampsFollowEveryPublish) {
  constexpr int kSamples = 100;
  const std::uint32_t parent_pid = static_cast<std::uint32_t>(::getpid());
  ForkedChild child([parent_pid] {
    if (!Runtime::init(Runtime::uniqueName("ipc-test-sequence")).ok()) return 10;
    Subscriber<PoseSample> sub(topics::kPose, {256, 0});
    if (!test::eventually([&] { return sub.connected(); })) return 11;
    ForkedChild::notify();
    PoseSample m;
    std::uint64_t expected = 1;
    std::int64_t last_stamp = 0;
    int failures = 0;
    auto check = [&](bool ok, const std::string& what) {
      if (!ok && failures++ < 5) ForkedChild::report("sample " + std::to_string(expected) + ": " + what);
    };
    while (expected <= kSamples) {
      if (!test::eventually([&] { return sub.takeNext(&m); })) return 12;
      const MessageHeader& h = m.header;
      check(h.sequence == expected, "sequence " + std::to_string(h.sequence));
      check(h.publisher_pid == parent_pid, "pid " + std::to_string(h.publisher_pid));
      check(h.type_id == PoseSample::kTypeId, "type id");
      check(h.stamp_ns >= last_stamp, "stamp went back");
      check(h.stamp_ns <= monotonicNowNs(), "stamp in the future");
      // Odd samples carry the producer's measurement time; even ones left it 0: publish() used its own stamp.
      check(h.source_stamp_ns == (expected % 2 ? static_cast<std::int64_t>(expected) * 1000 : h.stamp_ns),
            "source stamp " + std::to_string(h.source_stamp_ns));
      check(m.t == static_cast<double>(expected), "payload");
      check(sub.lastHeader().sequence == expected, "lastHeader");
      last_stamp = h.stamp_ns;
      ++expected;
    }
    const SubscriberStats& st = sub.stats();
    check(st.received == kSamples && st.lost == 0 && st.skipped == 0 && st.rejected == 0, "stats");
    return failures == 0 ? 0 : 1;
  });
  ScopedRouDi roudi(test::testRouDi());
  child.go();
  ASSERT_TRUE(Runtime::init("ipc-test-sequence-pub").ok());
  {
    Publisher<PoseSample> pub(topics::kPose);
    ASSERT_TRUE(child.awaitNotify(10.0));
    ASSERT_TRUE(test::eventually([&] { return pub.hasSubscribers(); }));
    for (int i = 1; i <= kSamples; ++i) {
      PoseSample m;
      m.t = i;
      m.header.source_stamp_ns = (i % 2) ? i * 1000 : 0;
      ASSERT_TRUE(pub.publishCopy(m));
    }
    EXPECT_EQ(pub.published(), static_cast<std::uint64_t>(kSamples));
    EXPECT_EQ(child.wait(30.0), 0) << child.output();
  }
}

TEST(IpcPubSub, ASlowSubscriberNeverBlocksThePublisherAndCountsWhatItLost) {
  constexpr int kBurst = 999;
  ForkedChild child([] {
    if (!Runtime::init(Runtime::uniqueName("ipc-test-slow")).ok()) return 10;
    Subscriber<StateEstimate> sub(topics::kStateEstimate, {4, 0});
    if (!test::eventually([&] { return sub.connected(); })) return 11;
    ForkedChild::notify();
    StateEstimate m;
    if (!test::eventually([&] { return sub.takeNewest(&m); }) || m.header.sequence != 1) return 12;
    ForkedChild::notify();
    // Asleep while the publisher bursts; then one takeNewest.
    if (!ForkedChild::awaitSignal(30.0)) return 13;
    const bool missed = sub.hasMissedData();
    if (!sub.takeNewest(&m)) return 14;
    const SubscriberStats& st = sub.stats();
    ForkedChild::report("newest " + std::to_string(m.header.sequence) + " received " + std::to_string(st.received) +
                        " skipped " + std::to_string(st.skipped) + " lost " + std::to_string(st.lost) + " missed " +
                        std::to_string(missed));
    // The queue (4) kept the last four: 997..1000; 2..996 were dropped by iceoryx, 997..999 skipped by us.
    const bool ok = m.header.sequence == kBurst + 1 && st.skipped == 3 && st.lost == kBurst + 1 - 4 - 1 &&
                    st.received == 5 && missed && !sub.takeNewest(&m);
    return ok ? 0 : 1;
  });
  ScopedRouDi roudi(test::testRouDi());
  child.go();
  ASSERT_TRUE(Runtime::init("ipc-test-slow-pub").ok());
  {
    Publisher<StateEstimate> pub(topics::kStateEstimate);
    ASSERT_TRUE(child.awaitNotify(10.0));
    ASSERT_TRUE(test::eventually([&] { return pub.hasSubscribers(); }));
    StateEstimate m;
    ASSERT_TRUE(pub.publishCopy(m));
    ASSERT_TRUE(child.awaitNotify(10.0));
    // The subscriber takes nothing now: every publish must still go through, each chunk recycled by the queue.
    for (int i = 0; i < kBurst; ++i) ASSERT_TRUE(pub.publishCopy(m)) << i;
    EXPECT_EQ(pub.loanFailures(), 0u);
    child.signal();
    EXPECT_EQ(child.wait(30.0), 0) << child.output();
  }
}

TEST(IpcPubSub, ASubscriberThatHoardsFramesMakesLoansFailWithoutBlocking) {
  // The child keeps every CameraFrame view it takes; the 32-chunk pool runs dry; the publisher's loans then fail
  // (counted) instead of waiting, and succeed again once the views are released.
  ForkedChild child([] {
    if (!Runtime::init(Runtime::uniqueName("ipc-test-hoard")).ok()) return 10;
    Subscriber<CameraFrame> sub(topics::kCamera, {2, 0});
    if (!test::eventually([&] { return sub.connected(); })) return 11;
    std::vector<Subscriber<CameraFrame>::View> held;
    ForkedChild::notify();
    for (;;) {
      if (auto v = sub.takeNextView()) {
        held.push_back(std::move(v));
        ForkedChild::notify();
        continue;
      }
      if (ForkedChild::awaitSignal(0.001)) break;
    }
    ForkedChild::report("held " + std::to_string(held.size()));
    held.clear();
    ForkedChild::notify();
    return ForkedChild::awaitSignal(30.0) ? 0 : 12;
  });
  ScopedRouDi roudi(test::testRouDi());
  child.go();
  ASSERT_TRUE(Runtime::init("ipc-test-hoard-pub").ok());
  {
    Publisher<CameraFrame> pub(topics::kCamera, {0});
    ASSERT_TRUE(child.awaitNotify(10.0));
    ASSERT_TRUE(test::eventually([&] { return pub.hasSubscribers(); }));
    int published = 0;
    for (int i = 0; i < 60; ++i) {
      auto s = pub.loan();
      if (!s) continue;
      s->frame_id = static_cast<std::uint64_t>(i);
      ASSERT_TRUE(s.publish());
      ++published;
      ASSERT_TRUE(child.awaitNotify(10.0));  // taken and kept
    }
    EXPECT_GT(pub.loanFailures(), 0u);
    EXPECT_LE(published, 32);
    child.signal();                         // release everything
    ASSERT_TRUE(child.awaitNotify(10.0));
    EXPECT_TRUE(test::eventually([&] { return bool(pub.loan()); }));
    child.signal();
    EXPECT_EQ(child.wait(30.0), 0) << child.output();
  }
}

TEST(IpcPubSub, AWaiterSleepsUntilASampleComes) {
  ForkedChild child([] {
    if (!Runtime::init(Runtime::uniqueName("ipc-test-waiter")).ok()) return 10;
    Subscriber<DetectionList> sub(topics::kDetections, {4, 0});
    Waiter waiter;
    waiter.attach(sub);
    if (!test::eventually([&] { return sub.connected(); })) return 11;
    if (waiter.wait(0.05)) return 12;  // nothing yet: times out
    ForkedChild::notify();
    if (!waiter.wait(20.0)) return 13;
    DetectionList d;
    if (!sub.takeNewest(&d) || d.count != 1 || d.detections[0].gate_index != 3) return 14;
    return 0;
  });
  ScopedRouDi roudi(test::testRouDi());
  child.go();
  ASSERT_TRUE(Runtime::init("ipc-test-waiter-pub").ok());
  {
    Publisher<DetectionList> pub(topics::kDetections);
    ASSERT_TRUE(test::eventually([&] { return pub.hasSubscribers(); }));
    ASSERT_TRUE(child.awaitNotify(10.0));
    DetectionList d;
    Detection g;
    g.gate_index = 3;
    d.push(g);
    ASSERT_TRUE(pub.publishCopy(d));
    EXPECT_EQ(child.wait(30.0), 0) << child.output();
  }
}

TEST(IpcPubSub, SamplesOfAnotherTypeOnTheSameNameAreRejected) {
  ScopedRouDi roudi(test::testRouDi());
  ASSERT_TRUE(Runtime::init("ipc-test-types").ok());
  const Topic<PoseSample> as_pose{kService, "ipc-test", "shared_name"};
  const Topic<RotorSpeeds> as_speeds{kService, "ipc-test", "shared_name"};
  Publisher<PoseSample> pub(as_pose);
  Subscriber<RotorSpeeds> wrong(as_speeds);
  Subscriber<PoseSample> right(as_pose);
  ASSERT_TRUE(test::eventually([&] { return wrong.connected() && right.connected(); }));
  PoseSample p;
  p.t = 5.0;
  ASSERT_TRUE(pub.publishCopy(p));
  RotorSpeeds r;
  ASSERT_TRUE(test::eventually([&] { return right.takeNewest(&p); }));
  EXPECT_EQ(p.t, 5.0);
  EXPECT_FALSE(wrong.takeNewest(&r));
  EXPECT_EQ(wrong.stats().rejected, 1u);
  EXPECT_EQ(wrong.stats().received, 0u);
}

TEST(IpcPubSub, ALateSubscriberGetsThePublishersHistory) {
  ScopedRouDi roudi(test::testRouDi());
  ASSERT_TRUE(Runtime::init("ipc-test-history").ok());
  Publisher<RotorSpeeds> pub(topics::kRotorSpeeds, {1});
  RotorSpeeds m;
  for (int i = 1; i <= 3; ++i) {
    m.t = i;
    ASSERT_TRUE(pub.publishCopy(m));
  }
  Subscriber<RotorSpeeds> late(topics::kRotorSpeeds, {4, 1});
  EXPECT_EQ(late.ageNs(monotonicNowNs()), std::numeric_limits<std::int64_t>::max());  // nothing taken yet
  ASSERT_TRUE(test::eventually([&] { return late.takeNewest(&m); }));
  const std::int64_t now = monotonicNowNs();
  EXPECT_EQ(late.ageNs(now), now - m.header.stamp_ns);  // the age of the sample taken, from its publish stamp
  EXPECT_GT(late.ageNs(now), 0);
  EXPECT_EQ(m.t, 3.0);
  EXPECT_EQ(m.header.sequence, 3u);
  EXPECT_FALSE(late.takeNewest(&m));  // nothing new since
}

TEST(IpcPubSub, PortsWithoutARuntimeThrowInsteadOfAborting) {
  // iceoryx would abort the process; ours throw at set-up. In a child: this process may hold a runtime.
  ForkedChild child([] {
    try {
      Publisher<PoseSample> pub(topics::kPose);
      return 1;
    } catch (const IpcError& e) {
      ForkedChild::report(e.what());
    }
    try {
      Subscriber<PoseSample> sub(topics::kPose);
      return 2;
    } catch (const IpcError&) {
    }
    return 0;
  });
  child.go();
  EXPECT_EQ(child.wait(30.0), 0) << child.output();
  EXPECT_NE(child.output().find("Runtime::init"), std::string::npos) << child.output();
}

}  // namespace
}  // namespace agi::ipc
