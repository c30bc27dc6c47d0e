// The motion-capture datagram: size, byte positions against the documented layout, round trip, every refusal.
#include "modules/bridges/mocap_packet.hpp"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>

#include "firmware/protocol/crc.hpp"

namespace agi::bridges {
namespace {

MocapPacket sample() {
  MocapPacket p;
  p.sequence = 0x0102030405060708ULL;
  p.t_vehicle = 12.345;
  p.sent_ns = -42;
  p.measured_p = {1.0, -2.0, 3.5};
  p.measured_q = {0.5, 0.5, -0.5, 0.5};
  p.truth_p = {1.01, -2.02, 3.49};
  p.truth_q = {1.0, 0.0, 0.0, 0.0};
  p.truth_v = {0.1, 0.2, -0.3};
  p.truth_w = {-1.0, 2.0, 3.0};
  p.truth_t = 12.350;
  p.truth_f = {1.5, 2.5, 3.5, 4.5};
  p.flags = kMocapFlagMeasuredValid;
  return p;
}

std::uint64_t le_u64(const std::array<std::uint8_t, kMocapPacketSize>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) {
    v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  }
  return v;
}

TEST(MocapPacket, SizeIsTheSumOfTheFields) {
  EXPECT_EQ(kMocapPacketSize, 8U + 4U + 8U + 8U + 8U + 24U + 32U + 24U + 32U + 24U + 24U + 8U + 32U + 1U + 2U);
}

TEST(MocapPacket, FieldsSitAtTheDocumentedLittleEndianOffsets) {
  std::array<std::uint8_t, kMocapPacketSize> b{};
  ASSERT_TRUE(encode_mocap_packet(sample(), b));
  EXPECT_EQ(0, std::memcmp(b.data(), "AGIMOCAP", 8));
  EXPECT_EQ(b[8], 2);
  EXPECT_EQ(b[9], 0);
  EXPECT_EQ(b[12], 0x08);  // sequence, least significant byte first
  EXPECT_EQ(b[19], 0x01);
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 20)), 12.345);
  EXPECT_EQ(static_cast<std::int64_t>(le_u64(b, 28)), -42);
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 36 + 16)), 3.5);    // measured p z
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 60 + 16)), -0.5);   // measured q y
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 92)), 1.01);        // truth p x
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 116)), 1.0);        // truth q w
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 148 + 16)), -0.3);  // truth v z
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 172 + 8)), 2.0);    // truth w y
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 196)), 12.350);    // truth_t
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 204)), 1.5);       // truth f[0]
  EXPECT_EQ(std::bit_cast<double>(le_u64(b, 228)), 4.5);       // truth f[3]
  EXPECT_EQ(b[236], kMocapFlagMeasuredValid);
  const std::uint16_t crc = agi::firmware::protocol::crc16_arc(std::span<const std::uint8_t>(b.data(), 237));
  EXPECT_EQ(b[237], crc & 0xFF);
  EXPECT_EQ(b[238], crc >> 8);
}

TEST(MocapPacket, RoundTripGivesBackEveryField) {
  std::array<std::uint8_t, kMocapPacketSize> b{};
  const MocapPacket in = sample();
  ASSERT_TRUE(encode_mocap_packet(in, b));
  MocapPacket out;
  ASSERT_EQ(decode_mocap_packet(b, out), MocapDecodeStatus::kOk);
  EXPECT_EQ(out.sequence, in.sequence);
  EXPECT_EQ(out.t_vehicle, in.t_vehicle);
  EXPECT_EQ(out.sent_ns, in.sent_ns);
  EXPECT_EQ(out.measured_p, in.measured_p);
  EXPECT_EQ(out.measured_q, in.measured_q);
  EXPECT_EQ(out.truth_p, in.truth_p);
  EXPECT_EQ(out.truth_q, in.truth_q);
  EXPECT_EQ(out.truth_v, in.truth_v);
  EXPECT_EQ(out.truth_w, in.truth_w);
  EXPECT_EQ(out.truth_t, in.truth_t);
  EXPECT_EQ(out.truth_f, in.truth_f);
  EXPECT_TRUE(out.measured_valid());
}

TEST(MocapPacket, ShortBufferIsRefusedOnEncodeAndDecode) {
  std::array<std::uint8_t, kMocapPacketSize - 1> small{};
  EXPECT_FALSE(encode_mocap_packet(sample(), small));
  std::array<std::uint8_t, kMocapPacketSize> whole{};
  ASSERT_TRUE(encode_mocap_packet(sample(), whole));
  MocapPacket out;
  // A good start cut one byte short: magic and version read, the rest is missing.
  EXPECT_EQ(decode_mocap_packet(std::span<const std::uint8_t>(whole.data(), kMocapPacketSize - 1), out),
            MocapDecodeStatus::kShort);
}

TEST(MocapPacket, BadMagicVersionAndCrcAreEachReported) {
  std::array<std::uint8_t, kMocapPacketSize> good{};
  ASSERT_TRUE(encode_mocap_packet(sample(), good));
  MocapPacket out;
  auto b = good;
  b[0] = 'X';
  EXPECT_EQ(decode_mocap_packet(b, out), MocapDecodeStatus::kBadMagic);
  b = good;
  b[8] = 3;
  EXPECT_EQ(decode_mocap_packet(b, out), MocapDecodeStatus::kBadVersion);
  b = good;
  b[100] ^= 0x10U;
  EXPECT_EQ(decode_mocap_packet(b, out), MocapDecodeStatus::kBadCrc);
  b = good;
  b[238] ^= 0x01U;
  EXPECT_EQ(decode_mocap_packet(b, out), MocapDecodeStatus::kBadCrc);
}

// A version-1 datagram (199 bytes, truth at the pose's time) is named as the old version, not as short or bad.
TEST(MocapPacket, AVersionOneDatagramIsRefusedAsTheOldVersion) {
  std::array<std::uint8_t, 199> v1{};
  std::memcpy(v1.data(), "AGIMOCAP", 8);
  v1[8] = 1;
  const std::uint16_t crc = agi::firmware::protocol::crc16_arc(std::span<const std::uint8_t>(v1.data(), 197));
  v1[197] = static_cast<std::uint8_t>(crc & 0xFF);
  v1[198] = static_cast<std::uint8_t>(crc >> 8);
  MocapPacket out;
  EXPECT_EQ(decode_mocap_packet(v1, out), MocapDecodeStatus::kOldVersion);
  EXPECT_NE(std::string(to_string(MocapDecodeStatus::kOldVersion)).find("version 1"), std::string::npos);
  std::array<std::uint8_t, 11> too_short{};  // not even magic and version
  EXPECT_EQ(decode_mocap_packet(too_short, out), MocapDecodeStatus::kShort);
}

TEST(MocapPacket, DecodeLeavesTheOutputUntouchedOnError) {
  std::array<std::uint8_t, kMocapPacketSize> b{};
  ASSERT_TRUE(encode_mocap_packet(sample(), b));
  b[50] ^= 0xFFU;
  MocapPacket out;
  out.sequence = 7;
  EXPECT_NE(decode_mocap_packet(b, out), MocapDecodeStatus::kOk);
  EXPECT_EQ(out.sequence, 7U);
}

}  // namespace
}  // namespace agi::bridges
