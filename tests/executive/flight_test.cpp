// Closed-loop flights through the whole executive (pilot, pipeline, simulator), with bounded tracking error.
#include "executive/flight/flight.hpp"
#include "executive/pilot/pilot.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_flight_setup.hpp"

namespace agi {
namespace {

FlightSummary fly(const std::string& config) {
  auto flight = Flight::fromFile(test::sourceDir() + "/configs/" + config);
  FlightOptions options;
  options.progress = false;
  options.out_dir = (std::filesystem::temp_directory_path() / ("agi_flight_test_" + config)).string();
  return flight->run(options);
}

TEST(Flight, HoverConfigTakesOffHoldsAndLands) {
  const FlightSummary s = fly("hover.yaml");
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_LT(s.rmse_m, 0.02);
  EXPECT_GT(s.flight_time_s, 5.0);
  EXPECT_TRUE(std::filesystem::exists(s.log_dir + "/flight_log.csv"));
  EXPECT_TRUE(std::filesystem::exists(s.log_dir + "/trajectory.tum"));
}

TEST(Flight, CircleIsTrackedWithinFiveCentimetres) {
  const FlightSummary s = fly("circle.yaml");
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_LT(s.rmse_m, 0.05);
  EXPECT_NEAR(s.max_speed_mps, 5.0, 0.3);
}

TEST(Flight, ExternalTimeOptimalTrajectoryIsTrackedWithinFifteenCentimetres) {
  // shared/data/external/togt-planner/togt_traj.csv: 69 km/h, 3.3 g, planned by another tool for another vehicle.
  const FlightSummary s = fly("race_togt.yaml");
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_LT(s.rmse_m, 0.15);
  EXPECT_EQ(s.gates_passed, 7u);
  EXPECT_GT(s.max_speed_mps, 18.0);
}

TEST(Flight, RaceConfigPassesAllGates) {
  const FlightSummary s = fly("race.yaml");
  EXPECT_TRUE(s.completed) << s.failure;
  EXPECT_EQ(s.gates_passed, 7u);
  EXPECT_LT(s.rmse_m, 0.15);
  EXPECT_GT(s.max_speed_mps, 12.0);
}

TEST(Flight, SummaryJsonHasTheDocumentedKeys) {
  FlightSummary s;
  s.name = "x";
  s.completed = true;
  s.rmse_m = 0.1;
  s.ticks = 3;
  const std::string j = s.toJson();
  for (const char* key : {"\"completed\": true", "\"rmse_m\": 0.1", "\"max_err_m\"", "\"max_speed_mps\"",
                          "\"ticks\": 3"}) {
    EXPECT_NE(j.find(key), std::string::npos) << key << " in " << j;
  }
}

// Honest verdicts: a vehicle that cannot leave the ground (a 30 N downward push) is not "completed", whatever
// the mission's steps did; a flight beyond the mission's error bound is not either. Each names why.
FlightSummary flyText(const std::string& name, const std::string& yaml) {
  const auto dir = std::filesystem::temp_directory_path() / ("agi_verdict_" + name);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / (name + ".yaml")).string();
  {
    std::ofstream out(path);
    out << yaml;
  }
  auto flight = Flight::fromFile(path);
  FlightOptions options;
  options.progress = false;
  options.out_dir = (dir / "out").string();
  const FlightSummary s = flight->run(options);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return s;
}

std::string hoverWith(const std::string& simulator_extra, const std::string& mission_extra) {
  const std::string src = test::sourceDir();
  return "quadrotor: " + src + "/hardware/quads/kingfisher.yaml\n"
         "simulator: {dt: 0.001, integrator: rk4, rotor_model: {type: quadratic}, " + simulator_extra + "}\n"
         "executive: {rate_hz: 500}\npilot: {takeoff_height: 1.0}\n"
         "pipeline: " + src + "/configs/common/geometric_pipeline.yaml\n"
         "mission:\n  reference: {type: hover, position: [0.0, 0.0, 1.0], yaw: 0.0, duration: 1.0}\n"
         "  hover_before: 0.2\n  hover_after: 0.2\n  timeout: 20\n" + mission_extra;
}

TEST(FlightVerdict, AVehicleThatNeverTakesOffIsNotCompleted) {
  const FlightSummary s = flyText("grounded", hoverWith("disturbance: {force: [0.0, 0.0, -30.0]}", ""));
  EXPECT_FALSE(s.completed);
  EXPECT_NE(s.failure.find("never took off"), std::string::npos) << s.failure;
}

TEST(FlightVerdict, AnErrorBeyondTheMissionsBoundIsNotCompleted) {
  auto circle = [](const std::string& extra) {
    std::string yaml = hoverWith("ground: {enabled: true}", extra);
    const std::string hover = "reference: {type: hover, position: [0.0, 0.0, 1.0], yaw: 0.0, duration: 1.0}";
    yaml.replace(yaml.find(hover), hover.size(),
                 "reference: {type: circle, centre: [0.0, 0.0, 1.0], radius: 1.0, speed: 2.0, laps: 0.5, ramp_time: 0.5}");
    return yaml;
  };
  const FlightSummary ok = flyText("bounded", circle(""));
  ASSERT_TRUE(ok.completed) << ok.failure;
  ASSERT_GT(ok.max_err_m, 0.0);
  const FlightSummary tight = flyText("tight", circle("  max_error: " + std::to_string(0.5 * ok.max_err_m) + "\n"));
  EXPECT_FALSE(tight.completed);
  EXPECT_NE(tight.failure.find("mission.max_error"), std::string::npos) << tight.failure;
}

// What `agi check` accepts, a flight can fly: a take-off height of 1e308 m or a non-finite speed is refused at
// load, naming the key and the range.
TEST(BoundedPilotParams, HeightsAndSpeedsAFlightCannotFlyAreRefusedNamingTheKey) {
  for (const std::string bad : {"takeoff_height: 1.0e308", "go_to_speed: 1.0e6", "land_speed: 1.0e9", "landed_time: -1"}) {
    try {
      PilotParams::fromParams(ParamNode::fromString(bad + "\n", "pilot.yaml"));
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      const std::string key = bad.substr(0, bad.find(':'));
      EXPECT_NE(std::string(e.what()).find("key '" + key + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(" in ["), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(PilotParams::fromParams(ParamNode::fromString("takeoff_height: 1.2\ngo_to_speed: 2.0\n", "p.yaml")));
}

}  // namespace
}  // namespace agi
