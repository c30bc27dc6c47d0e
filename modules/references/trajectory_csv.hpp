#pragma once
// Trajectory CSV of the Agilicious stack (DESIGN.md, "File formats"): one header line, one row per sample,
//   t,p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x,v_y,v_z,w_x,w_y,w_z,a_lin_x,a_lin_y,a_lin_z,a_rot_x,a_rot_y,a_rot_z,
//   u_1,u_2,u_3,u_4,jerk_x,jerk_y,jerk_z,snap_x,snap_y,snap_z
// t [s]; p [m], v [m/s], a_lin [m/s^2], jerk [m/s^3], snap [m/s^4] in the world frame (z up); q body-to-world,
// Hamilton, w first; w [rad/s] body rates and a_rot [rad/s^2] body angular acceleration (body frame); u_1..u_4
// single-rotor thrusts [N] of the vehicle the file was planned for.
//
// Reading matches columns by name, in any order. Unknown columns are ignored with a warning. t and p_x, p_y, p_z
// are required; a vector group (e.g. v_x, v_y, v_z) is either complete or absent. Absent groups are derived:
//   v from p, a_lin from v, jerk from a_lin, snap from jerk: finite differences (3-point, non-uniform grid);
//   q missing: q, w, a_rot by flatness from a_lin, jerk, snap with zero heading (flatness.hpp);
//   w missing (q given): from the quaternion differences; a_rot missing: finite differences of w;
//   u missing: zero (a SampledReference recomputes the feed-forward from its model anyway).
// Each derivation is listed in the returned warnings. Bad input throws ConfigError naming the file, the line, the
// column and what was expected. Writing uses max_digits10 so that write -> read returns the same doubles.
// Set-up only: allocates.
#include <iosfwd>
#include <string>
#include <vector>

#include "modules/core/math.hpp"

namespace agi {

/// A reference row's position components must lie within this distance of the origin [m] (the flight area).
inline constexpr double kMaxReferenceDistance = 1000.0;

/// One row of the CSV, in SI units and the frames above.
struct TrajectoryRow {
  double t{0.0};
  Vector3 p{Vector3::Zero()};
  Quaternion q{Quaternion::Identity()};
  Vector3 v{Vector3::Zero()};
  Vector3 w{Vector3::Zero()};
  Vector3 a{Vector3::Zero()};
  Vector3 alpha{Vector3::Zero()};  ///< a_rot
  Vector4 u{Vector4::Zero()};
  Vector3 j{Vector3::Zero()};
  Vector3 s{Vector3::Zero()};
};

struct TrajectoryTable {
  std::vector<TrajectoryRow> rows;
  std::vector<std::string> warnings;  ///< ignored columns and derived quantities
};

/// The 30 column names in the canonical order.
const std::vector<std::string>& trajectoryCsvColumns();

/// Reads a trajectory file; throws ConfigError (file, line, column, expected) on bad input.
TrajectoryTable readTrajectoryCsv(const std::string& path);
/// Reads from a stream; `name` stands for the file in messages.
TrajectoryTable readTrajectoryCsv(std::istream& in, const std::string& name);

/// Writes the 30 columns with max_digits10 precision; throws ConfigError if the file cannot be written.
void writeTrajectoryCsv(const std::string& path, const std::vector<TrajectoryRow>& rows);
void writeTrajectoryCsv(std::ostream& out, const std::vector<TrajectoryRow>& rows);

}  // namespace agi
