// `agi estimator` as a flight runs it: the real binary as a child process, RouDi as its own process (`agi roudi`),
// and this test in the executive's place: it flies the estimator tests' circle (tests/estimators/circle_flight.hpp:
// the simulator, the geometric controller on the true state, the simulated IMU and motion capture), publishes each
// tick's IMU batch, poses, rotor speeds and command, and checks the estimates that come back against the truth.
// Also: a restart (kill -9, then the same runtime name), a configuration error, no RouDi.
//
// Every test here needs RouDi or its absence: RESOURCE_LOCK iceoryx (agi_add_iceoryx_test). The RouDi is started
// once per test program (RouDiEnvironment) because a process registers with one RouDi for its life; ctest runs each
// test in its own program anyway.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ipc/convert.hpp"
#include "ipc/daemon.hpp"
#include "ipc/publisher.hpp"
#include "ipc/roudi.hpp"
#include "ipc/runtime.hpp"
#include "ipc/subscriber.hpp"
#include "ipc/topics.hpp"
#include "rt_tools/child_process.hpp"
#include "tests/estimators/circle_flight.hpp"

namespace agi {
namespace {

constexpr double kLockWaitS = 300.0;  // another RouDi of ours (another test, another work tree) may run first
constexpr double kStreamSpeedUp = 2.0;  // simulated seconds per wall-clock second

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class F>
bool eventually(F done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

std::string config() { return test::sourcePath("configs/estimators/ekf_imu.yaml"); }

/// `agi roudi` for the whole program, started by the first test that needs it.
class RouDiEnvironment : public ::testing::Environment {
 public:
  static RouDiEnvironment* instance;
  bool started() const { return started_; }
  void ensureStarted() {
    if (started_) return;
    std::string error;
    ASSERT_TRUE(roudi_.start({AGI_BINARY, "roudi", "--wait", std::to_string(kLockWaitS)}, dir_.file("roudi_out.txt"),
                             dir_.file("roudi_err.txt"), error))
        << error;
    ASSERT_TRUE(eventually([] { return ipc::daemonRunning(); }, kLockWaitS + 10.0)) << slurp(dir_.file("roudi_err.txt"));
    started_ = true;
    const ipc::RuntimeStatus st = ipc::Runtime::init(ipc::Runtime::uniqueName("agi-estimator-test"));
    ASSERT_TRUE(st.ok()) << st.message;
  }
  void TearDown() override {
    if (started_) roudi_.terminate(20.0);
  }

 private:
  rt::TempDir dir_{"agi_estimator_roudi"};
  rt::ChildProcess roudi_;
  bool started_{false};
};
RouDiEnvironment* RouDiEnvironment::instance = static_cast<RouDiEnvironment*>(
    ::testing::AddGlobalTestEnvironment(new RouDiEnvironment));

/// `agi estimator CONFIG --name NAME --quiet` with its output in files.
struct EstimatorChild {
  rt::TempDir dir{"agi_estimator"};
  rt::ChildProcess process;
  std::chrono::steady_clock::time_point started;

  void start(const std::string& name, const std::string& cfg = config(), bool quiet = true) {
    std::vector<std::string> argv{AGI_BINARY, "estimator", cfg, "--name", name};
    if (quiet) argv.push_back("--quiet");
    std::string error;
    started = std::chrono::steady_clock::now();
    ASSERT_TRUE(process.start(argv, dir.file("out.txt"), dir.file("err.txt"), error)) << error;
  }
  std::string err() const { return slurp(dir.file("err.txt")); }
};

/// The executive's side of the topics, and what came back.
class ExecutiveSide {
 public:
  struct Checked {
    int estimates{0};      ///< taken
    int compared{0};       ///< with t >= compare_from
    double max_error{0.0}; ///< position [m]
    double sum_sq{0.0};
    double rmse() const { return compared > 0 ? std::sqrt(sum_sq / compared) : NAN; }
  };

  ExecutiveSide()
      : flight_(60.0),
        suite_(SensorSuiteParams::fromParams(ParamNode::fromFile(test::sourcePath("configs/common/sensors.yaml"))),
               flight_.sim().params().dt) {
    truth_.push_back(flight_.sim().state());
  }

  bool connected() { return imu_.hasSubscribers() && estimates_.connected(); }
  double time() const { return flight_.time(); }

  /// Flies until sim time `until` at kStreamSpeedUp x real time, one tick as the executive does it: what the
  /// sensors delivered (one ImuBatch, each pose, each rotor-speed sample), the tick's command, then the simulator.
  void streamUntil(double until) {
    auto next = std::chrono::steady_clock::now();
    const auto tick_wall = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(test::CircleFlight::kTick / kStreamSpeedUp));
    while (flight_.time() < until - 1e-9) {
      auto batch = imu_.loan();
      EXPECT_TRUE(static_cast<bool>(batch));
      if (!batch) return;
      suite_.drain(SensorSink{[&](const ImuSample& m) { batch->push(ipc::toIpc(m)); },
                              [&](const Pose& m) {
                                ipc::PoseSample s;
                                ipc::toIpc(m, s);
                                EXPECT_TRUE(pose_.publishCopy(s));
                              },
                              [&](const RotorSpeedSample& m) {
                                ipc::RotorSpeeds s;
                                ipc::toIpc(m, s);
                                EXPECT_TRUE(rotor_speeds_.publishCopy(s));
                              },
                              [&](const BatterySample&) {}});
      batch.publish();
      ipc::CommandMsg c;
      ipc::toIpc(flight_.control(), c);
      EXPECT_TRUE(command_.publishCopy(c));
      flight_.advance([&](const Simulator& sim) {
        suite_.step(sim);
        truth_.push_back(sim.state());
      });
      takeEstimates();
      next += tick_wall;
      std::this_thread::sleep_until(next);
    }
  }

  /// Takes every estimate queued, checks the order of sequence numbers and stamps per publisher, and compares
  /// those of `checked_pid` at or after compare_from with the truth at their time.
  void takeEstimates() {
    ipc::StateEstimate m;
    while (estimates_.takeNext(&m)) {
      if (m.header.publisher_pid != last_pid_) {
        last_pid_ = m.header.publisher_pid;
        first_sequence_ = m.header.sequence;
        first_t_ = m.t;
        last_sequence_ = 0;
        last_source_ns_ = 0;
        last_t_ = -1.0;
      }
      EXPECT_GT(m.header.sequence, last_sequence_);
      EXPECT_GT(m.header.source_stamp_ns, last_source_ns_);
      EXPECT_LE(m.header.source_stamp_ns, m.header.stamp_ns);
      EXPECT_GT(m.t, last_t_);
      EXPECT_EQ(m.status, 0u);
      EXPECT_EQ(m.covariance_size, 15u);
      last_sequence_ = m.header.sequence;
      last_source_ns_ = m.header.source_stamp_ns;
      last_t_ = m.t;
      if (m.header.publisher_pid != checked_pid) continue;
      ++checked.estimates;
      if (first_estimate_wall_ == std::chrono::steady_clock::time_point{})
        first_estimate_wall_ = std::chrono::steady_clock::now();
      if (m.t < compare_from) continue;
      const auto step = static_cast<std::size_t>(std::llround(m.t / flight_.sim().params().dt));
      ASSERT_LT(step, truth_.size());
      const double e = (ipc::fromIpc(m).p - truth_[step].p).norm();
      checked.max_error = std::max(checked.max_error, e);
      checked.sum_sq += e * e;
      ++checked.compared;
    }
  }

  /// Check the estimates of this publisher from sim time `from` on (resets the figures).
  void check(std::uint32_t pid, double from) {
    checked_pid = pid;
    compare_from = from;
    checked = {};
    first_estimate_wall_ = {};
  }

  std::uint32_t checked_pid{0};
  double compare_from{0.0};
  Checked checked;
  std::uint64_t firstSequence() const { return first_sequence_; }
  double firstT() const { return first_t_; }
  std::chrono::steady_clock::time_point firstEstimateWall() const { return first_estimate_wall_; }

 private:
  test::CircleFlight flight_;
  SensorSuite suite_;
  std::vector<QuadState> truth_;  // per simulator step, from t = 0
  ipc::Publisher<ipc::ImuBatch> imu_{ipc::topics::kImu};
  ipc::Publisher<ipc::PoseSample> pose_{ipc::topics::kPose};
  ipc::Publisher<ipc::RotorSpeeds> rotor_speeds_{ipc::topics::kRotorSpeeds};
  ipc::Publisher<ipc::CommandMsg> command_{ipc::topics::kCommand};
  ipc::Subscriber<ipc::StateEstimate> estimates_{ipc::topics::kStateEstimate, {64, 0}};
  std::uint32_t last_pid_{0};
  std::uint64_t last_sequence_{0}, first_sequence_{0};
  std::int64_t last_source_ns_{0};
  double last_t_{-1.0}, first_t_{NAN};
  std::chrono::steady_clock::time_point first_estimate_wall_{};
};

double secondsSince(std::chrono::steady_clock::time_point t0, std::chrono::steady_clock::time_point t1) {
  return std::chrono::duration<double>(t1 - t0).count();
}

// Defined first: it must run before RouDiEnvironment starts a RouDi in this program.
TEST(AgiEstimatorNoRouDi, ExitsWithCode2AndNamesAgiRoudi) {
  if (RouDiEnvironment::instance->started()) GTEST_SKIP() << "this program already started a RouDi";
  ipc::DaemonLock lock(kLockWaitS);  // no RouDi of ours starts while we look
  if (ipc::daemonRunning()) GTEST_SKIP() << "a RouDi not started by agi runs: " << ipc::daemonStatus().detail;
  EstimatorChild child;
  child.start("agi-estimator-no-roudi");
  ASSERT_TRUE(child.process.waitFor(20.0));  // iceoryx alone: 60 s, then SIGABRT
  const double elapsed = secondsSince(child.started, std::chrono::steady_clock::now());
  std::printf("agi estimator without a RouDi: %s after %.3f s: %s", child.process.exitDescription().c_str(), elapsed,
              child.err().c_str());
  EXPECT_EQ(child.process.exitCode(), 2);
  EXPECT_NE(child.err().find("agi roudi"), std::string::npos) << child.err();
  EXPECT_NE(child.err().find("agi-estimator-no-roudi"), std::string::npos) << child.err();
}

TEST(AgiEstimatorConfig, ErrorsNameFileAndKey) {
  rt::TempDir dir("agi_estimator_config");
  const std::string quad = test::sourcePath("hardware/quads/kingfisher.yaml");
  struct Case {
    const char* body;
    const char* key;
  };
  const Case cases[] = {
      {"estimator: {type: ekf_imu}\npublsh: on_imu\n", "publsh"},
      {"estimator: {type: ekf_imu, position_std: -1}\n", "estimator.position_std"},
      {"estimator: {type: mock_vio}\n", "estimator.type"},
      {"estimator: {type: ekf_imu}\npublish: fast\n", "publish"},
      {"estimator: {type: ekf_imu}\nqueues: {imu: 1000}\n", "queues.imu"},
  };
  for (const Case& c : cases) {
    const std::string file = dir.file("bad.yaml");
    std::ofstream(file) << "quadrotor: " << quad << "\n" << c.body;
    EstimatorChild child;
    child.start("agi-estimator-bad-config", file);
    ASSERT_TRUE(child.process.waitFor(20.0));
    EXPECT_EQ(child.process.exitCode(), 2) << c.body;
    const std::string err = child.err();
    EXPECT_NE(err.find("bad.yaml"), std::string::npos) << err;
    std::string quoted = "'";
    quoted += c.key;
    quoted += "'";
    EXPECT_NE(err.find(quoted), std::string::npos) << c.key << ": " << err;
  }
}

class AgiEstimator : public ::testing::Test {
 protected:
  void SetUp() override { RouDiEnvironment::instance->ensureStarted(); }

  /// Starts the estimator and waits until it is connected both ways.
  void startEstimator(EstimatorChild& child, ExecutiveSide& exec, const std::string& name, bool quiet = true) {
    child.start(name, config(), quiet);
    ASSERT_TRUE(eventually([&] { return exec.connected() || !child.process.running(); }, 10.0)) << child.err();
    ASSERT_TRUE(child.process.running()) << child.process.exitDescription() << ": " << child.err();
  }
};

TEST_F(AgiEstimator, EstimatesOfACircleTrackTheTruth) {
  ExecutiveSide exec;
  EstimatorChild child;
  startEstimator(child, exec, ipc::Runtime::uniqueName("agi-estimator-circle"), /*quiet=*/false);
  exec.check(static_cast<std::uint32_t>(child.process.pid()), 1.0);
  exec.streamUntil(4.0);  // 2 s of ramp, 2 s at 5 m/s
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  exec.takeEstimates();
  const auto c = exec.checked;
  std::printf("circle: %d estimates, %d compared from t = 1 s: position RMSE %.4f m, max %.4f m; first at t = %.3f s\n",
              c.estimates, c.compared, c.rmse(), c.max_error, exec.firstT());
  // 1 estimate per 500 Hz tick after the first pose; a few coalesced when the machine is busy.
  EXPECT_GT(c.estimates, 1000);
  EXPECT_GT(c.compared, 900);
  EXPECT_LT(c.max_error, 0.01);  // motion capture: 1 mm noise
  EXPECT_LT(c.rmse(), 0.003);
  EXPECT_EQ(exec.firstSequence(), 1u);
  ::kill(child.process.pid(), SIGTERM);
  ASSERT_TRUE(child.process.waitFor(10.0));
  EXPECT_EQ(child.process.exitCode(), 0) << child.err();
  const std::string err = child.err();
  std::printf("%s", err.c_str());
  EXPECT_NE(err.find("agi estimator: stopped by SIGTERM"), std::string::npos) << err;
  EXPECT_NE(err.find(" 0 publish failures"), std::string::npos) << err;
  EXPECT_NE(err.find("imu batches ("), std::string::npos) << err;
  EXPECT_NE(err.find("ekf_imu on instance agi0"), std::string::npos) << err;  // the start line (not --quiet)
}

TEST_F(AgiEstimator, AtAFixedRateFewerEstimatesStillTrackTheTruth) {
  rt::TempDir dir("agi_estimator_rate");
  const std::string file = dir.file("ekf_imu_50hz.yaml");
  std::ofstream(file) << "quadrotor: " << test::sourcePath("hardware/quads/kingfisher.yaml")
                      << "\nestimator: {type: ekf_imu}\npublish: 50\n";
  ExecutiveSide exec;
  EstimatorChild child;
  child.start(ipc::Runtime::uniqueName("agi-estimator-rate"), file);
  ASSERT_TRUE(eventually([&] { return exec.connected() || !child.process.running(); }, 10.0)) << child.err();
  exec.check(static_cast<std::uint32_t>(child.process.pid()), 0.5);
  exec.streamUntil(2.0);  // 1 s of wall time: about 50 estimates for 1000 batches
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  exec.takeEstimates();
  const auto c = exec.checked;
  std::printf("50 Hz: %d estimates for 1000 imu batches, %d compared: RMSE %.4f m, max %.4f m\n", c.estimates,
              c.compared, c.rmse(), c.max_error);
  EXPECT_GT(c.compared, 10);
  EXPECT_LT(c.estimates, 500);
  EXPECT_LT(c.max_error, 0.01);
  ::kill(child.process.pid(), SIGTERM);
  ASSERT_TRUE(child.process.waitFor(10.0));
  EXPECT_EQ(child.process.exitCode(), 0) << child.err();
}

TEST_F(AgiEstimator, AfterKillNineTheSameNameRestartsAndReconverges) {
  ExecutiveSide exec;
  const std::string name = ipc::Runtime::uniqueName("agi-estimator-restart");
  EstimatorChild first;
  startEstimator(first, exec, name);
  exec.check(static_cast<std::uint32_t>(first.process.pid()), 1.0);
  exec.streamUntil(2.0);
  EXPECT_GT(exec.checked.compared, 200);
  EXPECT_LT(exec.checked.max_error, 0.01);
  ::kill(first.process.pid(), SIGKILL);
  ASSERT_TRUE(first.process.waitFor(10.0));

  // The flight goes on (the executive's backup flies); the new process reuses the name.
  EstimatorChild second;
  second.start(name);
  const double restart_t = exec.time();
  exec.check(static_cast<std::uint32_t>(second.process.pid()), restart_t + 0.5);
  while (exec.checked.estimates == 0 && exec.time() < restart_t + 10.0 && second.process.running())
    exec.streamUntil(exec.time() + 0.02);
  ASSERT_GT(exec.checked.estimates, 0) << second.err();
  const double to_first = secondsSince(second.started, exec.firstEstimateWall());
  const double first_t = exec.firstT();
  // It starts on the first pose at rest (v = 0) while the vehicle flies at 5 m/s: the first 0.5 s converge.
  exec.check(static_cast<std::uint32_t>(second.process.pid()), first_t);
  exec.streamUntil(first_t + 0.5);
  const auto early = exec.checked;
  exec.check(static_cast<std::uint32_t>(second.process.pid()), first_t + 0.5);
  exec.streamUntil(first_t + 2.0);
  const auto c = exec.checked;
  std::printf("restart: first estimate %.3f s after the start (sim t %.3f s, %.3f s after the kill); first 0.5 s: "
              "max %.4f m; then %d compared: RMSE %.4f m, max %.4f m\n",
              to_first, first_t, first_t - restart_t, early.max_error, c.compared, c.rmse(), c.max_error);
  EXPECT_EQ(exec.firstSequence(), 1u);  // a new publisher: its own sequence from 1
  EXPECT_GT(c.compared, 400);
  EXPECT_LT(early.max_error, 0.05);
  EXPECT_LT(c.max_error, 0.01);
  ::kill(second.process.pid(), SIGINT);
  ASSERT_TRUE(second.process.waitFor(10.0));
  EXPECT_EQ(second.process.exitCode(), 0) << second.err();
  EXPECT_NE(second.err().find("stopped by SIGINT"), std::string::npos) << second.err();
}

}  // namespace
}  // namespace agi
