#pragma once
// The command line both vehicle processes share (`agi firmware`, `agi betaflight`): CONFIG, --pty | --serial,
// --mocap-port, --duration, --start, --stand, --quiet. Each adds its own options to the same app before parsing.
#include <string>
#include <vector>

#include "modules/core/math.hpp"

namespace CLI {
class App;
}

namespace agi {

struct VehicleArgs {
  std::string config;
  std::string pty;
  std::string serial;
  int mocap_port{-1};   ///< -1: the config's
  double duration{0.0};
  std::string start;    ///< "x,y,z,yaw" or empty
  bool stand{false};
  bool quiet{false};
};

/// Adds the shared options to app (serial_help says what --serial expects on this vehicle).
void addVehicleOptions(CLI::App& app, VehicleArgs& a, const std::string& config_help, const std::string& serial_help);
/// Parses args (CLI11 order), requires --pty or --serial. Empty optional-like: -1 to go on, else the exit code.
int parseVehicleArgs(CLI::App& app, const std::vector<std::string>& args, const VehicleArgs& a);
/// The configuration keys both vehicle processes share (their defaults as given in *c):
///   mocap: {port: 45454}                  # UDP port on 127.0.0.1 (0: none)
///   start: {position: [x, y, z], yaw: 0}  # where the vehicle stands
///   progress_period: 2.0                  # [s] between progress lines; 0: none
struct VehicleCommonConfig {
  int mocap_port{45454};
  Vector3 start_position{Vector3::Zero()};
  double start_yaw{0.0};
  double progress_period{2.0};
};
class ParamNode;
void readVehicleCommon(const ParamNode& root, VehicleCommonConfig* c);
/// The command line over the configuration: --mocap-port, --start (parsed by parseVehicleArgs).
void applyVehicleArgs(const VehicleArgs& a, VehicleCommonConfig* c);

/// "x,y,z,yaw" into four finite numbers; false otherwise.
bool parseStart(const std::string& text, double* x, double* y, double* z, double* yaw);
/// The disturbance mass that holds a vehicle on the load cell: its weight 90 % of the rotors' maximum thrust.
double standAddedMass(double collective_thrust_max, double mass);

}  // namespace agi
