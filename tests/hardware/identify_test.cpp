// Thrust-stand identification on synthetic records of known coefficients (hardware/identify/synthetic_stand.hpp):
// the fits must recover them within the bounds below, which are several standard errors of the default noise.
#include "hardware/identify/identify.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "hardware/identify/synthetic_stand.hpp"

#include "modules/core/bounded_file.hpp"
#include "tests/support/hostile_files.hpp"

namespace agi::hardware {
namespace {

std::string sourceDir() {
  const char* d = std::getenv("AGI_SOURCE_DIR");
  return d ? d : AGI_SOURCE_DIR_DEFAULT;
}

std::string tempFile(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "agi_identify_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Identify, RecoversTheKingfisherCoefficientsAndA35msTimeConstant) {
  const SyntheticStandOptions truth;  // c_t 1.51e-6, c_q 2.37e-8, tau 35 ms, dead time 3 ms
  const IdentifyResult r = identifyStand(synthesizeStand(truth));
  EXPECT_NEAR(r.thrust_pure.c, truth.thrust_map(0), 0.005 * truth.thrust_map(0));  // 0.5 %
  EXPECT_NEAR(r.torque.c, truth.torque_cq, 0.01 * truth.torque_cq);               // 1 %
  EXPECT_NEAR(r.kappa, truth.torque_cq / truth.thrust_map(0), 0.015 * truth.torque_cq / truth.thrust_map(0));
  EXPECT_NEAR(r.thrust.k(0), truth.thrust_map(0), 0.02 * truth.thrust_map(0));     // quadratic form: 2 %
  EXPECT_NEAR(r.thrust(2500.0), 1.51e-6 * 2500.0 * 2500.0, 0.02);                  // within 20 mN at full speed
  EXPECT_GT(r.thrust.quality.r2, 0.9999);
  // Residuals are the thrust noise plus the speed noise seen through the map (2 c_t w sigma_w, up to 23 mN).
  EXPECT_GT(r.thrust.quality.rms, truth.thrust_noise * 0.9);
  EXPECT_LT(r.thrust.quality.rms, truth.thrust_noise * 1.6);
  ASSERT_EQ(r.steps.size(), truth.levels.size() - 1);
  EXPECT_EQ(r.step_summary.count_up, 5);
  EXPECT_EQ(r.step_summary.count_down, 5);
  EXPECT_NEAR(r.step_summary.tau_up, 0.035, 0.002);      // +-2 ms
  EXPECT_NEAR(r.step_summary.tau_down, 0.035, 0.002);
  EXPECT_NEAR(r.step_summary.dead_time_up, 0.003, 0.0015);  // the fit's grid is the 1 ms sample period
  EXPECT_NEAR(r.step_summary.dead_time_down, 0.003, 0.0015);
  for (const StepResponse& s : r.steps) {
    EXPECT_NEAR(s.fit.tau, 0.035, 0.004) << "step at " << s.fit.t0;
    EXPECT_NEAR(s.fit.y1, truth.speed_max * s.command_after, 5.0) << "step at " << s.fit.t0;
  }
  const std::string text = formatIdentify(r, "synthetic");
  EXPECT_NE(text.find("thrust_map: ["), std::string::npos);
  EXPECT_NE(text.find("torque_coefficient: "), std::string::npos);
  EXPECT_NE(text.find("motor_time_constant: 0.03"), std::string::npos) << text;
}

TEST(Identify, QuadraticMapRecoversLinearAndConstantTermsAndSlowerSpinDown) {
  SyntheticStandOptions truth;
  truth.thrust_map = Vector3(1.40e-6, 2.0e-4, -0.05);
  truth.tau_down = 0.050;
  truth.seed = 11;
  const IdentifyResult r = identifyStand(synthesizeStand(truth));
  EXPECT_NEAR(r.thrust.k(0), 1.40e-6, 0.02 * 1.40e-6);
  EXPECT_NEAR(r.thrust.k(1), 2.0e-4, 4.0e-5);
  EXPECT_NEAR(r.thrust.k(2), -0.05, 0.02);
  // The pure form cannot follow the offset: its residuals are larger than the noise.
  EXPECT_GT(r.thrust_pure.quality.rms, r.thrust.quality.rms);
  EXPECT_NEAR(r.step_summary.tau_up, 0.035, 0.002);
  EXPECT_NEAR(r.step_summary.tau_down, 0.050, 0.003);
}

TEST(Identify, SampleStandIsTheGeneratorsRecord) {
  // hardware/stand/sample_stand.csv is `agi identify --synthesize` with the default options and seed.
  const std::string fresh = tempFile("sample_stand.csv");
  writeStandCsv(fresh, synthesizeStand());
  const std::string sample = sourceDir() + "/hardware/stand/sample_stand.csv";
  EXPECT_TRUE(readAll(fresh) == readAll(sample)) << "regenerate: build/bin/agi identify --synthesize " << sample;
  EXPECT_LT(std::filesystem::file_size(sample), 200U * 1024U);
  const auto samples = readStandCsv(sample);
  EXPECT_EQ(samples.size(), 3300U);
}

TEST(Identify, CsvColumnsByHeaderNameAndErrorsNameLineAndColumn) {
  const std::string ok = tempFile("reordered.csv");
  std::ofstream(ok) << "# a comment\nThrust [N], time (s), torque [N m], rotor_speed [rad/s], throttle, extra\n"
                    << "1.0, 0.0, 0.01, 800, 0.3, x\n1.1, 0.001, 0.011, 810, 0.3, y\n";
  const auto s = readStandCsv(ok);
  ASSERT_EQ(s.size(), 2U);
  EXPECT_DOUBLE_EQ(s[1].t, 0.001);
  EXPECT_DOUBLE_EQ(s[1].speed, 810.0);
  EXPECT_DOUBLE_EQ(s[1].thrust, 1.1);
  EXPECT_DOUBLE_EQ(s[1].torque, 0.011);
  EXPECT_DOUBLE_EQ(s[1].command, 0.3);

  const std::string bad = tempFile("bad.csv");
  std::ofstream(bad) << "t,command,rotor_speed,thrust,torque\n0,0.1,250,0.09,0.001\n0.001,0.1,250,abc,0.001\n";
  try {
    readStandCsv(bad);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(bad + ":3: column 'thrust' (column 4) = 'abc'"), std::string::npos) << m;
  }
  const std::string no_torque = tempFile("no_torque.csv");
  std::ofstream(no_torque) << "t,command,rotor_speed,thrust\n0,0.1,250,0.09\n";
  try {
    readStandCsv(no_torque);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":1: header 't,command,rotor_speed,thrust' has no column 'torque'"),
              std::string::npos)
        << e.what();
  }
  const std::string backwards = tempFile("backwards.csv");
  std::ofstream(backwards) << "t,command,rotor_speed,thrust,torque\n0.002,0.1,250,0.09,0.001\n0.001,0.1,250,0.09,0.001\n";
  EXPECT_THROW(readStandCsv(backwards), std::runtime_error);
}

TEST(Identify, RecordWithoutStepsStillFitsTheMaps) {
  SyntheticStandOptions o;
  o.levels = {0.5};
  o.hold = 0.2;
  auto samples = synthesizeStand(o);
  // A slow sweep instead of steps: the command changes by less than the step threshold per sample.
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double u = 0.1 + 0.9 * static_cast<double>(i) / static_cast<double>(samples.size());
    samples[i].command = u;
    samples[i].speed = 2500.0 * u;
    samples[i].thrust = 1.51e-6 * samples[i].speed * samples[i].speed;
    samples[i].torque = 2.37e-8 * samples[i].speed * samples[i].speed;
  }
  const IdentifyResult r = identifyStand(samples);
  EXPECT_TRUE(r.steps.empty());
  EXPECT_NEAR(r.thrust_pure.c, 1.51e-6, 1e-12);
  EXPECT_NE(formatIdentify(r, "sweep").find("no command steps"), std::string::npos);
}

TEST(BoundedStandCsv, AFifoAndAHugeFileAreRefusedNamingTheFile) {
  test::HostileFiles files;
  auto message = [](const std::string& path) {
    try {
      readStandCsv(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  const std::string fifo = files.fifo();
  EXPECT_NE(message(fifo).find(fifo + ": the thrust-stand CSV is a FIFO"), std::string::npos) << message(fifo);
  const std::string huge = files.sparse(kConfigFileLimit + 1, "huge.csv");
  EXPECT_NE(message(huge).find(huge + ": the thrust-stand CSV has 67108865 bytes"), std::string::npos) << message(huge);
}

TEST(BoundedStandCsv, AUtf8ByteOrderMarkBeforeTheHeaderIsSkipped) {
  test::HostileFiles files;
  const std::string p =
      files.text("bom.csv", "\xEF\xBB\xBFt,command,rotor_speed,thrust,torque\n0,0.1,250,0.09,0.001\n");
  const auto s = readStandCsv(p);
  ASSERT_EQ(s.size(), 1U);
  EXPECT_DOUBLE_EQ(s[0].thrust, 0.09);
}

}  // namespace
}  // namespace agi::hardware
