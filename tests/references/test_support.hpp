#pragma once
// Shared helpers of the references tests: the reference quadrotor, paths from the repository root, and a count of
// heap allocations (global operator new is replaced by tests/support/allocation_counter.cpp).
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "modules/core/quadrotor.hpp"
#include "tests/support/allocation_counter.hpp"

namespace agi::test {

/// Heap allocations made by this thread so far (tests/support/allocation_counter.hpp).
inline std::size_t allocationCount() { return threadAllocations(); }

inline std::string sourceDir() {
  const char* dir = std::getenv("AGI_SOURCE_DIR");
  return dir ? std::string(dir) : std::string(AGI_SOURCE_DIR_DEFAULT);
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
