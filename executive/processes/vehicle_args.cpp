#include "executive/processes/vehicle_args.hpp"

#include <cmath>
#include <cstdio>

#include "modules/core/math.hpp"
#include "modules/core/params.hpp"
#include "rt_tools/command_line.hpp"

namespace agi {

void addVehicleOptions(CLI::App& app, VehicleArgs& a, const std::string& config_help, const std::string& serial_help) {
  app.set_help_all_flag("--help-all", "Print this help and exit (agi --help lists every command this way)");
  app.add_option("config", a.config, config_help)->required();
  auto* pty_opt = app.add_option("--pty", a.pty, "create a pseudo-terminal pair; PATH becomes a link to its slave");
  auto* serial_opt = app.add_option("--serial", a.serial, serial_help);
  pty_opt->excludes(serial_opt);
  app.add_option("--mocap-port", a.mocap_port, "UDP port on 127.0.0.1 for mocap and truth (0: none; default 45454)")
      ->check(cli::integerInRange(0, 65535));
  app.add_option("--duration", a.duration, "stop after this much simulated time [s] (default: until SIGINT/SIGTERM)")
      ->check(cli::inRange(0.0, 1e6));
  app.add_option("--start", a.start, "where the vehicle stands: x,y,z,yaw [m, m, m, rad] (default: the config's start)");
  app.add_flag("--stand", a.stand, "hold the vehicle on a load cell (too heavy to lift: weight 90 % of the rotors' "
                                   "maximum thrust), for the latency stand through this path");
  app.add_flag("--quiet", a.quiet, "no progress lines");
}

int parseVehicleArgs(CLI::App& app, const std::vector<std::string>& args, const VehicleArgs& a) {
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 consumes from the back
    app.parse(reversed);
    if (a.pty.empty() && a.serial.empty()) throw CLI::RequiredError("--pty or --serial");
    double x = 0, y = 0, z = 0, yaw = 0;
    if (!a.start.empty() && !parseStart(a.start, &x, &y, &z, &yaw)) {
      throw CLI::ValidationError("--start", "expected x,y,z,yaw (four finite numbers), got '" + a.start + "'");
    }
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  return -1;
}

bool parseStart(const std::string& text, double* x, double* y, double* z, double* yaw) {
  char tail = 0;
  return std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf%c", x, y, z, yaw, &tail) == 4 && std::isfinite(*x) &&
         std::isfinite(*y) && std::isfinite(*z) && std::isfinite(*yaw);
}

void readVehicleCommon(const ParamNode& root, VehicleCommonConfig* c) {
  if (root.has("mocap")) {
    const ParamNode m = root.child("mocap");
    c->mocap_port = m.get<int>("port", c->mocap_port);
    m.require(c->mocap_port >= 0 && c->mocap_port <= 65535, "port", "a UDP port in [0, 65535] (0: no mocap)");
    m.finish();
  }
  if (root.has("start")) {
    const ParamNode s = root.child("start");
    c->start_position = s.get<Vector3>("position", c->start_position);
    c->start_yaw = s.get<double>("yaw", c->start_yaw);
    s.require(c->start_position.allFinite(), "position", "a finite position [m]");
    s.require(std::isfinite(c->start_yaw), "yaw", "a finite yaw [rad]");
    s.finish();
  }
  c->progress_period = root.get<double>("progress_period", c->progress_period);
  root.require(std::isfinite(c->progress_period) && c->progress_period >= 0.0, "progress_period",
               "a period >= 0 s (0: no progress lines)");
}

void applyVehicleArgs(const VehicleArgs& a, VehicleCommonConfig* c) {
  if (a.mocap_port >= 0) c->mocap_port = a.mocap_port;
  double x = 0, y = 0, z = 0, yaw = 0;
  if (!a.start.empty() && parseStart(a.start, &x, &y, &z, &yaw)) {
    c->start_position = Vector3(x, y, z);
    c->start_yaw = yaw;
  }
}

double standAddedMass(double collective_thrust_max, double mass) { return 0.9 * collective_thrust_max / kGravity - mass; }

}  // namespace agi
