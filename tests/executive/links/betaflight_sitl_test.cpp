// The genuine Betaflight SITL as our simulator's low-level controller, closed-loop in wall-clock time.
//
// Each test starts its own SITL (a private folder under /tmp, settings from configs/betaflight/sitl_settings.txt,
// the machine-wide lock /tmp/agi-betaflight.lock; ctest adds RESOURCE_LOCK betaflight) and stops it and removes
// the folder in the fixture's TearDown, also when an assertion failed. The SITL is built into the build tree on
// first use (tools/betaflight/build_sitl.sh); without its source (AGI_BETAFLIGHT_SRC) every test skips.
//
// What they establish: arming through AUX1; the sign of each body-rate channel in our frame (FLU body, z up) and
// that the rate curve is linear at the configured maximum rates (steady state of a stick step); rejection of a
// disturbance torque by Betaflight's own loop; the receiver failsafe when RC stops; a 5 s hover through the
// thrust map; the firmware's loop speed against wall time. Measurements are printed ([measured] lines).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "executive/links/betaflight_sitl.hpp"
#include "executive/links/betaflight_sitl_loop.hpp"
#include "modules/bridges/betaflight_sitl_packets.hpp"
#include "modules/bridges/sbus_bridge.hpp"
#include "modules/bridges/sbus_codec.hpp"
#include "modules/core/quadrotor.hpp"
#include "modules/sim/simulator.hpp"

namespace agi {
namespace {

std::string sourceDir() {
  const char* dir = std::getenv("AGI_SOURCE_DIR");
  return dir != nullptr ? dir : AGI_SOURCE_DIR_DEFAULT;
}

std::string betaflightSource() {
  const char* dir = std::getenv("AGI_BETAFLIGHT_SRC");
  return dir != nullptr && *dir != '\0' ? dir : AGI_BETAFLIGHT_SRC_DEFAULT;
}

bool executable(const std::string& path) { return ::access(path.c_str(), X_OK) == 0; }

constexpr double kHoverHeight = 10.0;
// SCHED_FIFO for the SITL and our loop where allowed (both sleep between packets): arrival jitter makes the
// firmware's clock run fast (shared/reference/betaflight-sitl.md, Timing).
constexpr int kFifoPriority = 20;

/// Every step of a test's flight (preallocated), written as CSV with the SITL's output when the test fails: the
/// evidence of a rare failure (stalls, rates, motor packets) is kept for the one who reads the report.
class FlightRecord {
 public:
  FlightRecord() { rows_.reserve(30000); }
  void add(const BetaflightSitlLoopSample& x) {
    if (rows_.size() == rows_.capacity()) return;
    const Vector3 z_body = x.state.q * Vector3::UnitZ();
    rows_.push_back(Row{x.t, std::acos(std::clamp(z_body.z(), -1.0, 1.0)) * 180.0 / M_PI, x.state.w, x.state.p.z(),
                        x.state.v.z(), x.motors, x.motors_received});
  }
  /// Writes /tmp/agi-betaflight-<what>-<pid>.csv (and the SITL's output beside it) and prints where, with the first step whose tilt exceeds 3 deg.
  void save(const char* what, const BetaflightSitl& sitl) const {
    const std::string path = "/tmp/agi-betaflight-" + std::string(what) + "-" + std::to_string(::getpid()) + ".csv";
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) return;
    std::fprintf(f, "t,tilt_deg,w_x,w_y,w_z,p_z,v_z,u1,u2,u3,u4,motor_packet\n");
    double first = NAN;
    for (const Row& r : rows_) {
      std::fprintf(f, "%.4f,%.3f,%.5f,%.5f,%.5f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%d\n", r.t, r.tilt_deg, r.w.x(), r.w.y(),
                   r.w.z(), r.p_z, r.v_z, r.u.motors[0], r.u.motors[1], r.u.motors[2], r.u.motors[3],
                   r.received ? 1 : 0);
      if (std::isnan(first) && r.tilt_deg > 3.0) first = r.t;
    }
    std::fclose(f);
    std::error_code ec;
    std::filesystem::copy_file(sitl.workDir() + "/sitl.log", path + ".sitl.log",
                               std::filesystem::copy_options::overwrite_existing, ec);
    std::printf("[measured] flight record (every step) in %s, the SITL's output in %s.sitl.log; tilt first above "
                "3 deg at t = %.3f s\n",
                path.c_str(), path.c_str(), first);
  }

 private:
  struct Row {
    double t, tilt_deg;
    Vector3 w;
    double p_z, v_z;
    betaflight::MotorPacket u;
    bool received;
  };
  std::vector<Row> rows_;
};

class BetaflightSitlFlight : public ::testing::Test {
 protected:
  // Built once per test program (the script returns at once when the .elf is current).
  static void SetUpTestSuite() {
    elf_ = std::string(AGI_BETAFLIGHT_BUILD_DIR) + "/obj/main/betaflight_SITL.elf";
    skip_.clear();
    const std::string src = betaflightSource();
    if (!std::filesystem::exists(src + "/Makefile")) {
      if (executable(elf_)) return;  // built earlier; the source may be gone
      skip_ = "no Betaflight source at '" + src + "': set AGI_BETAFLIGHT_SRC (CMake cache or environment)";
      return;
    }
    const std::string cmd = "bash '" + std::string(AGI_BETAFLIGHT_BUILD_SCRIPT) + "' '" + src + "' '" +
                            AGI_BETAFLIGHT_BUILD_DIR + "'";
    if (std::system(cmd.c_str()) != 0 || !executable(elf_)) skip_ = "the Betaflight SITL build failed: " + cmd;
  }

  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
    model_ = QuadrotorModel::fromFile(sourceDir() + "/hardware/quads/kingfisher.yaml");
  }

  void TearDown() override {
    loop_.reset();
    if (sitl_ && HasFailure()) {
      record_.save(::testing::UnitTest::GetInstance()->current_test_info()->name(), *sitl_);
    }
    if (sitl_) {
      const std::string dir = sitl_->workDir();
      sitl_->stop();
      EXPECT_FALSE(dir.empty() || std::filesystem::exists(dir)) << dir << " left behind";
    }
  }

  /// Starts the SITL and the loop around a simulator without ground (the vehicle is held in the air until
  /// release()), with an optional disturbance torque [N m] in the body frame.
  void startFlight(const Vector3& disturbance_torque = Vector3::Zero()) {
    SimulatorParams sp;
    sp.ground = false;
    sp.disturbance.torque = disturbance_torque;
    sim_ = std::make_unique<Simulator>(model_, sp);
    sim_->reset(QuadState::hoverAt(Vector3(0, 0, kHoverHeight)));
    mapping_ = std::make_unique<betaflight::SitlMapping>(model_);
    sitl_ = std::make_unique<BetaflightSitl>();
    BetaflightSitlOptions options;
    options.elf = elf_;
    options.settings_file = sourceDir() + "/configs/betaflight/sitl_settings.txt";
    options.fifo_priority = kFifoPriority;
    std::string error;
    ASSERT_TRUE(sitl_->start(options, error)) << error;
    std::printf("[measured] SITL version: %s\n", sitl_->version().c_str());
    BetaflightSitlLoopParams lp;
    lp.fifo_priority = kFifoPriority;
    loop_ = std::make_unique<BetaflightSitlLoop>(*sitl_, *sim_, *mapping_, lp);
  }

  /// Runs the loop while a hand holds the vehicle level and still at the hover point (or free when released).
  void run(double seconds, const std::function<void(const BetaflightSitlLoopSample&)>& f = {}) {
    const Status s = loop_->run(seconds, [&](const BetaflightSitlLoopSample& x) {
      if (held_) sim_->reset(QuadState::hoverAt(Vector3(0, 0, kHoverHeight), 0.0, x.t));
      record_.add(x);
      if (f) f(x);
    });
    ASSERT_EQ(s, Status::kOk);
  }

  static bool allZero(const betaflight::MotorPacket& m) {
    for (float u : m.motors) {
      if (u != 0.0F) return false;
    }
    return true;
  }
  static bool allSpinning(const betaflight::MotorPacket& m) {
    for (float u : m.motors) {
      if (!(u > 0.0F)) return false;
    }
    return true;
  }

  /// Streams disarmed for a moment, then arms through AUX1 (throttle low) and waits for spinning motors.
  /// Returns the time from the switch to the first spinning motor packet [s] (NaN if it never armed).
  double arm() {
    held_ = true;
    loop_->setCommand(Command::off(0.0));
    loop_->setArmed(false);
    // Long enough for the receiver to be seen (AUX1 high during RXLOSS would need the switch cycled).
    run(1.0);
    const double t_switch = sim_->time();
    loop_->setArmed(true);
    double t_armed = NAN;
    const Status s = loop_->run(2.0, [&](const BetaflightSitlLoopSample& x) {
      sim_->reset(QuadState::hoverAt(Vector3(0, 0, kHoverHeight), 0.0, x.t));
      record_.add(x);
      if (std::isnan(t_armed) && allSpinning(x.motors)) t_armed = x.t;
    });
    EXPECT_EQ(s, Status::kOk);
    return t_armed - t_switch;
  }

  /// Lets go of the vehicle at the hover point, rotors at hover speed, commanding hover thrust and zero rates.
  void release() {
    held_ = false;
    sim_->reset(QuadState::hoverAt(Vector3(0, 0, kHoverHeight), 0.0, sim_->time()), RotorStart::kHover);
    loop_->setCommand(hover());
  }

  Command hover(const Vector3& rates = Vector3::Zero()) const {
    return Command::collectiveThrustBodyRates(sim_->time(), model_.mass * kGravity, rates);
  }

  void expectRealSpeed() {
    const BetaflightSitlLoopStats& s = loop_->stats();
    std::printf("[measured] motor packets %.1f /s (fdm %.1f /s) over %.2f s wall; %lld late wake-ups, worst %.2f ms;"
                " SCHED_FIFO: loop %s, SITL %s\n",
                s.motorRate(), static_cast<double>(s.fdm_sent) / s.wall_s, s.wall_s, s.late_ticks,
                1e3 * s.max_lateness_s, s.realtime ? "yes" : "no", sitl_->realtime() ? "yes" : "no");
  }

  static inline std::string elf_;
  static inline std::string skip_;
  QuadrotorModel model_;
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<betaflight::SitlMapping> mapping_;
  std::unique_ptr<BetaflightSitl> sitl_;
  std::unique_ptr<BetaflightSitlLoop> loop_;
  FlightRecord record_;
  bool held_{true};
};

TEST_F(BetaflightSitlFlight, ArmsAndDisarmsThroughAux1) {
  startFlight();
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_NE(sitl_->version().find("Betaflight"), std::string::npos) << sitl_->version();
  held_ = true;
  loop_->setArmed(false);
  bool any_disarmed_output = false;
  run(1.0, [&](const BetaflightSitlLoopSample& x) { any_disarmed_output |= !allZero(x.motors); });
  EXPECT_FALSE(any_disarmed_output) << "motors spun while AUX1 was low";
  const double t_arm = arm();
  std::printf("[measured] AUX1 high -> motors spinning: %.1f ms\n", 1e3 * t_arm);
  ASSERT_TRUE(std::isfinite(t_arm)) << "did not arm within 2 s\n" << sitl_->outputTail();
  EXPECT_LT(t_arm, 0.2);
  // Armed at throttle low: airmode idle on every motor.
  const betaflight::MotorPacket idle = loop_->motors();
  std::printf("[measured] armed idle outputs %.3f %.3f %.3f %.3f\n", idle.motors[0], idle.motors[1], idle.motors[2],
              idle.motors[3]);
  loop_->setArmed(false);
  double t_disarmed = NAN;
  const double t_switch = sim_->time();
  run(1.0, [&](const BetaflightSitlLoopSample& x) {
    if (std::isnan(t_disarmed) && allZero(x.motors)) t_disarmed = x.t;
  });
  std::printf("[measured] AUX1 low -> motors 0: %.1f ms\n", 1e3 * (t_disarmed - t_switch));
  ASSERT_TRUE(std::isfinite(t_disarmed)) << "did not disarm";
  EXPECT_LT(t_disarmed - t_switch, 0.2);
  expectRealSpeed();
}


/// Mean of a body-rate axis over [t0, t1] of a run.
struct RateWindow {
  double t0, t1;
  double sum{0.0};
  int n{0};
  void add(double t, double w) {
    if (t >= t0 && t <= t1) {
      sum += w;
      ++n;
    }
  }
  double mean() const { return n > 0 ? sum / n : NAN; }
};

// A stick step on each axis, both directions, held 0.3 s (yaw 0.8 s): the steady state (mean over its last 0.1 s) has the sign
// of the command in our body frame and its size (linear rate curve at the configured maxima).
TEST_F(BetaflightSitlFlight, RateCommandsTurnOurBodyFrameTheRightWay) {
  startFlight();
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(std::isfinite(arm())) << sitl_->outputTail();
  release();
  run(0.3);
  const std::array<const char*, 3> names{"roll (x)", "pitch (y)", "yaw (z, + counter-clockwise from above)"};
  const std::array<double, 3> amplitude{3.0, 3.0, 2.0};  // [rad/s]
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      Vector3 rate = Vector3::Zero();
      rate(axis) = sign * amplitude[static_cast<std::size_t>(axis)];
      loop_->setCommand(hover(rate));
      // Yaw has little authority (kappa f against J_z): its step settles later.
      const double hold = axis == 2 ? 0.8 : 0.3;
      const double t_start = sim_->time();
      RateWindow window{t_start + hold - 0.1, t_start + hold};
      run(hold, [&](const BetaflightSitlLoopSample& x) { window.add(x.t, x.state.w(axis)); });
      std::printf("[measured] %s command %+.1f rad/s -> steady %+.3f rad/s (%.1f %%)\n",
                  names[static_cast<std::size_t>(axis)], rate(axis), window.mean(),
                  100.0 * window.mean() / rate(axis));
      EXPECT_GT(window.mean() * rate(axis), 0.0) << names[static_cast<std::size_t>(axis)] << " turns the wrong way";
      EXPECT_NEAR(window.mean(), rate(axis), 0.1 * std::abs(rate(axis))) << names[static_cast<std::size_t>(axis)];
    }
    // The two steps cancel; settle between axes.
    loop_->setCommand(hover());
    run(0.3);
  }
  expectRealSpeed();
}

// A constant torque on our simulated body (not known to the firmware): Betaflight's rate loop holds the rates at
// zero, where the open loop would spin up at tau / J.
TEST_F(BetaflightSitlFlight, RejectsADisturbanceTorque) {
  const Vector3 torque(0.05, -0.03, 0.01);  // [N m], body frame
  startFlight(torque);
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(std::isfinite(arm())) << sitl_->outputTail();
  release();
  double peak = 0.0;
  Vector3 sum = Vector3::Zero();
  int n = 0;
  const double t0 = sim_->time();
  run(2.0, [&](const BetaflightSitlLoopSample& x) {
    peak = std::max(peak, x.state.w.norm());
    if (x.t > t0 + 1.0) {
      sum += x.state.w;
      ++n;
    }
  });
  const Vector3 mean = sum / n;
  const Vector3 open_loop = model_.inertia.inverse() * torque;  // [rad/s^2]
  std::printf("[measured] torque (%.2f, %.2f, %.2f) N m: peak |w| %.3f rad/s, mean w over the last 1 s "
              "(%.4f, %.4f, %.4f) rad/s (open loop would reach %.1f rad/s in 2 s)\n",
              torque.x(), torque.y(), torque.z(), peak, mean.x(), mean.y(), mean.z(), 2.0 * open_loop.norm());
  EXPECT_LT(peak, 0.5);
  EXPECT_LT(mean.norm(), 0.02);
  expectRealSpeed();
}

// The RC stream stops in hover: the receiver failsafe (failsafe_delay 0.5 s after its own signal-loss detection,
// procedure DROP) stops every motor.
TEST_F(BetaflightSitlFlight, ReceiverFailsafeStopsTheMotorsWhenRcStops) {
  startFlight();
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(std::isfinite(arm())) << sitl_->outputTail();
  release();
  run(0.5);
  ASSERT_TRUE(allSpinning(loop_->motors()));
  loop_->setRcStreaming(false);
  const double t_stop = sim_->time();
  double t_off = NAN;
  run(2.5, [&](const BetaflightSitlLoopSample& x) {
    if (std::isnan(t_off) && allZero(x.motors)) t_off = x.t;
  });
  std::printf("[measured] RC stream stopped -> all motors 0 after %.0f ms\n", 1e3 * (t_off - t_stop));
  ASSERT_TRUE(std::isfinite(t_off)) << "motors still running 2.5 s after the RC stream stopped";
  EXPECT_GT(t_off - t_stop, 0.2);  // not before the failsafe delay
  EXPECT_LT(t_off - t_stop, 1.5);  // measured 1.01 s with the firmware's clock at wall time
  // Resuming RC does not re-arm it by itself while AUX1 stays high (Betaflight wants the switch cycled).
  loop_->setRcStreaming(true);
  bool spun = false;
  run(0.5, [&](const BetaflightSitlLoopSample& x) { spun |= !allZero(x.motors); });
  EXPECT_FALSE(spun);
}

// Hover thrust through the thrust map with zero rates for 5 s: attitude and vertical speed stay bounded (no
// attitude loop: Betaflight holds rates, so the attitude drifts only with the gyro bias and transients; no height
// loop: the vertical speed shows the thrust map's error).
TEST_F(BetaflightSitlFlight, HoldsAHoverFor5Seconds) {
  startFlight();
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(std::isfinite(arm())) << sitl_->outputTail();
  release();
  double max_tilt = 0.0, max_vz = 0.0;
  double sum_u = 0.0;
  long long n = 0;
  run(5.0, [&](const BetaflightSitlLoopSample& x) {
    const Vector3 z_body = x.state.q * Vector3::UnitZ();
    max_tilt = std::max(max_tilt, std::acos(std::clamp(z_body.z(), -1.0, 1.0)));
    max_vz = std::max(max_vz, std::abs(x.state.v.z()));
    for (float u : x.motors.motors) sum_u += u;
    n += 4;
  });
  const double throttle = (mapping_->throttleUs(model_.mass * kGravity) - 1000.0) / 1000.0;
  std::printf("[measured] 5 s hover: max tilt %.2f deg, max |v_z| %.3f m/s, final |v| %.3f m/s, height change "
              "%+.3f m; throttle %.4f -> mean motor output %.4f\n",
              max_tilt * 180.0 / M_PI, max_vz, sim_->state().v.norm(), sim_->state().p.z() - kHoverHeight, throttle,
              sum_u / static_cast<double>(n));
  EXPECT_LT(max_tilt * 180.0 / M_PI, 3.0) << sitl_->outputTail();  // measured 1.3 deg
  EXPECT_LT(max_vz, 0.3);                    // measured 0.15 m/s
  expectRealSpeed();
}

/// How a stall is injected: our loop's thread sleeps; the SITL process is stopped (SIGSTOP/SIGCONT) while ours
/// runs on; or both at once (a machine stall).
enum class Stall { kOurs, kFirmware, kBoth };

/// Stops the SITL for ms while the caller goes on (a stall of the firmware alone).
void stopFor(pid_t pid, int ms) {
  std::thread([pid, ms] {
    ::kill(pid, SIGSTOP);
    ::usleep(static_cast<useconds_t>(1000 * ms));
    ::kill(pid, SIGCONT);
  }).detach();
}

// Stalls of 10, 20 and 30 ms every 0.25 s of a 5 s hover, the first 20 ms after release (while the motors still
// ramp from idle to hover), of each kind in turn: the vehicle stays level and holds its height within the bounds of
// the undisturbed hover (vertical speed a little wider: a 30 ms stall of the firmware at release holds the motors
// at idle). The loop does not replay what it missed and the firmware's clock keeps wall time (constant stamps), so
// a stall is 10-30 ms of an old command, nothing more.
TEST_F(BetaflightSitlFlight, HoldsAHoverThroughInjectedStalls) {
  startFlight();
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(std::isfinite(arm())) << sitl_->outputTail();
  release();
  double max_tilt = 0.0, max_vz = 0.0, max_w = 0.0;
  int stalls = 0;
  const double t0 = sim_->time();
  double next_stall = t0 + 0.02;
  const std::array<int, 3> stall_ms{10, 20, 30};
  const std::array<Stall, 3> kinds{Stall::kOurs, Stall::kFirmware, Stall::kBoth};
  run(5.0, [&](const BetaflightSitlLoopSample& x) {
    const Vector3 z_body = x.state.q * Vector3::UnitZ();
    max_tilt = std::max(max_tilt, std::acos(std::clamp(z_body.z(), -1.0, 1.0)));
    max_vz = std::max(max_vz, std::abs(x.state.v.z()));
    max_w = std::max(max_w, x.state.w.norm());
    if (x.t < next_stall) return;
    const int ms = stall_ms[static_cast<std::size_t>(stalls) % stall_ms.size()];
    switch (kinds[static_cast<std::size_t>(stalls / 3) % kinds.size()]) {
      case Stall::kOurs: ::usleep(static_cast<useconds_t>(1000 * ms)); break;
      case Stall::kFirmware: stopFor(sitl_->pid(), ms); break;
      case Stall::kBoth:
        ::kill(sitl_->pid(), SIGSTOP);
        ::usleep(static_cast<useconds_t>(1000 * ms));
        ::kill(sitl_->pid(), SIGCONT);
        break;
    }
    ++stalls;
    next_stall += 0.25;
  });
  std::printf("[measured] 5 s hover with %d stalls of 10-30 ms (ours, the firmware's, both): max tilt %.2f deg, "
              "max |w| %.3f rad/s, max |v_z| %.3f m/s, height change %+.3f m\n",
              stalls, max_tilt * 180.0 / M_PI, max_w, max_vz, sim_->state().p.z() - kHoverHeight);
  expectRealSpeed();
  EXPECT_GE(stalls, 19);
  EXPECT_LT(max_tilt * 180.0 / M_PI, 3.0) << sitl_->outputTail();
  EXPECT_LT(max_w, 0.3);
  EXPECT_LT(max_vz, 0.5);
}

// The firmware's own attitude estimate (its filter on our gyro and accelerometer; the rate loop uses neither
// attitude nor accelerometer, so the closed-loop tests cannot see an accelerometer sign) against a body held still
// at a known roll, then pitch: fdm packets of a body at rest, gyro 0, specific force R^T (0, 0, g), through the
// mapping. Betaflight's roll is positive right side down, its pitch positive nose down (its status output), which
// in our FLU body are +rotations about x and y.
TEST_F(BetaflightSitlFlight, FirmwareAttitudeMatchesAHeldTilt) {
  startFlight();
  ASSERT_FALSE(HasFatalFailure());
  struct Hold {
    const char* what;
    double roll_deg, pitch_deg;
  };
  const std::array<Hold, 4> holds{{{"level", 0.0, 0.0},
                                   {"roll +20 deg (right side down)", 20.0, 0.0},
                                   {"pitch +20 deg (nose down)", 0.0, 20.0},
                                   {"roll -30 deg, pitch -15 deg", -30.0, -15.0}}};
  constexpr double kDeg = M_PI / 180.0;
  for (const Hold& h : holds) {
    // Yaw 0, then pitch, then roll (the Z-Y-X Euler angles the firmware reports): R = Ry(pitch) Rx(roll).
    const Quaternion q = Quaternion(Eigen::AngleAxisd(h.pitch_deg * kDeg, Vector3::UnitY())) *
                         Quaternion(Eigen::AngleAxisd(h.roll_deg * kDeg, Vector3::UnitX()));
    QuadState state = QuadState::hoverAt(Vector3(0, 0, kHoverHeight));
    state.q = q;
    ImuSample imu;
    imu.t = 0.0;
    imu.acc = q.conjugate() * Vector3(0, 0, kGravity);  // at rest: the specific force is the hand's push
    imu.gyro = Vector3::Zero();
    const std::size_t before = sitl_->firmwareAttitudeSamples().size();
    // 3.5 s at 1 kHz on absolute deadlines, one constant stamp (as the loop sends), RC disarmed at 200 Hz.
    timespec next{};
    ::clock_gettime(CLOCK_MONOTONIC, &next);
    for (int i = 0; i < 3500; ++i) {
      next.tv_nsec += 1000000;
      if (next.tv_nsec >= 1000000000) {
        next.tv_nsec -= 1000000000;
        ++next.tv_sec;
      }
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      ASSERT_NE(sitl_->sendFdm(mapping_->fdm(0.0, imu, state)), Status::kFailed);
      if (i % 5 == 0) {
        betaflight::RcPacket rc;
        ASSERT_EQ(mapping_->rc(0.0, Command::off(0.0), false, &rc), Status::kOk);
        sitl_->sendRc(rc);
      }
      betaflight::MotorPacket m;
      sitl_->receiveMotors(&m);
    }
    const std::vector<std::array<double, 3>> att = sitl_->firmwareAttitudeSamples();
    ASSERT_GE(att.size(), before + 2) << "no status lines\n" << sitl_->outputTail();
    const std::array<double, 3>& a = att.back();  // after at least 2.5 s of the hold
    std::printf("[measured] held %s: firmware attitude roll %+.1f pitch %+.1f yaw %+.1f deg\n", h.what, a[0], a[1],
                a[2]);
    EXPECT_NEAR(a[0], h.roll_deg, 2.0) << h.what << "\n" << sitl_->outputTail();
    EXPECT_NEAR(a[1], h.pitch_deg, 2.0) << h.what;
  }
}

/// The SITL's end of an SBUS line: decodes each frame the bridge writes and hands its channels to the loop as RC.
class SbusToSitl final : public ByteSink {
 public:
  explicit SbusToSitl(BetaflightSitlLoop& loop) : loop_(loop) {}
  bool write(std::span<const std::uint8_t> frame, std::uint64_t /*command_id*/) noexcept override {
    sbus::Frame f;
    if (sbus::decode(frame, &f) != sbus::DecodeStatus::kOk) {
      ++bad;
      return true;
    }
    loop_.setRcChannels(rcPacketFromSbus(f, 0.0));
    ++frames;
    return true;
  }
  int frames{0};
  int bad{0};

 private:
  BetaflightSitlLoop& loop_;
};

// The SBUS bridge's bytes, decoded on the SITL's side, fly the genuine firmware: a zero-thrust command arms it
// (ch4 1792), hover thrust with a roll, pitch and yaw rate step turns our body the commanded way, Command::off
// disarms it (ch4 192).
TEST_F(BetaflightSitlFlight, SbusFramesArmBetaflightAndTurnTheRightWay) {
  startFlight();
  ASSERT_FALSE(HasFatalFailure());
  SbusToSitl line(*loop_);
  SbusBridge bridge(line, model_);
  held_ = true;
  ASSERT_EQ(bridge.send(Command::off(0.0)), Status::kOk);
  run(1.0);
  bool spun = false;
  double t_armed = NAN;
  const double t_switch = sim_->time();
  ASSERT_EQ(bridge.send(Command::collectiveThrustBodyRates(sim_->time(), 0.0, Vector3::Zero())), Status::kOk);
  run(1.0, [&](const BetaflightSitlLoopSample& x) {
    spun = spun || allSpinning(x.motors);
    if (std::isnan(t_armed) && allSpinning(x.motors)) t_armed = x.t;
  });
  std::printf("[measured] SBUS arm (ch4 1792) -> motors spinning after %.1f ms\n", 1e3 * (t_armed - t_switch));
  ASSERT_TRUE(spun) << "SBUS frames did not arm it\n" << sitl_->outputTail();
  release();
  const std::array<double, 3> amplitude{3.0, 3.0, 2.0};  // [rad/s]
  for (int axis = 0; axis < 3; ++axis) {
    Vector3 rate = Vector3::Zero();
    rate(axis) = amplitude[static_cast<std::size_t>(axis)];
    const double hold = axis == 2 ? 0.8 : 0.3;
    const double t_start = sim_->time();
    RateWindow window{t_start + hold - 0.1, t_start + hold};
    run(hold, [&](const BetaflightSitlLoopSample& x) {
      bridge.send(hover(rate));  // every step, as the pipeline's tick would (the loop sends RC at 200 Hz)
      window.add(x.t, x.state.w(axis));
    });
    std::printf("[measured] SBUS axis %d command %+.1f rad/s -> steady %+.3f rad/s\n", axis, rate(axis),
                window.mean());
    EXPECT_GT(window.mean() * rate(axis), 0.0) << "axis " << axis << " turns the wrong way";
    EXPECT_NEAR(window.mean(), rate(axis), 0.1 * rate(axis)) << "axis " << axis;
    bridge.send(hover(-rate));
    run(hold);
    bridge.send(hover());
    run(0.3);
  }
  bridge.send(Command::off(sim_->time()));
  double t_off = NAN;
  const double t_disarm = sim_->time();
  run(0.5, [&](const BetaflightSitlLoopSample& x) {
    if (std::isnan(t_off) && allZero(x.motors)) t_off = x.t;
  });
  EXPECT_TRUE(std::isfinite(t_off)) << "SBUS disarm (ch4 192) did not stop the motors";
  EXPECT_LT(t_off - t_disarm, 0.2);
  EXPECT_EQ(line.bad, 0);
  expectRealSpeed();
}

// The firmware runs at real speed against our 1 kHz stream: its own clock (its 1 Hz status lines) advances 1 s per
// wall second, and it answers most fdm packets with a motor packet (its 1 kHz loop and our 1 kHz stream are two
// clocks: a loop that sees two packets answers once). Asserted with constant stamps (the default); measured and
// printed with stepped stamps (bursts on the firmware's receiving side run its clock fast).
TEST_F(BetaflightSitlFlight, RunsAtRealSpeed) {
  startFlight();
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_TRUE(std::isfinite(arm())) << sitl_->outputTail();
  release();
  // Status lines are 1 s of wall time apart: the firmware's seconds per wall second over a run.
  auto clockSpeed = [&](const char* what) -> double {
    loop_->resetStats();
    const std::size_t before = sitl_->firmwareClockSamples().size();
    run(4.0);
    const std::vector<double> clock = sitl_->firmwareClockSamples();
    expectRealSpeed();
    if (clock.size() < before + 3) return NAN;
    const double speed = (clock.back() - clock[before]) / static_cast<double>(clock.size() - 1 - before);
    std::printf("[measured] %s stamps: firmware clock %.4f s per wall second; status lines at", what, speed);
    for (std::size_t i = before; i < clock.size(); ++i) std::printf(" %.3f", clock[i]);
    std::printf("\n");
    return speed;
  };
  // Constant stamps (the default) first: the firmware's clock scale is still its initial 1.
  const double speed = clockSpeed("constant");
  const BetaflightSitlLoopStats s = loop_->stats();
  // Stepped stamps, measured only (the firmware's clock runs fast in bursts; it keeps the scale it ends with).
  BetaflightSitlLoopParams lp;
  lp.fifo_priority = kFifoPriority;
  lp.constant_fdm_timestamp = false;
  loop_ = std::make_unique<BetaflightSitlLoop>(*sitl_, *sim_, *mapping_, lp);
  loop_->setArmed(true);
  loop_->setCommand(hover());
  clockSpeed("stepped");
  EXPECT_NEAR(speed, 1.0, 0.03) << sitl_->outputTail(3000);
  EXPECT_NEAR(static_cast<double>(s.fdm_sent) / s.wall_s, 1000.0, 30.0);
  // Measured 984-994 /s on a quiet machine; at load 13 on 2 cores 729-988 /s over 30 runs, with the firmware's clock
  // at 1.000 (its loop and our stream are two 1 kHz clocks: a loop that sees two packets answers once), and the
  // stall test flies a hover at 730 /s within its bounds. Below 650 the firmware is starved, not merely sharing.
  EXPECT_GT(s.motorRate(), 650.0);
  EXPECT_LE(s.motorRate(), 1010.0);
}

}  // namespace
}  // namespace agi
