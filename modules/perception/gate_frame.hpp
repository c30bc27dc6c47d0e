#pragma once
// A race gate as the camera sees it: a planar rectangular frame (an opening inside a border), double-sided.
//
// Gate frame G (as in configs/tracks/*.yaml and executive/track.hpp): origin at the centre of the opening, z_G the
// direction of passage (normal of the plane), x_G and y_G span the opening. `rotation` is R_WG (gate-to-world,
// columns x_G, y_G, z_G). The frame covers the points (gx, gy, 0) of G with
//   |gx| <= outer_height / 2 and |gy| <= outer_width / 2, but not |gx| < inner_height / 2 and |gy| < inner_width / 2,
// i.e. four bars, each a planar rectangle. The defaults, a 1.5 m opening in a 2.1 m frame (0.3 m bars), are a
// typical drone-racing gate, not a measured one; configs/tracks/race_uzh_7g.yaml gives 2.4 m openings (its
// TOGT-Planner source) and a caller may render those as the inner size.
// A plain struct, so that perception depends on nothing of the executive: the caller fills it from its track.
#include <cmath>

#include "modules/core/math.hpp"

namespace agi {

struct GateFrame {
  Vector3 centre{Vector3::Zero()};        ///< centre of the opening [m, world]
  Matrix3 rotation{Matrix3::Identity()};  ///< R_WG; column 2 is the normal
  double inner_width{1.5};                ///< opening along y_G [m]
  double inner_height{1.5};               ///< opening along x_G [m]
  double outer_width{2.1};                ///< frame along y_G [m]
  double outer_height{2.1};               ///< frame along x_G [m]

  /// A square frame (inner, outer [m]) with the given orientation.
  static GateFrame square(const Vector3& centre, const Matrix3& rotation, double inner = 1.5, double outer = 2.1) {
    return {centre, rotation, inner, inner, outer, outer};
  }
  /// An upright square frame whose normal points along the heading yaw [rad] in the world xy plane: x_G up,
  /// z_G = (cos yaw, sin yaw, 0), y_G = z_G x x_G.
  static GateFrame upright(const Vector3& centre, double yaw, double inner = 1.5, double outer = 2.1) {
    const Vector3 z(std::cos(yaw), std::sin(yaw), 0.0);
    const Vector3 x = Vector3::UnitZ();
    Matrix3 r;
    r << x, z.cross(x), z;
    return square(centre, r, inner, outer);
  }

  Vector3 normal() const { return rotation.col(2); }
  /// Frame area [m^2]: what a detector sees of a fully visible gate.
  double frameArea() const { return outer_width * outer_height - inner_width * inner_height; }
  /// Sizes positive and finite, inner strictly inside outer, rotation orthonormal and right-handed.
  bool valid() const {
    return centre.allFinite() && rotation.allFinite() &&
           (rotation.transpose() * rotation - Matrix3::Identity()).norm() < 1e-6 && rotation.determinant() > 0.0 &&
           inner_width > 0.0 && inner_height > 0.0 && outer_width > inner_width && outer_height > inner_height &&
           std::isfinite(outer_width) && std::isfinite(outer_height);
  }
};

}  // namespace agi
