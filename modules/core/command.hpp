#pragma once
// Command from the controllers to the bridge. Two kinds, as the paper's low-level interfaces accept:
//  - single-rotor thrusts f_1..f_4 [N] in the rotor order of the quadrotor file;
//  - collective thrust [N] along body z plus body rates [rad/s].
#include <cmath>
#include <cstdint>

#include "modules/core/math.hpp"

namespace agi {

enum class CommandMode : unsigned char { kNone = 0, kRotorThrusts, kCollectiveThrustBodyRates };

struct Command {
  double t{NAN};
  CommandMode mode{CommandMode::kNone};
  Vector4 thrusts{Vector4::Zero()};     ///< single-rotor thrusts [N]       (mode kRotorThrusts)
  double collective_thrust{0.0};        ///< total thrust along body z [N]   (mode kCollectiveThrustBodyRates)
  Vector3 body_rates{Vector3::Zero()};  ///< desired body rates [rad/s]      (mode kCollectiveThrustBodyRates)
  /// Which command this is, for tracing it from the controller to the thrust it causes (the executive stamps the
  /// tick's id before the bridge sends it; 0: not stamped). Not part of what the vehicle is asked to do.
  std::uint64_t id{0};

  static Command rotorThrusts(double time, const Vector4& f) {
    Command c;
    c.t = time;
    c.mode = CommandMode::kRotorThrusts;
    c.thrusts = f;
    return c;
  }
  static Command collectiveThrustBodyRates(double time, double thrust, const Vector3& rates) {
    Command c;
    c.t = time;
    c.mode = CommandMode::kCollectiveThrustBodyRates;
    c.collective_thrust = thrust;
    c.body_rates = rates;
    return c;
  }
  /// Motors off: zero rotor thrusts.
  static Command off(double time) { return rotorThrusts(time, Vector4::Zero()); }

  bool valid() const {
    switch (mode) {
      case CommandMode::kRotorThrusts: return std::isfinite(t) && thrusts.allFinite();
      case CommandMode::kCollectiveThrustBodyRates:
        return std::isfinite(t) && std::isfinite(collective_thrust) && body_rates.allFinite();
      case CommandMode::kNone: return false;
    }
    return false;
  }
};

inline constexpr const char* toString(CommandMode m) {
  switch (m) {
    case CommandMode::kNone: return "none";
    case CommandMode::kRotorThrusts: return "rotor_thrusts";
    case CommandMode::kCollectiveThrustBodyRates: return "collective_thrust_body_rates";
  }
  return "unknown";
}

}  // namespace agi
