#pragma once
// A non-owning view of an image in caller memory: `height` rows of `width` pixels of type T, row r starting
// `stride_bytes * r` bytes after `data`. The camera frame of the IPC layer hands its payload pointer over as such a
// view, so that the renderer writes into and the detector reads from shared memory without a copy; nothing here
// allocates or owns the pixels.
//
// Pixel convention (OpenCV's): pixel (u, v) is column u, row v; its centre is at image coordinates (u, v), u to
// the right and v down; the image spans [-0.5, width - 0.5] x [-0.5, height - 0.5].
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace agi {

template <class T>
struct ImageView {
  T* data{nullptr};
  int width{0};
  int height{0};
  std::ptrdiff_t stride_bytes{0};  ///< bytes from one row to the next (>= width * sizeof(T))

  /// A view of a packed buffer (stride = width pixels).
  static ImageView packed(T* pixels, int w, int h) {
    return {pixels, w, h, static_cast<std::ptrdiff_t>(w) * static_cast<std::ptrdiff_t>(sizeof(T))};
  }

  T* row(int v) const {
    using Byte = std::conditional_t<std::is_const_v<T>, const std::byte, std::byte>;
    return reinterpret_cast<T*>(reinterpret_cast<Byte*>(data) + stride_bytes * v);
  }
  T& at(int u, int v) const { return row(v)[u]; }

  /// Data present, positive size, rows at least `width` pixels apart and aligned for T.
  bool valid() const {
    return data != nullptr && width > 0 && height > 0 &&
           stride_bytes >= static_cast<std::ptrdiff_t>(width) * static_cast<std::ptrdiff_t>(sizeof(T)) &&
           stride_bytes % static_cast<std::ptrdiff_t>(alignof(T)) == 0 &&
           reinterpret_cast<std::uintptr_t>(data) % alignof(T) == 0;
  }

  /// The same pixels, read-only.
  template <class U = T>
    requires(std::is_same_v<U, T> && !std::is_const_v<U>)
  operator ImageView<const U>() const {  // NOLINT(google-explicit-constructor): T* -> const T* is safe
    return {data, width, height, stride_bytes};
  }
};

/// Depth image: camera z [m] per pixel (REP 118's 32FC1 convention: +inf where nothing is in range).
using DepthImage = ImageView<float>;
using ConstDepthImage = ImageView<const float>;
/// Depth image in integer millimetres, 0 where nothing is in range (the Z16 format of RealSense depth cameras):
/// half the bytes of float depth, so that a 1920 x 1080 frame (4,147,200 B) fits a 4 MiB IPC chunk.
using Depth16Image = ImageView<std::uint16_t>;
using ConstDepth16Image = ImageView<const std::uint16_t>;
/// Grey image: 8-bit intensity.
using GreyImage = ImageView<std::uint8_t>;
using ConstGreyImage = ImageView<const std::uint8_t>;

}  // namespace agi
