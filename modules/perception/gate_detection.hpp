#pragma once
// What the gate detector reports: a fixed-capacity list of plain values (no pointers, trivially copyable), so that
// `agi perception` can publish it as the payload of an IPC sample as it is.
#include <array>
#include <cstdint>
#include <span>
#include <type_traits>

#include "modules/core/math.hpp"

namespace agi {

/// Image coordinates [px] (image_view.hpp's convention).
struct PixelPoint {
  double u{0.0};
  double v{0.0};
};

struct GateDetection {
  PixelPoint centre;                   ///< centre of the opening [px]: the intersection of the diagonals
  std::array<PixelPoint, 4> corners;   ///< outer corners [px], clockwise on screen from the top-left one
  std::array<double, 3> position{};    ///< gate centre in the camera frame [m]
  std::array<double, 3> normal{};      ///< normal of the frame's plane in the camera frame, towards the camera
  double mean_depth{0.0};              ///< mean camera z of the frame's pixels [m]
  double visible_fraction{0.0};        ///< seen area of the frame / area of a whole frame
  double confidence{0.0};              ///< in [0, 1]: 1 for a whole frame of the expected size, open in the middle
  std::int32_t pixels{0};              ///< pixels of the frame
  std::int32_t gate_index{-1};         ///< index in the expected gates after associate(), else -1
  double association_distance{0.0};    ///< [m] to that gate's centre (world, with the pose prior)
  bool touches_border{false};          ///< the frame reaches the image border (it may be cut off)
  bool opening_blocked{false};         ///< the centre pixel belongs to the same region (not a frame: a blob)

  Vector3 positionCamera() const { return {position[0], position[1], position[2]}; }
  Vector3 normalCamera() const { return {normal[0], normal[1], normal[2]}; }
};

struct GateDetections {
  static constexpr int kCapacity = 16;
  std::array<GateDetection, kCapacity> items{};
  std::int32_t count{0};
  std::int32_t dropped{0};  ///< detections beyond the capacity, not reported (the smallest ones)

  std::span<const GateDetection> view() const { return {items.data(), static_cast<std::size_t>(count)}; }
};

static_assert(std::is_trivially_copyable_v<GateDetections>, "an IPC payload must be trivially copyable");

}  // namespace agi
