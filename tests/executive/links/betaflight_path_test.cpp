// The paper's three configurations through their real paths (executive/flight/path_latency_stand.hpp): our
// firmware over a 1 Mbaud pty, the genuine Betaflight SITL behind SBUS frames at 100000 baud, and Betaflight behind
// the modelled radio link of the offboard case. Each stand starts `agi firmware` or `agi betaflight --stand`
// (AGI_BINARY), holds the vehicle on the load cell and steps the collective thrust from 2 to 12 N through the
// flight's own bridge. Skipped when the Betaflight SITL has not been built (cmake --build build --target
// betaflight_sitl; its source: AGI_BETAFLIGHT_SRC).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <unistd.h>

#include "executive/flight/path_latency_stand.hpp"

namespace agi {
namespace {

std::string sourceDir() {
  const char* env = std::getenv("AGI_SOURCE_DIR");
  return env != nullptr ? env : AGI_SOURCE_DIR_DEFAULT;
}

class BetaflightSitlPath : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::access(AGI_BETAFLIGHT_SITL_ELF, X_OK) != 0) {
      GTEST_SKIP() << "no Betaflight SITL at " << AGI_BETAFLIGHT_SITL_ELF
                   << ": cmake --build build --target betaflight_sitl (source: AGI_BETAFLIGHT_SRC)";
    }
    ::setenv("AGI_BINARY", AGI_BINARY, 1);
  }
  PathStandResult stand(const std::string& config) {
    const std::string dir = std::string(AGI_TEST_OUT) + "/path_stand_" + config;
    PathStandResult r = runPathLatencyStand(sourceDir() + "/configs/" + config + ".yaml", dir);
    std::printf("[measured] %s: dead time %.1f ms, tau %.1f ms, F %.2f -> %.2f N, rms %.4f, %zu samples; %s\n",
                config.c_str(), 1e3 * r.fit.dead_time, 1e3 * r.fit.tau, r.fit.force0(), r.fit.force1(), r.fit.rms,
                r.samples, r.flight_controller.c_str());
    return r;
  }
};

// Latency ordered as the paper's (35 ms own firmware, 40 ms Betaflight, > 75 ms offboard): own < Betaflight <
// offboard in dead time plus time constant, and the offboard dead time beyond the radio's constant 25 ms. Each fit
// sees the whole 2 -> 12 N step (the load cell held) and fits it closely.
TEST_F(BetaflightSitlPath, LatencyStandOrdersOwnFirmwareBetaflightOffboard) {
  const PathStandResult own = stand("race_firmware_serial");
  const PathStandResult bf = stand("race_betaflight");
  const PathStandResult off = stand("race_offboard");
  for (const PathStandResult* r : {&own, &bf, &off}) {
    EXPECT_NEAR(r->fit.force0(), 2.0, 0.5) << r->config;
    EXPECT_NEAR(r->fit.force1(), 12.0, 1.0) << r->config;
    EXPECT_LT(r->fit.rms, 0.2) << r->config;
  }
  const double own_total = own.fit.dead_time + own.fit.tau;
  const double bf_total = bf.fit.dead_time + bf.fit.tau;
  const double off_total = off.fit.dead_time + off.fit.tau;
  EXPECT_LT(own_total, bf_total);
  EXPECT_LT(bf_total, off_total);
  EXPECT_GT(off.fit.dead_time, 0.025);
  EXPECT_NE(bf.flight_controller.find("Betaflight"), std::string::npos) << bf.flight_controller;
}

}  // namespace
}  // namespace agi
