#pragma once
// RouDi's memory for our topics: which mempools (chunk payload size, chunk count) the payload segment holds.
//
// iceoryx hands every loan() a chunk from the first mempool whose chunk payload size is >= the sample's size (our
// messages need no user header and are 8-byte aligned, so a pool of payload size S takes samples of up to S
// bytes; verified: a 4 198 400 B pool took a 4 198 400 B loan and refused 4 198 401 B). A pool that runs dry makes
// loan() fail (counted by Publisher, never a block); a sample larger than every pool is an iceoryx SEVERE error.
// iceoryx's built-in configuration (no TOML) ends with ten 4 MiB chunks: a CameraFrame (4 MiB + 4 KiB) fits none.
//
// Sizing one pool: chunks >= sum over the topics whose samples fall into it of
//     publishers x (history + loans in flight) + subscribers x (queue capacity + samples held),
// plus margin for a restart (a killed process's chunks return only when RouDi has cleaned it up, 1.5 s later).
// The table in memory_config.cpp gives each pool's reckoning; configs/iceoryx/roudi.toml is the same table in
// iceoryx's TOML format (a test keeps them equal: `agi roudi --print-config` writes it).
#include <cstdint>
#include <string>
#include <vector>

namespace agi::ipc {

struct MemPoolSpec {
  std::uint32_t chunk_payload_bytes{0};
  std::uint32_t chunk_count{0};
  std::string serves;  ///< which messages fall into it and how the count was reckoned (comment in the TOML)
};

/// Our pools, ascending by chunk size (the built-in configuration of `agi roudi` and ScopedRouDi).
const std::vector<MemPoolSpec>& agiMemPools();

/// Bytes of shared memory the pools' chunks take (payload + iceoryx's 40-byte chunk header each).
std::uint64_t poolBytes(const std::vector<MemPoolSpec>& pools);

/// The pools as an iceoryx 2.0 RouDi configuration file ([general] version = 1, one [[segment]], one
/// [[segment.mempool]] per pool), with a comment per pool.
std::string toRouDiToml(const std::vector<MemPoolSpec>& pools);

/// Reads an iceoryx RouDi TOML file with iceoryx's own parser (libiceoryx_posh_config) and returns its pools
/// (`serves` empty). The file must have exactly one segment. False, with `error` naming the file and iceoryx's
/// parse error, when it cannot.
bool readRouDiToml(const std::string& path, std::vector<MemPoolSpec>* pools, std::string* error);

/// The pool a sample of `bytes` is taken from, or nullptr when it fits none.
const MemPoolSpec* poolFor(const std::vector<MemPoolSpec>& pools, std::uint64_t bytes);

}  // namespace agi::ipc
