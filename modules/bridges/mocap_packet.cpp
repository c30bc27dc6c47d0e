// Motion-capture datagram codec: see mocap_packet.hpp for the layout.
#include "modules/bridges/mocap_packet.hpp"

#include <bit>

#include "firmware/protocol/byte_io.hpp"
#include "firmware/protocol/crc.hpp"

namespace agi::bridges {
namespace {

namespace bio = agi::firmware::protocol::byte_io;

constexpr std::size_t kOffVersion = 8;
constexpr std::size_t kOffSequence = 12;
constexpr std::size_t kOffTime = 20;
constexpr std::size_t kOffSent = 28;
constexpr std::size_t kOffMeasuredP = 36;
constexpr std::size_t kOffMeasuredQ = 60;
constexpr std::size_t kOffTruthP = 92;
constexpr std::size_t kOffTruthQ = 116;
constexpr std::size_t kOffTruthV = 148;
constexpr std::size_t kOffTruthW = 172;
constexpr std::size_t kOffTruthT = 196;
constexpr std::size_t kOffTruthF = 204;
constexpr std::size_t kOffFlags = 236;
constexpr std::size_t kOffCrc = 237;
static_assert(kOffCrc + 2 == kMocapPacketSize);

void put_f64(std::span<std::uint8_t> out, std::size_t at, double v) noexcept {
  bio::put_u64(out, at, std::bit_cast<std::uint64_t>(v));
}

double get_f64(std::span<const std::uint8_t> in, std::size_t at) noexcept {
  return std::bit_cast<double>(bio::get_u64(in, at));
}

template <std::size_t N>
void put_array(std::span<std::uint8_t> out, std::size_t at, const std::array<double, N>& v) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    put_f64(out, at + 8 * i, v[i]);
  }
}

template <std::size_t N>
void get_array(std::span<const std::uint8_t> in, std::size_t at, std::array<double, N>& v) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    v[i] = get_f64(in, at + 8 * i);
  }
}

}  // namespace

const char* to_string(MocapDecodeStatus status) noexcept {
  switch (status) {
    case MocapDecodeStatus::kOk: return "ok";
    case MocapDecodeStatus::kShort: return "short packet";
    case MocapDecodeStatus::kBadMagic: return "bad magic";
    case MocapDecodeStatus::kOldVersion: return "version 1 (no truth_t): the vehicle process is an older build";
    case MocapDecodeStatus::kBadVersion: return "unknown version";
    case MocapDecodeStatus::kBadCrc: return "CRC mismatch";
  }
  return "unknown";
}

bool encode_mocap_packet(const MocapPacket& packet, std::span<std::uint8_t> out) noexcept {
  if (out.size() < kMocapPacketSize) {
    return false;
  }
  for (std::size_t i = 0; i < kMocapPacketMagic.size(); ++i) {
    out[i] = static_cast<std::uint8_t>(kMocapPacketMagic[i]);
  }
  bio::put_u32(out, kOffVersion, kMocapPacketVersion);
  bio::put_u64(out, kOffSequence, packet.sequence);
  put_f64(out, kOffTime, packet.t_vehicle);
  bio::put_i64(out, kOffSent, packet.sent_ns);
  put_array(out, kOffMeasuredP, packet.measured_p);
  put_array(out, kOffMeasuredQ, packet.measured_q);
  put_array(out, kOffTruthP, packet.truth_p);
  put_array(out, kOffTruthQ, packet.truth_q);
  put_array(out, kOffTruthV, packet.truth_v);
  put_array(out, kOffTruthW, packet.truth_w);
  put_f64(out, kOffTruthT, packet.truth_t);
  put_array(out, kOffTruthF, packet.truth_f);
  bio::put_u8(out, kOffFlags, packet.flags);
  const std::uint16_t crc = agi::firmware::protocol::crc16_arc(out.first(kOffCrc));
  bio::put_u16(out, kOffCrc, crc);
  return true;
}

MocapDecodeStatus decode_mocap_packet(std::span<const std::uint8_t> in, MocapPacket& out) noexcept {
  // Magic and version first, so that a shorter datagram of another version is named as such, not as short.
  if (in.size() < kOffSequence) {
    return MocapDecodeStatus::kShort;
  }
  for (std::size_t i = 0; i < kMocapPacketMagic.size(); ++i) {
    if (in[i] != static_cast<std::uint8_t>(kMocapPacketMagic[i])) {
      return MocapDecodeStatus::kBadMagic;
    }
  }
  const std::uint32_t version = bio::get_u32(in, kOffVersion);
  if (version == 1) {
    return MocapDecodeStatus::kOldVersion;
  }
  if (version != kMocapPacketVersion) {
    return MocapDecodeStatus::kBadVersion;
  }
  if (in.size() < kMocapPacketSize) {
    return MocapDecodeStatus::kShort;
  }
  if (agi::firmware::protocol::crc16_arc(in.first(kOffCrc)) != bio::get_u16(in, kOffCrc)) {
    return MocapDecodeStatus::kBadCrc;
  }
  MocapPacket p;
  p.sequence = bio::get_u64(in, kOffSequence);
  p.t_vehicle = get_f64(in, kOffTime);
  p.sent_ns = bio::get_i64(in, kOffSent);
  get_array(in, kOffMeasuredP, p.measured_p);
  get_array(in, kOffMeasuredQ, p.measured_q);
  get_array(in, kOffTruthP, p.truth_p);
  get_array(in, kOffTruthQ, p.truth_q);
  get_array(in, kOffTruthV, p.truth_v);
  get_array(in, kOffTruthW, p.truth_w);
  p.truth_t = get_f64(in, kOffTruthT);
  get_array(in, kOffTruthF, p.truth_f);
  p.flags = bio::get_u8(in, kOffFlags);
  out = p;
  return MocapDecodeStatus::kOk;
}

}  // namespace agi::bridges
