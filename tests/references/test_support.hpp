#pragma once
// Shared helpers of the references tests: the reference quadrotor, paths from the repository root, and a count of
// heap allocations (global operator new is replaced in allocation_counter.cpp).
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "modules/core/quadrotor.hpp"

namespace agi::test {

/// Heap allocations made by this process so far (all threads).
std::size_t allocationCount();

inline std::string sourceDir() {
  const char* dir = std::getenv("AGI_SOURCE_DIR");
  return dir ? std::string(dir) : std::string(".");
}

inline const QuadrotorModel& kingfisher() {
  static const QuadrotorModel model = QuadrotorModel::fromFile(sourceDir() + "/hardware/quads/kingfisher.yaml");
  return model;
}

/// A fresh empty directory under the system's temporary folder.
inline std::filesystem::path scratchDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("agi_references_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace agi::test
