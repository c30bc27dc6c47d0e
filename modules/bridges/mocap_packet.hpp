// Motion-capture and truth datagram from the vehicle process to the host (UDP, one packet per pose).
//
// A real flight controller knows no position, so poses do not travel over the serial line: the vehicle process
// (`agi firmware`) sends what a motion-capture system would measure (with the sensor suite's noise and
// latency) and, for judging the flight, the simulator's truth. Pure encode/decode, little-endian, explicit byte
// writes (firmware/protocol/byte_io.hpp), so the layout depends on neither the compiler nor the CPU.
//
// Layout (offset: field), 239 bytes:
//     0: "AGIMOCAP" (8 ASCII bytes)       8: u32 version = 2        12: u64 sequence
//    20: f64 t_vehicle [s]  (the vehicle's simulated time at which the pose was measured)
//    28: i64 sent_ns [ns]   (CLOCK_MONOTONIC of the sender when the datagram left)
//    36: f64 measured p[3] [m], world frame        60: f64 measured q (w, x, y, z), body -> world
//    92: f64 truth p[3] [m]                        116: f64 truth q (w, x, y, z)
//   148: f64 truth v[3] [m/s], world frame          172: f64 truth w[3] [rad/s], body frame
//   196: f64 truth_t [s]   (the vehicle's simulated time of the truth: when the datagram was sent)
//   204: f64 truth f[4] [N] (the rotor thrusts at truth_t, the quadrotor file's rotor order: what a load cell
//        would read; the host identifies the command-to-thrust latency of its path from them)
//   236: u8 flags (bit 0: measured pose valid)     237: u16 CRC-16/ARC over bytes 0..236, little-endian
//
// The truth is the state at the moment of sending, not at the pose's measurement time: the host judges its
// estimate at its tick, which is close to the sending moment; a truth the mocap latency old would have to be
// extrapolated over that latency and its error would be counted against the estimator.
// Version 1 (199 bytes) carried the truth at t_vehicle and no truth_t; it is refused (kOldVersion), since
// both ends are the same `agi` binary and a mix means a stale build on one side.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace agi::bridges {

inline constexpr std::size_t kMocapPacketSize = 239;
inline constexpr std::uint32_t kMocapPacketVersion = 2;
inline constexpr std::array<char, 8> kMocapPacketMagic{'A', 'G', 'I', 'M', 'O', 'C', 'A', 'P'};
inline constexpr std::uint8_t kMocapFlagMeasuredValid = 0x01;
inline constexpr std::uint16_t kMocapDefaultPort = 45454;

struct MocapPacket {
  std::uint64_t sequence = 0;
  double t_vehicle = 0.0;     // [s]
  std::int64_t sent_ns = 0;   // [ns] CLOCK_MONOTONIC of the sender
  std::array<double, 3> measured_p{};
  std::array<double, 4> measured_q{1.0, 0.0, 0.0, 0.0};  // w, x, y, z
  std::array<double, 3> truth_p{};
  std::array<double, 4> truth_q{1.0, 0.0, 0.0, 0.0};     // w, x, y, z
  std::array<double, 3> truth_v{};
  std::array<double, 3> truth_w{};
  double truth_t = 0.0;       // [s] the vehicle's time of truth_* (when the datagram was sent)
  std::array<double, 4> truth_f{};  // [N] rotor thrusts at truth_t
  std::uint8_t flags = 0;

  [[nodiscard]] bool measured_valid() const noexcept { return (flags & kMocapFlagMeasuredValid) != 0; }
};

enum class MocapDecodeStatus : std::uint8_t {
  kOk,
  kShort,       // fewer than kMocapPacketSize bytes (or than the 12 bytes of magic and version)
  kBadMagic,    // does not start with "AGIMOCAP"
  kOldVersion,  // version 1: truth at the pose's time, no truth_t (a vehicle process from an older build)
  kBadVersion,  // a version this decoder does not read
  kBadCrc,      // CRC-16/ARC mismatch
};

[[nodiscard]] const char* to_string(MocapDecodeStatus status) noexcept;

// Writes exactly kMocapPacketSize bytes; returns false (and writes nothing) when `out` is shorter.
[[nodiscard]] bool encode_mocap_packet(const MocapPacket& packet, std::span<std::uint8_t> out) noexcept;

// Reads the first kMocapPacketSize bytes of `in` (longer input is accepted: a datagram may be padded).
// `out` is written only when the status is kOk.
[[nodiscard]] MocapDecodeStatus decode_mocap_packet(std::span<const std::uint8_t> in, MocapPacket& out) noexcept;

}  // namespace agi::bridges
