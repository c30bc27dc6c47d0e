#include "executive/processes/betaflight_process.hpp"

#include <unistd.h>

#include "rt_tools/command_line.hpp"
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <optional>
#include <string>

#include "executive/links/betaflight_sitl.hpp"
#include "executive/links/betaflight_sitl_loop.hpp"
#include "executive/links/sbus_port.hpp"
#include "executive/processes/mocap_sender.hpp"
#include "executive/processes/process_signals.hpp"
#include "executive/processes/vehicle_args.hpp"
#include "executive/processes/vehicle_port.hpp"
#include "hardware/serial_port.hpp"
#include "modules/bridges/betaflight_sitl_packets.hpp"
#include "modules/bridges/fixed_frame_stream.hpp"
#include "modules/bridges/mocap_packet.hpp"
#include "modules/bridges/offboard_packet.hpp"
#include "modules/bridges/offboard_vehicle.hpp"
#include "modules/bridges/radio_link_model.hpp"
#include "modules/bridges/sbus_bridge.hpp"
#include "modules/bridges/sbus_codec.hpp"
#include "modules/core/params.hpp"
#include "modules/core/quadrotor.hpp"
#include "modules/sim/sensors/sensor_suite.hpp"
#include "modules/sim/simulator.hpp"

#ifndef AGI_BETAFLIGHT_SITL_ELF_DEFAULT
#define AGI_BETAFLIGHT_SITL_ELF_DEFAULT ""
#endif
#ifndef AGI_BETAFLIGHT_SRC_DEFAULT
#define AGI_BETAFLIGHT_SRC_DEFAULT ""
#endif

namespace agi {
namespace {

constexpr double kSbusBitsPerByte = 12.0;  // start, 8 data, even parity, 2 stop
constexpr double kChunkS = 0.1;            // the loop runs in chunks so that a stop signal is seen within 0.1 s

enum class Input : unsigned char { kSbus, kOffboard };

struct BetaflightVehicleConfig {
  QuadrotorModel model;
  SimulatorParams sim;
  std::unique_ptr<RotorModel> rotors;
  SensorSuiteParams sensors{BetaflightSitlLoopParams::defaultSensors()};
  betaflight::SitlMappingParams mapping;
  BetaflightSitlOptions sitl;
  BetaflightSitlLoopParams loop;
  Input input{Input::kSbus};
  double receiver_timeout{0.1};
  RadioLinkParams radio;
  OffboardVehicleParams offboard;
  VehicleCommonConfig common;  ///< mocap port, start, progress period (vehicle_args.hpp)
};

bool executable(const std::string& path) { return !path.empty() && ::access(path.c_str(), X_OK) == 0; }

BetaflightVehicleConfig readConfig(const std::string& path) {
  const ParamNode root = ParamNode::fromFile(path);
  BetaflightVehicleConfig c;
  c.model = QuadrotorModel::fromFile(root.getPath("quadrotor"));
  const ParamNode sim = root.childOrFile("simulator");
  c.sim = SimulatorParams::fromParams(sim);
  sim.require(std::abs(c.sim.dt - 1e-3) < 1e-12, "dt", "0.001 s: the vehicle steps with Betaflight's packets at 1 kHz");
  sim.require(!sim.has("low_level_controller"), "low_level_controller",
              "no low-level controller: Betaflight is the flight controller of `agi betaflight`");
  c.rotors = sim.has("rotor_model") ? makeRotorModel(sim.child("rotor_model"), c.model) : nullptr;
  sim.finish();
  if (root.has("sensors")) c.sensors = SensorSuiteParams::fromParams(root.childOrFile("sensors"));
  c.loop.sensors = c.sensors;

  const ParamNode bf = root.child("betaflight");
  c.sitl.settings_file = bf.getPath("settings");
  if (bf.has("elf")) {
    c.sitl.elf = bf.getPath("elf");
  } else if (const char* env = std::getenv("AGI_BETAFLIGHT_ELF"); env != nullptr && *env != '\0') {
    c.sitl.elf = env;
  } else {
    c.sitl.elf = AGI_BETAFLIGHT_SITL_ELF_DEFAULT;
  }
  if (!executable(c.sitl.elf)) {
    bf.fail("elf", std::string("the Betaflight SITL program; there is none at '") + c.sitl.elf +
                       "': build it with `cmake --build build --target betaflight_sitl` (its source: the CMake "
                       "variable AGI_BETAFLIGHT_SRC, now '" + AGI_BETAFLIGHT_SRC_DEFAULT +
                       "'), or name it with betaflight.elf or $AGI_BETAFLIGHT_ELF");
  }
  c.sitl.fifo_priority = bf.get<int>("fifo_priority", 0);
  bf.require(c.sitl.fifo_priority >= 0 && c.sitl.fifo_priority <= 98, "fifo_priority", "0 (off) .. 98");
  c.loop.fifo_priority = bf.get<int>("loop_fifo_priority", 0);
  bf.require(c.loop.fifo_priority >= 0 && c.loop.fifo_priority <= 98, "loop_fifo_priority", "0 (off) .. 98");
  c.loop.rc_period_s = bf.get<double>("rc_period", c.loop.rc_period_s);
  bf.require(c.loop.rc_period_s >= 0.001 && c.loop.rc_period_s <= 0.05, "rc_period", "a period in [0.001, 0.05] s");
  c.mapping.rate_max_dps = bf.get<Vector3>("rate_max_dps", c.mapping.rate_max_dps);
  bf.require(c.mapping.rate_max_dps.allFinite() && (c.mapping.rate_max_dps.array() > 0.0).all(), "rate_max_dps",
             "three finite maximum body rates > 0 [deg/s] (as the settings file configures Betaflight)");
  bf.finish();

  const ParamNode in = root.child("input");
  const std::string type = in.get<std::string>("type");
  if (type == "sbus") {
    c.input = Input::kSbus;
    c.receiver_timeout = in.get<double>("receiver_timeout", c.receiver_timeout);
    in.require(c.receiver_timeout >= 0.01 && c.receiver_timeout <= 1.0, "receiver_timeout", "a time in [0.01, 1] s");
  } else if (type == "offboard") {
    c.input = Input::kOffboard;
    if (in.has("link")) c.radio = RadioLinkParams::fromParams(in.child("link"));
    c.offboard.link_loss_timeout_s = in.get<double>("link_loss_timeout_s", c.offboard.link_loss_timeout_s);
    in.require(c.offboard.link_loss_timeout_s > 0.0 && c.offboard.link_loss_timeout_s < 10.0, "link_loss_timeout_s",
               "a time in (0, 10) s");
  } else {
    in.fail("type", "sbus (a receiver's SBUS frames) or offboard (packets through the modelled radio link)");
  }
  in.finish();
  readVehicleCommon(root, &c.common);
  root.finish();
  return c;
}

// The vehicle between the line and the SITL: everything sized at set-up, nothing allocated per step.
class BetaflightVehicle {
 public:
  BetaflightVehicle(BetaflightVehicleConfig& c, BetaflightSitl& sitl, int fd, bool quiet)
      : c_(c),
        sitl_(sitl),
        fd_(fd),
        quiet_(quiet),
        sim_(c.model, c.sim, std::move(c.rotors)),
        mapping_(c.model, c.mapping),
        radio_(c.radio),
        onboard_(c.model.mass, c.offboard) {
    QuadState s;
    s.t = 0.0;
    s.p = c.common.start_position;
    s.q = Quaternion(Eigen::AngleAxisd(c.common.start_yaw, Vector3::UnitZ()));
    sim_.reset(s, RotorStart::kStopped);
    loop_ = std::make_unique<BetaflightSitlLoop>(sitl_, sim_, mapping_, c.loop);
    loop_->setArmed(false);
    loop_->setCommand(Command::off(0.0));
    // A receiver without signal sends nothing; Betaflight stays in RXLOSS until frames come.
    loop_->setRcStreaming(c.input == Input::kOffboard);
  }

  std::string start() { return mocap_.open(c_.common.mocap_port); }

  Status run(double duration) {
    double next_progress = c_.common.progress_period;
    Status result = Status::kOk;
    while (stopSignal() == 0 && (duration <= 0.0 || sim_.time() < duration - 1e-9)) {
      const double chunk = duration > 0.0 ? std::min(kChunkS, duration - sim_.time()) : kChunkS;
      result = loop_->run(chunk, [this](const BetaflightSitlLoopSample& x) { step(x); });
      if (result != Status::kOk) break;
      if (c_.common.progress_period > 0.0 && sim_.time() >= next_progress - 1e-9) {
        next_progress += c_.common.progress_period;
        if (!quiet_) progress(stdout);
      }
    }
    return result;
  }

  void summary(std::FILE* out) const {
    const BetaflightSitlLoopStats& s = loop_->stats();
    std::fprintf(out,
                 "agi betaflight: %.3f s simulated, z %.3f m\n"
                 "  flight controller: %s\n"
                 "  loop: %lld steps, %lld fdm, %lld rc, %lld motor packets (%.1f /s), %lld late wake-ups (worst %.2f ms)\n",
                 sim_.time(), sim_.state().p.z(), sitl_.version().c_str(), s.steps, s.fdm_sent, s.rc_sent,
                 s.motor_packets, s.motorRate(), s.late_ticks, 1e3 * s.max_lateness_s);
    if (c_.input == Input::kSbus) {
      std::fprintf(out,
                   "  sbus: %llu bytes (%llu overrun), %llu frames, %llu garbage bytes, %llu failsafe frames, %llu "
                   "receiver losses\n",
                   rx_bytes_, overrun_bytes_, sbus_.counters().frames, sbus_.counters().garbage_bytes, failsafe_frames_,
                   receiver_losses_);
    } else {
      const RadioLinkStats& r = radio_.stats();
      std::fprintf(out,
                   "  offboard: %llu bytes, %llu packets (%llu garbage bytes); radio %lld sent, %lld lost, %lld "
                   "overflowed, %lld delivered, mean delay %.2f ms, max %.2f ms; onboard %s, %lld valid, %lld bad "
                   "CRC, %lld failsafes\n",
                   rx_bytes_, offboard_.counters().frames, offboard_.counters().garbage_bytes, r.sent, r.lost,
                   r.overflowed, r.delivered, 1e3 * r.meanDelay(), 1e3 * r.delay_max_s, toString(onboard_.state()),
                   onboard_.stats().valid, onboard_.stats().bad_crc, onboard_.stats().failsafes);
    }
    std::fprintf(out, "  mocap: %llu packets to 127.0.0.1:%d (%llu send errors)\n",
                 static_cast<unsigned long long>(mocap_.sent()), c_.common.mocap_port,
                 static_cast<unsigned long long>(mocap_.errors()));
  }

 private:
  void progress(std::FILE* out) const {
    std::fprintf(out, "agi betaflight: t %.1f s, z %.3f m, %s %llu frames, motor packets %lld, mocap %llu\n", sim_.time(),
                 sim_.state().p.z(), c_.input == Input::kSbus ? "sbus" : "offboard",
                 c_.input == Input::kSbus ? sbus_.counters().frames : offboard_.counters().frames,
                 loop_->stats().motor_packets, static_cast<unsigned long long>(mocap_.sent()));
    std::fflush(out);
  }

  // After each simulator step (1 ms; the loop's thread).
  void step(const BetaflightSitlLoopSample& x) {
    readLine(x.t);
    if (c_.input == Input::kSbus) {
      // A receiver that hears nothing for receiver_timeout stops its output (Betaflight's RXLOSS follows).
      const bool signal = have_frame_ && !frame_failsafe_ && x.t - t_last_frame_ <= c_.receiver_timeout;
      if (!signal && streaming_) ++receiver_losses_;
      streaming_ = signal;
      loop_->setRcStreaming(signal);
    } else {
      // The onboard computer forwards each packet as it arrives (Betaflight then sees the radio's packet rate).
      const int delivered = radio_.deliver(
          x.t, [this](double t_arrive, std::span<const std::uint8_t> bytes) { onboard_.receive(t_arrive, bytes); });
      if (delivered > 0) loop_->sendRcNow();
      Command command;
      onboard_.update(x.t, &command);
      // Betaflight takes collective thrust and body rates over RC only: the pilot's armed idle (four equal rotor
      // thrusts) is the throttle low with the sticks centred (Betaflight arms only with the throttle low and idles
      // the motors itself), as the SBUS bridge sends it; other single-rotor packets fly nothing here.
      if (sbus::isArmedIdle(command)) command = Command::collectiveThrustBodyRates(x.t, 0.0, Vector3::Zero());
      const bool armed = onboard_.state() == OffboardVehicleState::kActive &&
                         command.mode == CommandMode::kCollectiveThrustBodyRates;
      loop_->setArmed(armed);
      loop_->setCommand(armed ? command : Command::off(x.t));
    }
    if (x.pose != nullptr) mocap_.send(*x.pose, x.state);
  }

  // The bytes the host wrote, at the line's pace (sbus) or into the radio model (offboard).
  void readLine(double t) {
    std::array<std::uint8_t, 256> rx{};
    for (int i = 0; i < 8; ++i) {
      const ssize_t n = ::read(fd_, rx.data(), rx.size());
      if (n <= 0) break;
      rx_bytes_ += static_cast<unsigned long long>(n);
      for (ssize_t k = 0; k < n; ++k) {
        if (pending_count_ == pending_.size()) {
          ++overrun_bytes_;  // the host wrote faster than the line carries: a real UART would have lost them too
          continue;
        }
        pending_[(pending_head_ + pending_count_) % pending_.size()] = rx[static_cast<std::size_t>(k)];
        ++pending_count_;
      }
    }
    if (c_.input == Input::kSbus) {
      // 100000 baud 8E2: a byte every 120 us; what is queued leaves at that rate (a 25-byte frame takes 3 ms).
      credit_ = std::min(credit_ + kSbusBaudRate / kSbusBitsPerByte * 1e-3, static_cast<double>(sbus::kFrameSize));
      while (pending_count_ > 0 && credit_ >= 1.0) {
        const std::uint8_t b = popPending();
        credit_ -= 1.0;
        sbus_.push(std::span<const std::uint8_t>(&b, 1), sbusValid, [&](std::span<const std::uint8_t, sbus::kFrameSize> f) {
          sbus::Frame frame;
          if (sbus::decode(f, &frame) != sbus::DecodeStatus::kOk) return;
          have_frame_ = true;
          t_last_frame_ = t;
          frame_failsafe_ = frame.failsafe;
          if (frame.failsafe) {
            ++failsafe_frames_;
            return;
          }
          loop_->setRcChannels(rcPacketFromSbus(frame, t));
          loop_->sendRcNow();  // a receiver hands each frame on as it completes
        });
      }
      if (pending_count_ == 0) credit_ = std::min(credit_, 1.0);  // an idle line banks no bytes
    } else {
      // The host's serial port is the ground radio's input: whole packets go on air (the model serialises them).
      while (pending_count_ > 0) {
        const std::uint8_t b = popPending();
        offboard_.push(std::span<const std::uint8_t>(&b, 1), offboardValid,
                       [&](std::span<const std::uint8_t, offboard::kPacketSize> p) { radio_.send(t, p); });
      }
    }
  }

  std::uint8_t popPending() {
    const std::uint8_t b = pending_[pending_head_];
    pending_head_ = (pending_head_ + 1) % pending_.size();
    --pending_count_;
    return b;
  }

  static bool sbusValid(std::span<const std::uint8_t, sbus::kFrameSize> f) {
    return sbus::decode(f, nullptr) == sbus::DecodeStatus::kOk;
  }
  static bool offboardValid(std::span<const std::uint8_t, offboard::kPacketSize> p) {
    offboard::Packet packet;
    return offboard::decode(p, &packet) == offboard::DecodeStatus::kOk;
  }

  static constexpr double kSbusBaudRate = 100000.0;

  BetaflightVehicleConfig& c_;
  BetaflightSitl& sitl_;
  int fd_;
  bool quiet_;
  Simulator sim_;
  betaflight::SitlMapping mapping_;
  std::unique_ptr<BetaflightSitlLoop> loop_;
  MocapSender mocap_;
  std::array<std::uint8_t, 4096> pending_{};  // bytes read from the fd, not yet through the emulated line
  std::size_t pending_head_{0};
  std::size_t pending_count_{0};
  unsigned long long overrun_bytes_{0};
  double credit_{0.0};
  FixedFrameStream<sbus::kFrameSize> sbus_;
  FixedFrameStream<offboard::kPacketSize> offboard_;
  RadioLinkModel radio_;
  OffboardVehicle onboard_;
  bool have_frame_{false};
  bool frame_failsafe_{false};
  bool streaming_{false};
  double t_last_frame_{-1e9};
  unsigned long long rx_bytes_{0};
  unsigned long long failsafe_frames_{0};
  unsigned long long receiver_losses_{0};
};

}  // namespace

int runBetaflightCommand(const std::vector<std::string>& args) {
  CLI::App app{"agi betaflight: the simulated vehicle with the genuine Betaflight firmware (SITL) as its flight "
               "controller, SBUS frames or offboard radio packets in over a serial line (a pseudo-terminal or a "
               "real port); motion capture and truth as UDP datagrams to 127.0.0.1",
               "agi betaflight"};
  VehicleArgs a;
  addVehicleOptions(app, a, "vehicle configuration (configs/common/betaflight_vehicle_sbus.yaml)",
                    "a real serial port (SBUS: 100000 baud 8E2, through an inverter)");
  if (const int code = parseVehicleArgs(app, args, a); code >= 0) return code;

  std::optional<BetaflightVehicleConfig> cfg;
  try {
    cfg.emplace(readConfig(a.config));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "agi betaflight: %s\n", e.what());
    return 2;
  }
  applyVehicleArgs(a, &cfg->common);
  if (a.stand) cfg->sim.disturbance.added_mass = standAddedMass(cfg->model.collectiveThrustMax(), cfg->model.mass);
  installStopHandlers();

  // The SITL first (seconds: settings, save, restart); the line appears once the vehicle can answer on it.
  BetaflightSitl sitl;
  std::string error;
  if (!sitl.start(cfg->sitl, error)) {
    std::fprintf(stderr, "agi betaflight: %s\n", error.c_str());
    return 1;
  }
  VehiclePort port;
  if (!a.pty.empty()) {
    error = port.openPty(a.pty);
  } else if (cfg->input == Input::kSbus) {
    error = port.openDevice(a.serial, [](const std::string& d, std::string& e) { return openSbusPort(d, e); });
  } else {
    error = port.openDevice(a.serial, [](const std::string& d, std::string& e) {
      const hardware::PortResult r = hardware::openSerialPort(d, 115200, 1);
      e = r.error;
      return r.fd;
    });
  }
  if (!error.empty()) {
    std::fprintf(stderr, "agi betaflight: %s\n", error.c_str());
    return 1;
  }
  int rc = 0;
  try {
    BetaflightVehicle vehicle(*cfg, sitl, port.fd(), a.quiet);
    error = vehicle.start();
    if (!error.empty()) {
      std::fprintf(stderr, "agi betaflight: %s\n", error.c_str());
      return 1;
    }
    std::printf("agi betaflight: %s, input %s, mocap %s%d, firmware %s, SITL pid %d%s, ready\n",
                port.describe().c_str(), cfg->input == Input::kSbus ? "sbus" : "offboard",
                cfg->common.mocap_port > 0 ? "udp 127.0.0.1:" : "off ", cfg->common.mocap_port, sitl.version().c_str(),
                static_cast<int>(sitl.pid()), sitl.realtime() ? " (SCHED_FIFO)" : "");
    std::fflush(stdout);
    const Status s = vehicle.run(a.duration);
    if (s != Status::kOk) {
      std::fprintf(stderr, "agi betaflight: the loop stopped: %s\n", toString(s));
      rc = 1;
    }
    vehicle.summary(stdout);
    std::fflush(stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "agi betaflight: %s\n", e.what());
    rc = 2;
  }
  // Betaflight's own last words (its 1 Hz status and "Arming disabled" lines) for the log: stderr, vehicle.err.log.
  std::fprintf(stderr, "agi betaflight: the SITL's last output:\n%s\n", sitl.outputTail(3000).c_str());
  port.close();
  sitl.stop();
  return rc;
}

}  // namespace agi
