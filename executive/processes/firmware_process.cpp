#include "executive/processes/firmware_process.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "rt_tools/command_line.hpp"
#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include "executive/processes/mocap_sender.hpp"
#include "executive/processes/process_signals.hpp"
#include "executive/processes/vehicle_args.hpp"
#include "executive/processes/vehicle_port.hpp"
#include "firmware/node/flight_controller_node.hpp"
#include "hardware/serial_port.hpp"
#include "modules/bridges/mocap_packet.hpp"
#include "modules/core/params.hpp"
#include "modules/core/quadrotor.hpp"
#include "modules/sim/firmware_low_level_controller.hpp"
#include "modules/sim/sensors/sensor_suite.hpp"
#include "modules/sim/simulator.hpp"
#include "rt_tools/thread_setup.hpp"

namespace agi {
namespace {

namespace fc = firmware::control;

constexpr std::int64_t kPeriodNs = 1'000'000;       // the firmware's 1 kHz loop
constexpr std::int64_t kReanchorNs = 50'000'000;    // further behind than this: start a new timeline
constexpr double kBitsPerByte = 11.0;               // start + 8 data + 2 stop

// The simulator's low-level controller slot, fed from outside: the speed commands the node's outputs map to.
class MotorCommandInput final : public LowLevelController {
 public:
  Status update(const Command& /*command*/, const ImuSample& /*imu*/, Vector4* speed_command) noexcept override {
    *speed_command = speed_;
    return Status::kOk;
  }
  const char* name() const override { return "firmware (external)"; }
  void set(const Vector4& speed) { speed_ = speed; }

 private:
  Vector4 speed_{Vector4::Zero()};
};

struct VehicleConfig {
  QuadrotorModel model;
  SimulatorParams sim;
  std::unique_ptr<RotorModel> rotors;
  FirmwareLowLevelControllerParams firmware;
  SensorSuiteParams sensors;
  int baud{1'000'000};
  VehicleCommonConfig common;  ///< mocap port, start, progress period (vehicle_args.hpp)
  int fifo_priority{0};  ///< > 0: the period loop under SCHED_FIFO at this priority when allowed

};

VehicleConfig readConfig(const std::string& path) {
  const ParamNode root = ParamNode::fromFile(path);
  VehicleConfig c;
  c.model = QuadrotorModel::fromFile(root.getPath("quadrotor"));
  const ParamNode sim = root.childOrFile("simulator");
  c.sim = SimulatorParams::fromParams(sim);
  sim.require(std::abs(c.sim.dt - 1e-3) < 1e-12, "dt", "0.001 s: the vehicle process steps with the firmware's 1 kHz loop");
  c.rotors = sim.has("rotor_model") ? makeRotorModel(sim.child("rotor_model"), c.model) : nullptr;
  const ParamNode llc = sim.child("low_level_controller");
  llc.require(llc.get<std::string>("type") == "firmware", "type", "firmware (the vehicle process runs the firmware)");
  llc.markRead("command_delay_ms");
  c.firmware = FirmwareLowLevelControllerParams::fromParams(llc, c.model, c.sim.dt);
  llc.require(std::abs(c.firmware.loop_rate_hz - 1000.0) < 1e-9, "loop_rate_hz", "1000 Hz in the vehicle process");
  llc.finish();
  sim.finish();
  if (root.has("sensors")) c.sensors = SensorSuiteParams::fromParams(root.childOrFile("sensors"));
  if (root.has("link")) {
    const ParamNode link = root.child("link");
    c.baud = link.get<int>("baud", c.baud);
    link.require(c.baud > 0, "baud", "a positive baud rate [bit/s]");
    link.finish();
  }
  readVehicleCommon(root, &c.common);
  c.fifo_priority = root.get<int>("fifo_priority", c.fifo_priority);
  root.require(c.fifo_priority >= 0 && c.fifo_priority <= 99, "fifo_priority",
               "a SCHED_FIFO priority in 1..99, or 0 for the time-sharing scheduler");
  root.finish();
  return c;
}

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

timespec toTimespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

const char* modeName(fc::Mode m) {
  switch (m) {
    case fc::Mode::kOff: return "OFF";
    case fc::Mode::kArmed: return "ARMED";
    case fc::Mode::kRotorThrust: return "ROTOR_THRUST";
    case fc::Mode::kRotorSpeed: return "ROTOR_SPEED";
    case fc::Mode::kBodyRate: return "BODY_RATE";
    case fc::Mode::kRotorThrottle: return "ROTOR_THROTTLE";
    case fc::Mode::kEmergency: return "EMERGENCY";
    case fc::Mode::kFailsafe: return "FAILSAFE";
  }
  return "?";
}

// The running vehicle: everything sized at set-up, nothing allocated per period.
class Vehicle {
 public:
  Vehicle(VehicleConfig& c, int fd, bool quiet)
      : c_(c),
        fd_(fd),
        quiet_(quiet),
        motors_(new MotorCommandInput()),
        sim_(c.model, c.sim, std::move(c.rotors), std::unique_ptr<LowLevelController>(motors_)),
        suite_(c.sensors, c.sim.dt) {}

  std::string start() {
    const fc::ParamCheck check = node_.init(c_.firmware.firmware, c_.firmware.node);
    if (!check.ok()) return std::string("firmware parameters: ") + check.field + ": " + fc::toString(check.error);
    QuadState s;
    s.t = 0.0;
    s.p = c_.common.start_position;
    s.q = Quaternion(Eigen::AngleAxisd(c_.common.start_yaw, Vector3::UnitZ()));
    if (sim_.reset(s, RotorStart::kStopped) != Status::kOk) return "start state rejected by the simulator";
    suite_.reset();
    if (std::string e = mocap_.open(c_.common.mocap_port); !e.empty()) return e;
    return {};
  }


  void run(double duration) {
    // A flight controller owns its core; a time-shared vehicle loop on a busy machine wakes late now and then.
    // Periods over 1 ms late per hover or race flight on this 2-core VM beside another engineer's flights:
    // SCHED_OTHER 1-229 (median 56 of 11 runs), SCHED_FIFO 70: 1-65 (median 6 of 15). It cannot help when the VM
    // pauses as a whole (both processes ~100 ms at once: a re-anchored timeline, a lost link).
    if (c_.fifo_priority > 0) {
      const int e = rt::setThisThreadFifo(c_.fifo_priority);
      fifo_ = e == 0;
      if (e != 0) {
        std::fprintf(stderr, "agi firmware: warning: SCHED_FIFO %d refused (%s): the period loop time-shares\n",
                     c_.fifo_priority, std::strerror(e));
      }
    }
    const double bytes_per_period = c_.baud / kBitsPerByte * static_cast<double>(kPeriodNs) * 1e-9;
    std::int64_t next = monotonicNs();
    start_ns_ = next;
    double next_progress = c_.common.progress_period;
    for (;;) {
      if (stopSignal() != 0) break;
      if (duration > 0.0 && sim_.time() >= duration - 1e-9) break;
      next += kPeriodNs;
      const timespec ts = toTimespec(next);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
        if (stopSignal() != 0) break;
      }
      if (stopSignal() != 0) break;
      const std::int64_t now = monotonicNs();
      if (now - next > kPeriodNs) ++late_;
      if (now - next > kReanchorNs) {
        next = now;
        ++reanchors_;
      }
      period(bytes_per_period);
      if (c_.common.progress_period > 0.0 && sim_.time() >= next_progress - 1e-9) {
        next_progress += c_.common.progress_period;
        if (!quiet_) progress(stdout);
      }
    }
  }

  void summary(std::FILE* out) const {
    const auto& n = node_.counters();
    const auto& d = node_.decoder_counters();
    std::fprintf(out,
                 "agi firmware: %.3f s simulated, %lld periods (%lld late, %lld re-anchored, %s), mode %s, z %.3f m\n"
                 "  flight controller: agi firmware (firmware/node, this build)\n"
                 "  rx: %llu bytes, %u frames, %u messages, %u commands, %u rejected frames (%u bytes dropped), "
                 "%u refusals, %u timeouts\n"
                 "  tx: %llu bytes, %u frames (%u feedback), %u dropped (TX buffer full), link load %.1f %% of %d baud\n"
                 "  mocap: %llu packets to 127.0.0.1:%d (%llu send errors)\n",
                 sim_.time(), periods_, late_, reanchors_, fifo_ ? "SCHED_FIFO" : "SCHED_OTHER",
                 modeName(node_.mode()), sim_.state().p.z(),
                 static_cast<unsigned long long>(rx_bytes_), n.frames_in, n.messages_in, n.commands_in,
                 d.frames_rejected(), d.bytes_dropped, n.refusals, n.timeouts,
                 static_cast<unsigned long long>(tx_bytes_), n.frames_out, n.feedback_out, n.tx_full, 100.0 * load(),
                 c_.baud, static_cast<unsigned long long>(mocap_.sent()), c_.common.mocap_port,
                 static_cast<unsigned long long>(mocap_.errors()));
  }

 private:
  double load() const {
    const double elapsed = static_cast<double>(periods_) * static_cast<double>(kPeriodNs) * 1e-9;
    return elapsed > 0.0 ? static_cast<double>(tx_bytes_) * kBitsPerByte / (c_.baud * elapsed) : 0.0;
  }

  void progress(std::FILE* out) const {
    std::fprintf(out, "agi firmware: t %.1f s, mode %s, z %.3f m, rx %u frames, tx %u frames, load %.1f %%, mocap %llu\n",
                 sim_.time(), modeName(node_.mode()), sim_.state().p.z(), node_.counters().frames_in,
                 node_.counters().frames_out, 100.0 * load(), static_cast<unsigned long long>(mocap_.sent()));
    std::fflush(out);
  }

  void period(double bytes_per_period) {
    ++periods_;
    const std::uint64_t now_us = static_cast<std::uint64_t>(periods_) * 1000U;
    // 1. RX: all that arrived.
    std::array<std::uint8_t, 512> rx{};
    for (int i = 0; i < 16; ++i) {
      const ssize_t n = ::read(fd_, rx.data(), rx.size());
      if (n <= 0) break;
      rx_bytes_ += static_cast<std::uint64_t>(n);
      node_.receive(std::span<const std::uint8_t>(rx.data(), static_cast<std::size_t>(n)), now_us);
    }
    // 2. the firmware's period.
    firmware::node::NodeInputs in;
    in.imu.gyro = {imu_.gyro.x(), imu_.gyro.y(), imu_.gyro.z()};
    in.imu.accel = {imu_.acc.x(), imu_.acc.y(), imu_.acc.z()};
    in.imu.valid = have_imu_;
    // The sample is older than this period (the IMU's latency, and it was delivered after the last physics
    // step): the vehicle's clock is the firmware's, so its measurement time is the stamp the feedback carries.
    in.imu_time_known = have_imu_;
    in.imu_time_us = have_imu_ ? static_cast<std::uint64_t>(std::llround(imu_.t * 1e6)) : 0U;
    for (std::size_t i = 0; i < 4; ++i)
      in.rpm.omega[i] = erpmQuantisedSpeed(sim_.rotorSpeeds()(static_cast<int>(i)), c_.firmware.pole_pairs);
    in.rpm.valid = c_.firmware.erpm && telemetry_started_;
    in.battery_voltage_v = static_cast<float>(battery_v_);
    in.battery_current_a = static_cast<float>(battery_a_);
    const fc::LoopOutput out = node_.step(now_us, in);
    if (out.mode != fc::Mode::kOff) telemetry_started_ = true;
    // 3. ESC map and physics.
    Vector4 speed;
    for (std::size_t i = 0; i < 4; ++i) {
      const double u = out.motor[i];
      speed(static_cast<int>(i)) = u > 0.0 ? c_.firmware.esc_speed_offset + c_.firmware.esc_speed_per_command * u : 0.0;
    }
    motors_->set(speed);
    sim_.step();
    // 4. sensors.
    suite_.step(sim_);
    suite_.drain(SensorSink{[&](const ImuSample& m) {
                              imu_ = m;
                              have_imu_ = true;
                            },
                            [&](const Pose& m) { mocap_.send(m, sim_.state()); }, [&](const RotorSpeedSample&) {},
                            [&](const BatterySample& m) {
                              battery_v_ = m.voltage;
                              battery_a_ = m.current;
                            }});
    // 5. TX at the line's rate.
    credit_ = std::min(credit_ + bytes_per_period, bytes_per_period);
    const std::span<const std::uint8_t> pending = node_.tx_pending();
    const auto budget = static_cast<std::size_t>(std::floor(credit_));
    const std::size_t want = std::min(pending.size(), budget);
    if (want > 0) {
      const ssize_t w = ::write(fd_, pending.data(), want);
      if (w > 0) {
        node_.tx_consume(static_cast<std::size_t>(w));
        credit_ -= static_cast<double>(w);
        tx_bytes_ += static_cast<std::uint64_t>(w);
      }
    }
  }

  VehicleConfig& c_;
  int fd_;
  bool quiet_;
  MotorCommandInput* motors_;  // owned by sim_
  Simulator sim_;
  SensorSuite suite_;
  firmware::node::FlightControllerNode node_;
  MocapSender mocap_;
  ImuSample imu_;
  bool have_imu_{false};
  bool telemetry_started_{false};
  double battery_v_{0.0};
  double battery_a_{0.0};
  double credit_{0.0};
  long long periods_{0};
  long long late_{0};
  long long reanchors_{0};
  bool fifo_{false};
  std::int64_t start_ns_{0};
  std::uint64_t rx_bytes_{0};
  std::uint64_t tx_bytes_{0};
};

}  // namespace

int runFirmwareCommand(const std::vector<std::string>& args) {
  CLI::App app{"agi firmware: the simulated vehicle with our flight-controller firmware behind a serial line "
               "(a pseudo-terminal or a real port); motion capture and truth as UDP datagrams to 127.0.0.1",
               "agi firmware"};
  VehicleArgs a;
  addVehicleOptions(app, a, "vehicle configuration (configs/vehicles/firmware.yaml)",
                    "a real serial port (/dev/ttyUSB0, ...)");
  int baud = 0;
  app.add_option("--baud", baud, "line rate [bit/s] (default: the config's link.baud, 1000000)")
      ->check(cli::integerInRange(1, 100000000));
  int fifo_priority = -1;
  app.add_option("--fifo-priority", fifo_priority,
                 "run the period loop under SCHED_FIFO at this priority when allowed (0: time-sharing; default: the "
                 "config's fifo_priority, 0)")
      ->check(cli::integerInRange(0, 99));
  if (const int code = parseVehicleArgs(app, args, a); code >= 0) return code;

  std::optional<VehicleConfig> cfg;
  try {
    cfg.emplace(readConfig(a.config));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "agi firmware: %s\n", e.what());
    return 2;
  }
  if (baud > 0) cfg->baud = baud;
  applyVehicleArgs(a, &cfg->common);
  if (fifo_priority >= 0) cfg->fifo_priority = fifo_priority;
  if (a.stand) cfg->sim.disturbance.added_mass = standAddedMass(cfg->model.collectiveThrustMax(), cfg->model.mass);

  installStopHandlers();
  VehiclePort port;
  const std::string error =
      !a.pty.empty() ? port.openPty(a.pty)
                     : port.openDevice(a.serial, [&](const std::string& d, std::string& e) {
                         const hardware::PortResult r = hardware::openSerialPort(d, cfg->baud);
                         e = r.error;
                         return r.fd;
                       });
  if (!error.empty()) {
    std::fprintf(stderr, "agi firmware: %s\n", error.c_str());
    return 1;
  }
  const int fd = port.fd();

  int rc = 0;
  {
    Vehicle vehicle(*cfg, fd, a.quiet);
    const std::string e = vehicle.start();
    if (!e.empty()) {
      std::fprintf(stderr, "agi firmware: %s\n", e.c_str());
      rc = 1;
    } else {
      std::printf("agi firmware: %s, %d baud, mocap %s%d, ready\n", port.describe().c_str(), cfg->baud,
                  cfg->common.mocap_port > 0 ? "udp 127.0.0.1:" : "off ", cfg->common.mocap_port);
      std::fflush(stdout);
      vehicle.run(a.duration);
      vehicle.summary(stdout);
      std::fflush(stdout);
    }
  }
  port.close();
  return rc;
}

}  // namespace agi
