#include "rt_tools/latency_fit.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "modules/core/bounded_file.hpp"
#include "tests/support/hostile_files.hpp"

namespace agi {
namespace {

// A 1 kHz load-cell record of a 2 N -> 12 N step at t0 = 0.2 s with dead time d and lag tau, written
// independently of the fit's code: the force follows the shape's formula, plus Gaussian noise of sigma [N].
std::vector<StepSample> synthesize(double d, double tau, double sigma, LagShape shape, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<StepSample> out;
  const double t0 = 0.2, f0 = 2.0, f1 = 12.0;
  for (int k = 0; k <= 700; ++k) {
    const double t = 0.001 * k;
    const double e = t > t0 + d ? 1.0 - std::exp(-(t - t0 - d) / tau) : 0.0;
    double f = f0 + (f1 - f0) * e;
    if (shape == LagShape::kRotorSpeed) {
      const double w = std::sqrt(f0) + (std::sqrt(f1) - std::sqrt(f0)) * e;
      f = w * w;
    }
    out.push_back({t, t >= t0 ? f1 : f0, f + noise(rng)});
  }
  return out;
}

TEST(LatencyFit, RecoversThePapersDeadTimeAndMotorTimeConstantFromNoisyThrust) {
  const auto samples = synthesize(0.035, 0.0391, 0.05, LagShape::kThrust, 7);
  const LatencyFit fit = fitLatency(samples, LagShape::kThrust);
  EXPECT_NEAR(fit.t0, 0.2, 1e-9);
  EXPECT_NEAR(fit.dead_time, 0.035, 0.05 * 0.035);
  EXPECT_NEAR(fit.tau, 0.0391, 0.05 * 0.0391);
  EXPECT_NEAR(fit.force0(), 2.0, 0.05);
  EXPECT_NEAR(fit.force1(), 12.0, 0.05);
}

TEST(LatencyFit, RotorSpeedShapeRecoversAQuadraticThrustResponseThrustShapeDoesNot) {
  const auto samples = synthesize(0.035, 0.0391, 0.02, LagShape::kRotorSpeed, 11);
  const LatencyFit speed = fitLatency(samples, LagShape::kRotorSpeed);
  EXPECT_NEAR(speed.dead_time, 0.035, 0.05 * 0.035);
  EXPECT_NEAR(speed.tau, 0.0391, 0.05 * 0.0391);
  // A first-order fit of the force itself to the same record misses the speed's time constant (header comment):
  // for 2 N -> 12 N by about +17 %.
  const LatencyFit thrust = fitLatency(samples, LagShape::kThrust);
  EXPECT_GT(std::abs(thrust.tau - 0.0391), 0.10 * 0.0391);
}

TEST(LatencyFit, ZeroDeadTimeIsOnTheGrid) {
  const auto samples = synthesize(0.0, 0.033, 0.0, LagShape::kThrust, 1);
  const LatencyFit fit = fitLatency(samples, LagShape::kThrust);
  EXPECT_NEAR(fit.dead_time, 0.0, 1e-12);
  EXPECT_NEAR(fit.tau, 0.033, 1e-4);
}

TEST(LatencyFit, ReadsACsvAndFitsIt) {
  const std::string path = ::testing::TempDir() + "latency_fit_test.csv";
  {
    std::ofstream out(path);
    out << "t,command,force\n";
    for (const StepSample& s : synthesize(0.035, 0.0391, 0.05, LagShape::kThrust, 3))
      out << s.t << "," << s.command << "," << s.force << "\n";
  }
  const auto samples = readLoadCellCsv(path);
  ASSERT_EQ(samples.size(), 701u);
  const LatencyFit fit = fitLatency(samples, LagShape::kThrust);
  EXPECT_NEAR(fit.dead_time, 0.035, 0.05 * 0.035);
  EXPECT_NEAR(fit.tau, 0.0391, 0.05 * 0.0391);
  std::remove(path.c_str());
}

std::string csvError(const std::string& text) {
  const std::string path = ::testing::TempDir() + "latency_fit_bad.csv";
  {
    std::ofstream out(path);
    out << text;
  }
  try {
    readLoadCellCsv(path);
  } catch (const std::runtime_error& e) {
    std::remove(path.c_str());
    return e.what();
  }
  std::remove(path.c_str());
  return "";
}

TEST(LatencyFit, BadCsvRowsNameTheLine) {
  EXPECT_NE(csvError("0,2,2\n0.001,2,2\n").find(":1: expected a header"), std::string::npos);
  EXPECT_NE(csvError("t,command,force\n0,2,2\n0.001,2,x\n").find(":3: not a finite number: 'x'"),
            std::string::npos);
  EXPECT_NE(csvError("t,command,force\n0,2,2\n0.001,2\n").find(":3: expected 3 columns"), std::string::npos);
  EXPECT_NE(csvError("t,command,force\n0,2,2\n0,2,2\n").find(":3: t not strictly increasing"), std::string::npos);
}

TEST(LatencyFit, RejectsARecordWithoutAStep) {
  std::vector<StepSample> flat;
  for (int k = 0; k < 50; ++k) flat.push_back({0.001 * k, 2.0, 2.0});
  EXPECT_THROW(fitLatency(flat, LagShape::kThrust), std::invalid_argument);
}

TEST(BoundedLoadCellCsv, DevZeroAndAHugeFileAreRefusedNamingTheFile) {
  test::HostileFiles files;
  auto message = [](const std::string& path) {
    try {
      readLoadCellCsv(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_NE(message("/dev/zero").find("/dev/zero: the load-cell CSV is a character device"), std::string::npos);
  const std::string huge = files.sparse(kConfigFileLimit + 1, "huge.csv");
  EXPECT_NE(message(huge).find(huge + ": the load-cell CSV has 67108865 bytes"), std::string::npos) << message(huge);
}

}  // namespace
}  // namespace agi
