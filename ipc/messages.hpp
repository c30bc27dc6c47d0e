#pragma once
// The messages of the ipc topics (topics.hpp says who publishes which). Each is a fixed-size, trivially copyable
// struct laid out in shared memory as declared (message_header.hpp, IpcMessage): no pointers, no Eigen types (their
// alignment and layout are not a contract), no std::string. Vectors are std::array<double, N>.
//
// Units and frames are those of modules/core (DESIGN.md "Conventions"): SI, world frame z up, body frame x forward
// z along the thrust, Hamilton body-to-world quaternions written w, x, y, z. Times: `t` fields are seconds on the
// executive's clock (the in-process types' stamps); header stamps are CLOCK_MONOTONIC nanoseconds.
// Conversions to and from the in-process types are in convert.hpp.
//
// Sizes (checked by static_assert below and by tests against configs/iceoryx/roudi.toml): every message but
// CameraFrame fits a 4 KiB chunk; CameraFrame is its 4 MiB payload plus a 4 KiB header page.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "ipc/message_header.hpp"

namespace agi::ipc {

using Vec2 = std::array<double, 2>;
using Vec3 = std::array<double, 3>;
using Vec4 = std::array<double, 4>;
/// Quaternion w, x, y, z (Hamilton, body-to-world unless the field says otherwise).
using QuatWxyz = std::array<double, 4>;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr QuatWxyz kIdentityQuat{1.0, 0.0, 0.0, 0.0};

/// An estimate of the quadrotor state (a state estimator's output, e.g. `agi estimator` -> executive).
struct StateEstimate {
  static constexpr std::uint32_t kTypeId = makeTypeId('S', 'T', 'E', 1);
  static constexpr std::size_t kMaxCovariance = 24;

  MessageHeader header;
  double t{kNaN};          ///< time of the estimate on the executive's clock [s]
  Vec3 p{};                ///< position [m], world
  QuatWxyz q{kIdentityQuat};
  Vec3 v{};                ///< velocity [m/s], world
  Vec3 w{};                ///< body rates [rad/s], body
  Vec3 a{};                ///< linear acceleration [m/s^2], world
  Vec3 bw{};               ///< gyro bias [rad/s], body
  Vec3 ba{};               ///< accelerometer bias [m/s^2], body
  Vec3 fd{};               ///< disturbance force [N], world
  std::uint32_t status{0};           ///< agi::Status of the estimator's step (0 = ok)
  std::uint32_t covariance_size{0};  ///< entries used in covariance_diagonal; 0: no covariance
  /// Variances of the estimator's error state, in its own order (e.g. the IMU EKF: p, v, theta, b_a, b_w) [SI^2].
  std::array<double, kMaxCovariance> covariance_diagonal{};
};

/// One IMU reading (agi::ImuSample): specific force and body rates, body frame.
struct ImuReading {
  double t{kNaN};  ///< measurement time on the executive's clock [s]
  Vec3 acc{};      ///< [m/s^2]
  Vec3 gyro{};     ///< [rad/s]
};

/// The IMU readings since the previous batch, oldest first (a 1 kHz IMU under a 500 Hz loop: 2 per batch).
struct ImuBatch {
  static constexpr std::uint32_t kTypeId = makeTypeId('I', 'M', 'U', 1);
  static constexpr std::size_t kCapacity = 32;

  MessageHeader header;
  std::uint32_t count{0};    ///< readings used in `readings`
  std::uint32_t overflow{0}; ///< readings the producer could not fit into this batch (lost; it should publish more often)
  std::array<ImuReading, kCapacity> readings{};

  /// Appends a reading; false (and overflow + 1) when the batch is full.
  bool push(const ImuReading& r) noexcept {
    if (count >= kCapacity) {
      ++overflow;
      return false;
    }
    readings[count++] = r;
    return true;
  }
};

/// A pose measurement (agi::Pose): motion capture or an external VIO.
struct PoseSample {
  static constexpr std::uint32_t kTypeId = makeTypeId('P', 'O', 'S', 1);

  MessageHeader header;
  double t{kNaN};  ///< measurement time on the executive's clock [s]
  Vec3 p{};        ///< position [m], world
  QuatWxyz q{kIdentityQuat};
};

/// Rotor speeds as the ESCs report them (agi::RotorSpeedSample), rotor order of the quadrotor file.
struct RotorSpeeds {
  static constexpr std::uint32_t kTypeId = makeTypeId('R', 'P', 'M', 1);

  MessageHeader header;
  double t{kNaN};    ///< measurement time [s]
  Vec4 speeds{};     ///< mechanical [rad/s]
};

/// A control command (agi::Command): single-rotor thrusts, or collective thrust plus body rates.
struct CommandMsg {
  static constexpr std::uint32_t kTypeId = makeTypeId('C', 'M', 'D', 1);

  MessageHeader header;
  double t{kNaN};
  std::uint32_t mode{0};          ///< agi::CommandMode: 0 none, 1 rotor thrusts, 2 collective thrust + body rates
  std::uint32_t reserved{0};
  Vec4 thrusts{};                 ///< single-rotor thrusts [N] (mode 1)
  double collective_thrust{0.0};  ///< along body z [N] (mode 2)
  Vec3 body_rates{};              ///< [rad/s] (mode 2)
};

/// What one executive tick did, for monitors and loggers outside the loop. Enumerations are the executive's
/// (PilotState, PipelineId, GuardTrip) as integers: ipc does not include the executive.
struct Telemetry {
  static constexpr std::uint32_t kTypeId = makeTypeId('T', 'L', 'M', 1);

  MessageHeader header;
  std::uint64_t tick{0};
  double t{kNaN};                 ///< executive time of the tick [s]
  std::uint8_t pilot_state{0};
  std::uint8_t pipeline{0};       ///< 0 primary, 1 backup
  std::uint8_t guard{0};          ///< 0 none, else the guard's trip reason
  std::uint8_t crashed{0};
  std::uint32_t overruns{0};      ///< loop overruns so far
  Vec3 truth_p{};                 ///< simulator truth (NaN on hardware) [m], world
  QuatWxyz truth_q{kIdentityQuat};
  Vec3 truth_v{};
  Vec3 estimate_p{};              ///< the flying pipeline's estimate [m], world
  QuatWxyz estimate_q{kIdentityQuat};
  Vec3 estimate_v{};
  Vec3 reference_p{};             ///< the reference's desired position and velocity
  Vec3 reference_v{};
  std::uint32_t command_mode{0};  ///< as CommandMsg
  std::uint32_t reserved{0};
  Vec4 command_thrusts{};
  double command_collective_thrust{0.0};
  Vec3 command_body_rates{};
  Vec4 rotor_speeds{};            ///< [rad/s]
  double tick_compute_us{0.0};    ///< compute time of the tick [us]
};

enum class ImageEncoding : std::uint32_t {
  kNone = 0,
  kGrey8 = 1,     ///< 8-bit intensity
  kDepth16 = 2,   ///< uint16 depth along the optical axis [mm], 0: no return
  kDepth32f = 3,  ///< float depth along the optical axis [m], +inf (or NaN): no return
};

constexpr std::uint32_t bytesPerPixel(ImageEncoding e) {
  switch (e) {
    case ImageEncoding::kGrey8: return 1;
    case ImageEncoding::kDepth16: return 2;
    case ImageEncoding::kDepth32f: return 4;
    case ImageEncoding::kNone: return 0;
  }
  return 0;
}

constexpr const char* toString(ImageEncoding e) {
  switch (e) {
    case ImageEncoding::kGrey8: return "grey8";
    case ImageEncoding::kDepth16: return "depth16";
    case ImageEncoding::kDepth32f: return "depth32f";
    case ImageEncoding::kNone: return "none";
  }
  return "unknown";
}

/// One camera image with the pose and pinhole intrinsics it was taken with (`agi camera` -> `agi perception`).
/// Camera frame: x right, y down, z along the optical axis (the pinhole convention); pixel (u, v) = (column, row)
/// with u = fx x/z + cx, v = fy y/z + cy. Rows are packed top to bottom, `step` bytes apart.
/// The payload has no initializer: a loan() default-constructs the header fields and leaves the 4 MiB alone;
/// the producer writes payload_bytes of it. Take it with Subscriber::takeNewestView (a copy is 4 MiB).
struct CameraFrame {
  static constexpr std::uint32_t kTypeId = makeTypeId('C', 'A', 'M', 1);
  static constexpr std::size_t kMaxPayloadBytes = 4 * 1024 * 1024;
  static constexpr std::size_t kHeaderBytes = 4096;  ///< fields + padding: the payload starts 4 KiB into the sample
  static constexpr std::size_t kFieldBytes = 160;    ///< bytes of the fields before `padding` (checked below)

  MessageHeader header;
  std::uint64_t frame_id{0};     ///< counts frames of one camera from 1
  double t{kNaN};                ///< capture time on the executive's clock [s]
  std::uint32_t width{0};        ///< [px]
  std::uint32_t height{0};       ///< [px]
  ImageEncoding encoding{ImageEncoding::kNone};
  std::uint32_t step{0};         ///< bytes per row
  std::uint32_t payload_bytes{0};///< bytes of `data` in use: step * height
  std::uint32_t reserved{0};
  double fx{0.0}, fy{0.0}, cx{0.0}, cy{0.0};  ///< pinhole intrinsics [px]
  Vec3 camera_p{};               ///< camera position at capture [m], world
  QuatWxyz camera_q{kIdentityQuat};  ///< camera-to-world rotation at capture
  std::uint8_t padding[kHeaderBytes - kFieldBytes];
  std::uint8_t data[kMaxPayloadBytes];

  /// Sets width, height, encoding, step and payload_bytes (tightly packed rows); false when the image does not
  /// fit the payload (nothing changed).
  bool setImage(std::uint32_t w, std::uint32_t h, ImageEncoding e) noexcept {
    const std::uint64_t row = static_cast<std::uint64_t>(w) * bytesPerPixel(e);
    if (e == ImageEncoding::kNone || w == 0 || h == 0 || row * h > kMaxPayloadBytes) return false;
    width = w;
    height = h;
    encoding = e;
    step = static_cast<std::uint32_t>(row);
    payload_bytes = static_cast<std::uint32_t>(row * h);
    return true;
  }
};

/// A gate found in a camera frame.
struct Detection {
  std::int32_t gate_index{-1};   ///< index in the track's gate list; -1: not identified
  std::uint32_t reserved{0};
  double confidence{0.0};        ///< [0, 1]
  Vec2 centre_px{};              ///< gate centre in the image (u, v) [px]
  /// Gate corners (u, v) [px]: top-left, top-right, bottom-right, bottom-left as seen in the image.
  std::array<Vec2, 4> corners_px{};
  Vec3 position_camera{};        ///< gate centre relative to the camera, camera frame [m] (NaN: no range)
};

/// The gates found in one camera frame (`agi perception` -> executive).
struct DetectionList {
  static constexpr std::uint32_t kTypeId = makeTypeId('D', 'E', 'T', 1);
  static constexpr std::size_t kCapacity = 16;

  MessageHeader header;
  std::uint64_t frame_id{0};  ///< CameraFrame::frame_id they were found in
  double t{kNaN};             ///< that frame's capture time [s]
  std::uint32_t count{0};     ///< detections used
  std::uint32_t reserved{0};
  std::array<Detection, kCapacity> detections{};

  bool push(const Detection& d) noexcept {
    if (count >= kCapacity) return false;
    detections[count++] = d;
    return true;
  }
};

static_assert(IpcMessage<StateEstimate> && IpcMessage<ImuBatch> && IpcMessage<PoseSample> &&
              IpcMessage<RotorSpeeds> && IpcMessage<CommandMsg> && IpcMessage<Telemetry> &&
              IpcMessage<CameraFrame> && IpcMessage<DetectionList>);
static_assert(sizeof(StateEstimate) <= 512 && sizeof(PoseSample) <= 128 && sizeof(RotorSpeeds) <= 128 &&
              sizeof(CommandMsg) <= 128 && sizeof(ImuBatch) <= 2048 && sizeof(Telemetry) <= 512 &&
              sizeof(DetectionList) <= 4096);
static_assert(offsetof(CameraFrame, padding) == CameraFrame::kFieldBytes);
static_assert(offsetof(CameraFrame, data) == CameraFrame::kHeaderBytes);
static_assert(sizeof(CameraFrame) == CameraFrame::kHeaderBytes + CameraFrame::kMaxPayloadBytes);

}  // namespace agi::ipc
