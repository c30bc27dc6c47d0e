#pragma once
// The reference quadrotor for the simulator tests, loaded from the repository (tests run from its root, or with
// AGI_SOURCE_DIR pointing at it).
#include <cstdlib>
#include <string>

#include "modules/core/quadrotor.hpp"

namespace agi::test {

inline std::string repoPath(const std::string& relative) {
  const char* root = std::getenv("AGI_SOURCE_DIR");
  return root != nullptr ? std::string(root) + "/" + relative : relative;
}

inline const QuadrotorModel& kingfisher() {
  static const QuadrotorModel model = QuadrotorModel::fromFile(repoPath("hardware/quads/kingfisher.yaml"));
  return model;
}

}  // namespace agi::test
