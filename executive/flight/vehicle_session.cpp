#include "executive/flight/vehicle_session.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hardware/serial_port.hpp"
#include "modules/core/math.hpp"

namespace agi {
namespace {

// The `agi` program that runs the vehicle: $AGI_BINARY when set (a test program is not agi), else this one.
std::string agiProgram() {
  if (const char* env = std::getenv("AGI_BINARY"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || p.filename() != "agi") {
    throw ConfigError("vehicle: this program is not `agi` (" + p.string() +
                      "): set AGI_BINARY to the agi program that runs the vehicle");
  }
  return p.string();
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
}

std::string tail(const std::string& path, std::size_t max_chars) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  if (s.size() > max_chars) s = s.substr(s.size() - max_chars);
  return s;
}

}  // namespace

VehicleParams VehicleParams::fromParams(const ParamNode& node) {
  VehicleParams p;
  for (const ParamNode& a : node.items("args")) p.args.push_back(a.as<std::string>());
  node.require(!p.args.empty(), "args", "an agi command line, e.g. [firmware, vehicle.yaml, --pty, \"{pty}\"]");
  for (std::string& a : p.args) {
    const std::filesystem::path candidate = std::filesystem::path(node.directory()) / a;
    if (!a.empty() && a[0] != '-' && a.find('{') == std::string::npos && std::filesystem::is_regular_file(candidate)) {
      a = candidate.string();
    }
  }
  const std::string owner = node.get<std::string>("pty_owner", "vehicle");
  node.require(owner == "vehicle" || owner == "host", "pty_owner", "vehicle or host");
  p.pty_by_host = owner == "host";
  p.baud = node.get<int>("baud", p.baud);
  node.require(p.baud > 0, "baud", "a rate > 0 [bit/s] (standard or not: hardware/serial_port sets any through termios2)");
  p.link_timeout = node.get<double>("link_timeout", p.link_timeout);
  node.require(p.link_timeout >= 0.005 && p.link_timeout <= 5.0, "link_timeout", "a time in [0.005, 5] s");
  p.mocap_port = node.get<int>("mocap_port", p.mocap_port);
  node.require(p.mocap_port >= 0 && p.mocap_port <= 65535, "mocap_port", "a UDP port in [0, 65535] (0: any free one)");
  const std::string feedback = node.get<std::string>("feedback", "serial");
  node.require(feedback == "serial" || feedback == "none", "feedback",
               "serial (the flight controller streams FEEDBACK) or none (SBUS, an offboard radio)");
  p.feedback = feedback == "serial";
  const std::string stamp = node.get<std::string>("mocap_stamp", p.feedback ? "vehicle_clock" : "sent");
  node.require(stamp == "vehicle_clock" || stamp == "sent", "mocap_stamp", "vehicle_clock or sent");
  node.require(p.feedback || stamp == "sent", "mocap_stamp",
               "sent with feedback: none (vehicle_clock needs the serial time sync)");
  p.mocap_stamp_sent = stamp == "sent";
  p.start_timeout = node.get<double>("start_timeout", p.start_timeout);
  node.require(p.start_timeout > 0.0 && p.start_timeout <= 120.0, "start_timeout", "a time in (0, 120] s");
  p.cut_link_at = node.get<double>("cut_link_at", p.cut_link_at);
  p.stop_grace = node.get<double>("stop_grace", p.stop_grace);
  node.require(p.stop_grace >= 0.0 && p.stop_grace <= 60.0, "stop_grace", "a time in [0, 60] s");
  p.linger = node.get<double>("linger", p.linger);
  node.require(p.linger >= 0.0 && p.linger <= 30.0, "linger", "a time in [0, 30] s");
  node.finish();
  return p;
}

VehicleSession::VehicleSession(VehicleParams params) : params_(std::move(params)) {
  if (dir_.path().empty()) throw std::runtime_error("vehicle: no private temp folder: " + dir_.error());
  pty_path_ = dir_.file("vehicle.pty");
  links::SerialLinkParams lp;
  lp.port = pty_path_;
  lp.baud = params_.baud;
  link_ = std::make_unique<links::SerialLink>(lp);
  mocap_ = std::make_unique<links::MocapReceiver>();
  VehicleSourceParams sp;
  sp.link_timeout = params_.link_timeout;
  sp.mocap_stamp_sent = params_.mocap_stamp_sent;
  sp.feedback = params_.feedback;
  source_ = std::make_unique<VehicleSource>(sp, *link_, mocap_.get(), status_);
}

VehicleSession::~VehicleSession() {
  stop();
  if (host_master_ >= 0) ::close(host_master_);
  if (host_slave_ >= 0) ::close(host_slave_);
}

std::string VehicleSession::expand(const std::string& arg, const QuadState& s) const {
  std::string a = arg;
  char start[160];
  std::snprintf(start, sizeof start, "%.6f,%.6f,%.6f,%.6f", s.p.x(), s.p.y(), s.p.z(), yawOf(s.q));
  replaceAll(a, "{pty}", pty_path_);
  replaceAll(a, "{mocap_port}", std::to_string(mocap_->port()));
  replaceAll(a, "{start}", start);
  replaceAll(a, "{dir}", dir_.path());
  return a;
}

void VehicleSession::start(const std::string& log_dir, const QuadState& start_state) {
  std::string error;
  if (!mocap_->open(static_cast<std::uint16_t>(params_.mocap_port), &error)) throw std::runtime_error("vehicle: " + error);
  if (params_.pty_by_host) {
    const hardware::PtyPair pair = hardware::openPtyPair();
    if (!pair.ok()) throw std::runtime_error("vehicle: pty: " + pair.error);
    host_master_ = pair.master;
    host_slave_ = pair.slave;  // kept open until the vehicle has opened it (no hang-up before)
    pty_path_ = pair.slave_path;
  }
  std::vector<std::string> argv{agiProgram()};
  for (const std::string& a : params_.args) argv.push_back(expand(a, start_state));
  stdout_path_ = log_dir + "/vehicle.out.log";
  std::error_code ec;  // the child's logs are appended to: a previous flight's must not read as this one's report
  std::filesystem::remove(stdout_path_, ec);
  std::filesystem::remove(log_dir + "/vehicle.err.log", ec);
  process_ = std::make_unique<rt::ChildProcess>();
  if (!process_->start(argv, stdout_path_, log_dir + "/vehicle.err.log", error)) {
    std::string line;
    for (const std::string& a : argv) line += (line.empty() ? "" : " ") + a;
    throw std::runtime_error("vehicle: cannot start `" + line + "`: " + error);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(params_.start_timeout);
  auto alive = [&] {
    if (process_->running()) return;
    throw std::runtime_error("vehicle: the process ended before the link was up (" + process_->exitDescription() +
                             "); see " + log_dir + "/vehicle.err.log: " + tail(log_dir + "/vehicle.err.log", 400));
  };
  if (params_.pty_by_host) {
    link_->adopt(host_master_);
    host_master_ = -1;  // the link owns it now
  } else {
    while (!std::filesystem::exists(pty_path_)) {
      alive();
      if (std::chrono::steady_clock::now() > deadline) {
        throw std::runtime_error("vehicle: no pty at " + pty_path_ + " after " + std::to_string(params_.start_timeout) +
                                 " s (the process should create it: --pty {pty})");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!link_->open(&error)) throw std::runtime_error("vehicle: " + error);
  }
  // The first feedback: the vehicle is there and talking (the host sends nothing before the flight begins, so
  // the vehicle's own feedback stream is what is waited for); without feedback, its first mocap datagram.
  while (params_.feedback ? link_->counters().rx_frames == 0 : mocap_->counters().packets == 0) {
    alive();
    if (std::chrono::steady_clock::now() > deadline) {
      throw std::runtime_error(params_.feedback ? "vehicle: no feedback on " + pty_path_ + " within " +
                                                      std::to_string(params_.start_timeout) + " s"
                                                : "vehicle: no motion-capture datagram on UDP port " +
                                                      std::to_string(mocap_->port()) + " within " +
                                                      std::to_string(params_.start_timeout) + " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (host_slave_ >= 0) {
    ::close(host_slave_);
    host_slave_ = -1;
  }
}

void VehicleSession::poll(double t) {
  if (!cut_done_ && params_.cut_link_at >= 0.0 && t >= params_.cut_link_at) {
    link_->cut();
    cut_done_ = true;
    cut_t_ = t;
  }
}

void VehicleSession::stop() {
  if (process_) {
    process_->terminate(params_.stop_grace);
    exit_ = process_->exitDescription();
    report_ = tail(stdout_path_, 2000);
    process_.reset();
  }
  if (link_) link_->close();
  if (mocap_) mocap_->close();
}

}  // namespace agi
