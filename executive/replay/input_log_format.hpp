#pragma once
// The input log's record sizes, shared by the recorder and the reader (the format is in input_log.hpp).
// Internal to executive/replay.
#include <cstddef>

#include "executive/replay/input_log.hpp"

namespace agi::input_log {

inline constexpr std::size_t kStateBytes = kStateFieldCount * 8;
inline constexpr std::size_t kImuBytes = 7 * 8;
inline constexpr std::size_t kPoseBytes = 8 * 8;
inline constexpr std::size_t kRotorBytes = 5 * 8;
inline constexpr std::size_t kTaskBytes = 8 + 8 + 1 + 3 * 8 + 8 + 8 + 1 + 1 + 8 + 3 * 8;
inline constexpr std::size_t kTickBytes = 8 + 8 + 4 + 2 * kStateBytes + 1 + kCommandFieldCount * 8;
inline constexpr std::size_t kEndBytes = 16;
inline constexpr std::size_t kRecordHead = 3;  // u8 type, u16 payload size
inline constexpr std::size_t kRecordCrc = 4;   // u32 CRC-32 of head and payload, after the payload

inline std::size_t payloadSize(InputRecordType t) {
  switch (t) {
    case InputRecordType::kState: return kStateBytes;
    case InputRecordType::kImu: return kImuBytes;
    case InputRecordType::kPose: return kPoseBytes;
    case InputRecordType::kRotorSpeeds: return kRotorBytes;
    case InputRecordType::kTask: return kTaskBytes;
    case InputRecordType::kTick: return kTickBytes;
    case InputRecordType::kEnd: return kEndBytes;
  }
  return 0;
}

}  // namespace agi::input_log
