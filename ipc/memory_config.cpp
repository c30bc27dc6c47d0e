#include "ipc/memory_config.hpp"

#include <filesystem>
#include <sstream>

#include "iceoryx_posh/iceoryx_posh_config.hpp"
#include "iceoryx_posh/roudi/roudi_config_toml_file_provider.hpp"

namespace agi::ipc {
namespace {

constexpr std::uint32_t kKiB = 1024;
constexpr std::uint32_t kMiB = 1024 * 1024;
constexpr std::uint64_t kChunkHeaderBytes = 40;  // iceoryx 2.0 ChunkHeader (ChunkSize = payload + 40, as RouDi logs)

}  // namespace

const std::vector<MemPoolSpec>& agiMemPools() {
  // Reckoning per topic: publishers x (history 1 + loans in flight 1) + subscribers x (queue + 1 held), defaults of
  // PublisherOptions / SubscriberOptions unless said; the counts leave room for tests and a restart.
  static const std::vector<MemPoolSpec> kPools = {
      {128, 512,
       "PoseSample 96 B, RotorSpeeds 72 B, CommandMsg 112 B: 3 topics x (1 publisher x 2 + 2 subscribers x (4 + 1)) "
       "= 36"},
      {512, 512,
       "StateEstimate 440 B, Telemetry 432 B, ipc-bench 256 B: state_estimate 1 x 2 + 2 x 5 = 12; telemetry 1 x 2 + "
       "4 monitors x (16 + 1) = 70; bench 1 + 5 = 6"},
      {2 * kKiB, 256,
       "ImuBatch 1832 B, DetectionList 1984 B: imu 1 x 2 + 2 x (16 + 1) = 36; detections 1 x 2 + 2 x 5 = 12"},
      {64 * kKiB, 32, "ipc-bench 64 KiB: 1 publisher x 1 + 1 subscriber x (4 + 1) = 6"},
      {1 * kMiB, 16, "ipc-bench 1 MiB: 6"},
      {4 * kMiB + 4 * kKiB, 32,
       "CameraFrame 4 MiB + 4 KiB, ipc-bench 4 MiB: camera 1 publisher x (1 + 2) + 2 subscribers x (4 + 1) = 13; "
       "bench 6; a restarted camera's chunks until RouDi reclaims them 6: 25"},
  };
  return kPools;
}

std::uint64_t poolBytes(const std::vector<MemPoolSpec>& pools) {
  std::uint64_t total = 0;
  for (const MemPoolSpec& p : pools) total += (p.chunk_payload_bytes + kChunkHeaderBytes) * p.chunk_count;
  return total;
}

std::string toRouDiToml(const std::vector<MemPoolSpec>& pools) {
  std::ostringstream out;
  out << "# iceoryx 2.0 RouDi configuration for the agi flight stack: `agi roudi --config configs/iceoryx/roudi.toml`.\n"
         "# Written by `agi roudi --print-config` from ipc/memory_config.cpp (agiMemPools); edit both together\n"
         "# (tests/ipc checks that they agree). How to size a pool: ipc/README.md, \"Sizing RouDi's memory\".\n"
         "# Chunk payload sizes ascend; a sample takes a chunk from the first pool it fits. Shared memory for the\n"
         "# chunks: "
      << (poolBytes(pools) + kMiB / 2) / kMiB
      << " MiB in /dev/shm, plus iceoryx's 66 MB management segment; RouDi reserves both when it starts.\n\n"
         "[general]\nversion = 1\n\n[[segment]]\n";
  for (const MemPoolSpec& p : pools) {
    out << "\n";
    if (!p.serves.empty()) out << "# " << p.serves << "\n";
    out << "[[segment.mempool]]\nsize = " << p.chunk_payload_bytes << "\ncount = " << p.chunk_count << "\n";
  }
  return out.str();
}

bool readRouDiToml(const std::string& path, std::vector<MemPoolSpec>* pools, std::string* error) {
  if (!std::filesystem::is_regular_file(path)) {
    *error = path + ": no such file";
    return false;
  }
  iox::config::CmdLineArgs_t args;
  args.configFilePath = iox::roudi::ConfigFilePathString_t(iox::cxx::TruncateToCapacity, path.c_str());
  iox::config::TomlRouDiConfigFileProvider provider(args);
  auto parsed = provider.parse();
  if (parsed.has_error()) {
    const auto e = static_cast<std::size_t>(parsed.get_error());
    *error = path + ": iceoryx cannot read it as a RouDi configuration: " +
             std::string(iox::roudi::ROUDI_CONFIG_FILE_PARSE_ERROR_STRINGS[e]);
    return false;
  }
  const iox::RouDiConfig_t& config = parsed.value();
  if (config.m_sharedMemorySegments.size() != 1) {
    *error = path + ": expected exactly one [[segment]], found " +
             std::to_string(config.m_sharedMemorySegments.size());
    return false;
  }
  pools->clear();
  for (const auto& entry : config.m_sharedMemorySegments[0].m_mempoolConfig.m_mempoolConfig) {
    pools->push_back({entry.m_size, entry.m_chunkCount, ""});
  }
  return true;
}

const MemPoolSpec* poolFor(const std::vector<MemPoolSpec>& pools, std::uint64_t bytes) {
  for (const MemPoolSpec& p : pools) {
    if (p.chunk_payload_bytes >= bytes) return &p;
  }
  return nullptr;
}

}  // namespace agi::ipc
