// Input log and deterministic replay (executive/input_log.hpp, executive/replay.hpp): a recorded flight replays
// bit-identical, a changed gain is reported at the first tick where it matters, corrupt logs name the byte offset,
// a bad --set key names the key, and recording allocates nothing per tick.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <unistd.h>

#include "executive/flight/flight.hpp"
#include "executive/replay/input_log.hpp"
#include "executive/replay/replay.hpp"
#include "modules/core/bounded_file.hpp"
#include "tests/support/hostile_files.hpp"
#include "test_flight_setup.hpp"
#include "tests/support/allocation_counter.hpp"

namespace agi {
namespace {

namespace fs = std::filesystem;

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void writeAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// A short circle on the true state with the geometric pipeline: take-off, half a lap, landing (~8 s at 500 Hz).
std::string geometricConfig(const std::string& src) {
  return "quadrotor: " + src + "/hardware/quads/kingfisher.yaml\n"
         "simulator: " + src + "/configs/common/simulator.yaml\n"
         "executive: {rate_hz: 500}\n"
         "pilot: {takeoff_height: 1.0}\n"
         "pipeline: " + src + "/configs/common/geometric_pipeline.yaml\n"
         "mission:\n"
         "  reference: {type: circle, centre: [0.0, 0.0, 1.0], radius: 1.0, speed: 2.0, laps: 0.5, ramp_time: 0.5}\n"
         "  hover_before: 0.2\n  hover_after: 0.2\n  settle_time: 0.2\n";
}

// The paper's cascade without the true state: IMU-driven EKF on the simulated IMU and motion capture, NMPC at
// 100 Hz over INDI at 500 Hz, blade-element rotors; a short hover.
std::string ekfConfig(const std::string& src) {
  return "quadrotor: " + src + "/hardware/quads/kingfisher.yaml\n"
         "simulator: " + src + "/configs/common/simulator_bem.yaml\n"
         "sensors: " + src + "/configs/common/sensors.yaml\n"
         "executive: {rate_hz: 500, outer_rate_hz: 100}\n"
         "pilot: {takeoff_height: 1.0}\n"
         "pipeline: " + src + "/configs/common/ekf_nmpc_indi_pipeline.yaml\n"
         "mission:\n"
         "  reference: {type: hover, position: [0.0, 0.0, 1.0], yaw: 0.0, duration: 0.5}\n"
         "  hover_before: 0.2\n  hover_after: 0.2\n  settle_time: 0.2\n";
}

class Replay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string((fs::temp_directory_path() / ("agi_replay_test_" + std::to_string(::getpid()))).string());
    fs::create_directories(*dir_);
    geometric_ = new std::string(record("geometric", geometricConfig(test::sourceDir()), &geometric_ticks_));
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete dir_;
    delete geometric_;
  }

  // Flies `config` (written to the test folder as <name>.yaml) with its inputs recorded; returns the log's path.
  static std::string record(const std::string& name, const std::string& config, unsigned long* ticks) {
    const std::string path = *dir_ + "/" + name + ".yaml";
    writeAll(path, config);
    auto flight = Flight::fromFile(path);
    FlightOptions options;
    options.out_dir = *dir_ + "/" + name;
    options.progress = false;
    options.record_inputs = true;
    const FlightSummary summary = flight->run(options);
    EXPECT_TRUE(summary.completed) << summary.failure;
    EXPECT_EQ(summary.inputs_file, options.out_dir + "/flight_inputs.bin");
    *ticks = summary.ticks;
    return summary.inputs_file;
  }

  // A copy of the geometric log, changed by `edit`.
  static std::string corrupted(const std::string& name, const std::function<void(std::string*)>& edit) {
    std::string bytes = readAll(*geometric_);
    edit(&bytes);
    const std::string path = *dir_ + "/" + name + ".bin";
    writeAll(path, bytes);
    return path;
  }

  // Offset of the n-th record (0-based) of the geometric log.
  static std::size_t recordOffset(std::size_t n) {
    InputLogReader reader(*geometric_);
    InputRecord r;
    for (std::size_t i = 0; i <= n; ++i) EXPECT_TRUE(reader.next(&r));
    return reader.recordOffset();
  }

  static std::string* dir_;
  static std::string* geometric_;
  static unsigned long geometric_ticks_;
};

std::string* Replay::dir_ = nullptr;
std::string* Replay::geometric_ = nullptr;
unsigned long Replay::geometric_ticks_ = 0;

TEST_F(Replay, RecordedGeometricFlightReplaysBitIdentical) {
  const ReplayReport report = replayInputLog(*geometric_);
  EXPECT_TRUE(report.identical()) << report.toText();
  EXPECT_EQ(report.ticks, geometric_ticks_);
  EXPECT_GT(report.ticks, 2000u);
  EXPECT_EQ(report.tasks, 5u);  // arm, takeoff, go_to, fly, land
  EXPECT_NE(report.toText().find("ticks, every command bit-identical"), std::string::npos) << report.toText();
  EXPECT_NE(report.toJson().find("\"identical\": true, \"differing_ticks\": 0, \"first_difference\": null"),
            std::string::npos)
      << report.toJson();
}

TEST_F(Replay, ReplayUsesTheRecordedCopyOfConfigurationFilesChangedSince) {
  const std::string config = *dir_ + "/geometric.yaml";
  const std::string original = readAll(config);
  std::string changed = original;
  changed.replace(changed.find("hover_before: 0.2"), 17, "hover_before: 3.0");
  writeAll(config, changed);
  const ReplayReport report = replayInputLog(*geometric_);
  writeAll(config, original);
  EXPECT_TRUE(report.identical()) << report.toText();
  ASSERT_EQ(report.notes.size(), 1u);
  EXPECT_EQ(report.notes[0], fs::absolute(config).lexically_normal().string() +
                                 " changed since the recording (replayed from the recorded copy)");
}

TEST_F(Replay, RecordingARealTimeFlightIsRefused) {
  auto flight = Flight::fromFile(*dir_ + "/geometric.yaml");
  FlightOptions options;
  options.out_dir = *dir_ + "/realtime";
  options.progress = false;
  options.record_inputs = true;
  options.realtime = true;
  try {
    flight->run(options);
    ADD_FAILURE() << "a real-time flight recorded its inputs";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lockstep flights only"), std::string::npos) << e.what();
  }
}

TEST_F(Replay, RecordedEkfNmpcIndiFlightWithSensorsReplaysBitIdentical) {
  unsigned long ticks = 0;
  const std::string log = record("ekf", ekfConfig(test::sourceDir()), &ticks);
  // The log holds every kind of measurement, and the outer-tick flag follows outer_rate_hz.
  InputLogReader reader(log);
  EXPECT_EQ(reader.header().outer_divisor, 5u);
  std::size_t imu = 0, pose = 0, rotor = 0, outer = 0;
  InputRecord r;
  while (reader.next(&r)) {
    imu += std::holds_alternative<ImuSample>(r);
    pose += std::holds_alternative<Pose>(r);
    rotor += std::holds_alternative<RotorSpeedSample>(r);
    if (const auto* tick = std::get_if<RecordedTick>(&r)) outer += tick->outer;
  }
  EXPECT_GT(imu, ticks / 2);
  EXPECT_GT(pose, ticks / 2);
  EXPECT_GT(rotor, ticks / 2);
  EXPECT_EQ(outer, (ticks + 4) / 5);

  const ReplayReport report = replayInputLog(log);
  EXPECT_TRUE(report.identical()) << report.toText();
  EXPECT_EQ(report.ticks, ticks);
}

TEST_F(Replay, ChangedGainIsReportedAtTheFirstTickWhereThePositionErrorReachesTheController) {
  // Independently of the replay: the first tick whose controller ran (a flying state after the tick) on a
  // position error that is not exactly zero. Before it, kp multiplies zero; from it on, kp shapes the thrust.
  std::uint64_t expected = 0;
  bool found = false;
  {
    InputLogReader reader(*geometric_);
    InputRecord r;
    while (!found && reader.next(&r)) {
      const auto* tick = std::get_if<RecordedTick>(&r);
      if (!tick) continue;
      const PilotState s = tick->pilot;
      const bool controlled = s == PilotState::kTakeoff || s == PilotState::kHover || s == PilotState::kTracking ||
                              s == PilotState::kLand || s == PilotState::kBackup;
      if (controlled && (tick->setpoint.p - tick->estimate.p).cwiseAbs().maxCoeff() > 0.0) {
        expected = tick->index;
        found = true;
      }
    }
  }
  ASSERT_TRUE(found);
  ASSERT_GT(expected, 0u);

  ReplayOptions options;
  options.overrides = {"pipeline.controller.kp=[25, 25, 25]"};
  const ReplayReport report = replayInputLog(*geometric_, options);
  ASSERT_FALSE(report.identical());
  ASSERT_TRUE(report.first.has_value());
  EXPECT_EQ(report.first->tick, expected) << report.toText();
  EXPECT_EQ(report.first->field.rfind("command.thrusts[", 0), 0u) << report.toText();
  EXPECT_GT(report.differing_ticks, 100u);
  const std::string text = report.toText();
  EXPECT_NE(text.find("replay: first difference at tick " + std::to_string(expected) + " (t = "), std::string::npos)
      << text;
  EXPECT_NE(text.find(" ticks differ"), std::string::npos) << text;

  // The same gain written again (the file is re-emitted): nothing changes.
  options.overrides = {"pipeline.controller.kp=[20, 20, 20]"};
  EXPECT_TRUE(replayInputLog(*geometric_, options).identical());
  // One element by index.
  options.overrides = {"pipeline.controller.kp.2=21"};
  const ReplayReport z = replayInputLog(*geometric_, options);
  ASSERT_TRUE(z.first.has_value());
  EXPECT_GE(z.first->tick, expected);
}

TEST_F(Replay, UnknownKeyInSetIsAClearError) {
  auto message = [](const std::string& spec) {
    ReplayOptions options;
    options.overrides = {spec};
    try {
      replayInputLog(*geometric_, options);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string gain = message("pipeline.controller.no_such_gain=1");
  EXPECT_NE(gain.find("key 'controller.no_such_gain' is not known here"), std::string::npos) << gain;
  EXPECT_NE(gain.find("--set pipeline.controller.no_such_gain=1"), std::string::npos) << gain;
  EXPECT_NE(gain.find("geometric_pipeline.yaml"), std::string::npos) << gain;
  EXPECT_EQ(gain.find("agi-replay-"), std::string::npos) << "names the temporary copy: " << gain;
  const std::string section = message("no_such_section.kp=1");
  EXPECT_NE(section.find("key 'no_such_section' is not known here"), std::string::npos) << section;
  const std::string index = message("pipeline.controller.kp.3=1");
  EXPECT_NE(index.find("'pipeline.controller.kp' is a list of 3: '3' is not an index into it"), std::string::npos)
      << index;
  const std::string form = message("pipeline.controller.kp");
  EXPECT_NE(form.find("expected key.path=value"), std::string::npos) << form;
  const std::string value = message("pipeline.controller.kp=fast");
  EXPECT_NE(value.find("controller.kp"), std::string::npos) << value;
}

TEST_F(Replay, CorruptAndTruncatedLogsNameTheByteOffset) {
  auto error = [](const std::string& path) -> std::pair<std::size_t, std::string> {
    try {
      replayInputLog(path);
    } catch (const InputLogError& e) {
      return {e.offset(), e.what()};
    }
    return {0, "no error"};
  };
  {
    const auto [at, what] = error(corrupted("magic", [](std::string* b) { (*b)[0] = 'X'; }));
    EXPECT_EQ(at, 0u);
    EXPECT_NE(what.find("byte 0: bad magic: expected \"AGIINLOG\""), std::string::npos) << what;
  }
  const std::size_t tick_at = recordOffset(100);
  {
    const auto [at, what] = error(corrupted("cut", [&](std::string* b) { b->resize(tick_at + 10); }));
    EXPECT_EQ(at, tick_at + 3) << what;  // after the record's type and size
    EXPECT_NE(what.find("byte " + std::to_string(tick_at + 3) + ": truncated file: expected the payload of a"),
              std::string::npos)
        << what;
  }
  {
    const auto [at, what] = error(corrupted("no_end", [&](std::string* b) { b->resize(tick_at); }));
    EXPECT_EQ(at, tick_at);
    EXPECT_NE(what.find("expected a record or the end record"), std::string::npos) << what;
  }
  {
    const auto [at, what] = error(corrupted("type", [&](std::string* b) { (*b)[tick_at] = 0x7f; }));
    EXPECT_EQ(at, tick_at);
    EXPECT_NE(what.find("byte " + std::to_string(tick_at) + ": unknown record type 127"), std::string::npos) << what;
  }
  {
    const auto [at, what] = error(corrupted("size", [&](std::string* b) { (*b)[tick_at + 1] = 1; }));
    EXPECT_EQ(at, tick_at + 1);
    EXPECT_NE(what.find("payload size"), std::string::npos) << what;
  }
  {
    const auto [at, what] = error(corrupted("empty", [](std::string* b) { b->clear(); }));
    EXPECT_EQ(at, 0u);
    EXPECT_NE(what.find("byte 0: truncated file: expected the magic"), std::string::npos) << what;
  }
  {
    // A flipped bit inside an embedded configuration file: its fingerprint no longer matches.
    const auto [at, what] = error(corrupted("config", [](std::string* b) { (*b)[b->find("hover_before")] ^= 0x01; }));
    EXPECT_GT(at, 0u);
    EXPECT_NE(what.find("do not match its fingerprint"), std::string::npos) << what;
  }
}

TEST_F(Replay, BoundedAFlippedByteInAnyRecordIsCorruptionAtThatRecordsOffset) {
  auto error = [](const std::string& path) -> std::pair<std::size_t, std::string> {
    try {
      replayInputLog(path);
    } catch (const InputLogError& e) {
      return {e.offset(), e.what()};
    }
    return {0, "no error"};
  };
  // The first record (a state), a tick mid-flight, and a flip in a checksum itself.
  for (const std::size_t n : {std::size_t{0}, std::size_t{100}, std::size_t{101}}) {
    const std::size_t at = recordOffset(n);
    const std::size_t flip = n == 101 ? at : at + 3 + 9;  // record 101: its type byte is fine, flip the checksum below
    const auto [where, what] = error(corrupted("flip" + std::to_string(n), [&](std::string* b) {
      if (n == 101) {
        const std::size_t size = static_cast<unsigned char>((*b)[flip + 1]) | static_cast<std::size_t>(
            static_cast<unsigned char>((*b)[flip + 2])) << 8;
        (*b)[flip + 3 + size] ^= 0x10;
      } else {
        (*b)[flip] ^= 0x01;  // one bit of a double: still a plausible number
      }
    }));
    EXPECT_EQ(where, at) << what;
    EXPECT_NE(what.find("byte " + std::to_string(at) + ": a "), std::string::npos) << what;
    EXPECT_NE(what.find("whose checksum does not match (stored "), std::string::npos) << what;
  }
}

TEST_F(Replay, BoundedAFlippedByteInTheHeaderRateIsCorruptionNamingTheHeaderChecksum) {
  // Byte 12..19 is the tick rate (f64): a flipped low bit is still a plausible rate.
  const std::string path = corrupted("rate", [](std::string* b) { (*b)[12] ^= 0x01; });
  try {
    InputLogReader reader(path);
    ADD_FAILURE() << "a log with a flipped rate was read";
  } catch (const InputLogError& e) {
    EXPECT_EQ(e.offset(), recordOffset(0) - 4) << e.what();  // the checksum sits just before the first record
    EXPECT_NE(std::string(e.what()).find("the header's checksum does not match (stored "), std::string::npos)
        << e.what();
  }
}

TEST_F(Replay, BoundedAVersionOneLogIsNamedAsOlderWithoutChecksums) {
  const std::string path = corrupted("v1", [](std::string* b) { (*b)[8] = 1; });
  try {
    InputLogReader reader(path);
    ADD_FAILURE() << "a version 1 log was read";
  } catch (const InputLogError& e) {
    EXPECT_EQ(e.offset(), 8u);
    EXPECT_NE(std::string(e.what()).find("format version 1, expected 2: written by an older agi, without record "
                                         "checksums"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(Replay, RecordingATickAllocatesNothing) {
  auto ex = test::makeExecutive();
  const std::string path = *dir_ + "/alloc.bin";
  InputRecorder recorder(path, RecordedConfig::collect(test::sourceDir() + "/configs/hover.yaml"), 500.0, 1);
  ex->setInputObserver(&recorder);
  ex->tick();
  ASSERT_TRUE(ex->submit(Task::arm()).accepted);
  ASSERT_TRUE(ex->submit(Task::takeoff()).accepted);
  ASSERT_TRUE(test::runUntil(*ex, PilotState::kHover, 10.0));
  std::size_t allocations = 0;
  {
    test::AllocationScope scope;
    for (int i = 0; i < 1000; ++i) ASSERT_TRUE(ex->tick());  // the buffer fills and is written several times
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  ex->setInputObserver(nullptr);
  const std::uint64_t ticks = recorder.ticks();
  recorder.finish();
  EXPECT_EQ(fs::file_size(path), recorder.bytes());
  InputLogReader reader(path);
  InputRecord r;
  std::uint64_t read = 0;
  while (reader.next(&r)) read += std::holds_alternative<RecordedTick>(r);
  EXPECT_EQ(read, ticks);
  // The real-time loop refuses an input observer.
  ex->setInputObserver(&recorder);
  EXPECT_THROW(ex->startRealtime(), std::logic_error);
  ex->setInputObserver(nullptr);
}

// Recording takes the files the loaders opened, not every string that names a file: a quadrotor whose `name:`
// is the path of another file (here a stand-in for a secret) does not put that file into the log.
TEST_F(Replay, SecurityRecordingTakesOnlyTheFilesTheLoadersOpened) {
  const std::string secret = *dir_ + "/secret.txt";
  writeAll(secret, "not configuration\n");
  std::string quad = readAll(test::sourceDir() + "/hardware/quads/kingfisher.yaml");
  const std::size_t at = quad.find("name:");
  ASSERT_NE(at, std::string::npos);
  quad.replace(at, quad.find('\n', at) - at, "name: " + secret);
  writeAll(*dir_ + "/named_quad.yaml", quad);
  std::string config = geometricConfig(test::sourceDir());
  config.replace(0, config.find('\n'), "quadrotor: " + *dir_ + "/named_quad.yaml");
  unsigned long ticks = 0;
  const std::string log = record("named", config, &ticks);
  InputLogReader reader(log);
  bool quad_recorded = false;
  for (const RecordedFile& f : reader.header().config.files) {
    EXPECT_NE(f.path, fs::absolute(secret).lexically_normal().string()) << "a string that names a file was recorded";
    if (f.path.find("named_quad.yaml") != std::string::npos) quad_recorded = true;
  }
  EXPECT_TRUE(quad_recorded);
  EXPECT_TRUE(replayInputLog(log).identical());
}

// A crafted input log whose recorded paths would leave replay's private folder ('..' components, relative paths)
// is refused by the reader, naming the byte offset, before a single file is written.
TEST(ReplaySecurity, RecordedPathsThatWouldLeaveThePrivateFolderAreRefusedBeforeAnythingIsWritten) {
  const fs::path dir = fs::temp_directory_path() / ("agi_replay_security_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path escape = dir / "escaped.yaml";  // where "/../../..<dir>/escaped.yaml" would land from any root
  auto craft = [&](const std::string& name, const std::string& evil) {
    RecordedConfig c;
    c.config = "/flight/config.yaml";
    c.files.push_back({c.config, fnv1a64("quadrotor: x\n"), "quadrotor: x\n"});
    c.files.push_back({evil, fnv1a64("pwned\n"), "pwned\n"});
    const std::string log = (dir / (name + ".bin")).string();
    InputRecorder recorder(log, c, 500.0, 1);
    recorder.finish();
    return log;
  };
  std::string dots = "/../../../../../../../../..";
  const std::vector<std::pair<std::string, std::string>> attacks = {
      {"dotdot", dots + escape.string()},
      {"relative", "relative/escaped.yaml"},
      {"dot", "/flight/./x.yaml"},
      {"doubled", "/flight//x.yaml"}};
  for (const auto& [name, evil] : attacks) {
    const std::string log = craft(name, evil);
    try {
      replayInputLog(log);
      ADD_FAILURE() << name << ": replayed";
    } catch (const InputLogError& e) {
      EXPECT_NE(std::string(e.what()).find("configuration file 2 of 2: its path"), std::string::npos) << e.what();
      EXPECT_GT(e.offset(), 0u);
    }
    EXPECT_FALSE(fs::exists(escape)) << name;
  }
  EXPECT_FALSE(fs::exists(fs::temp_directory_path() / "relative"));
  EXPECT_EQ(unsafeRecordedPath("/a/b.yaml"), "");
  EXPECT_NE(unsafeRecordedPath(std::string("/a/b\0c", 7)), "");
  std::error_code ec;
  fs::remove_all(dir, ec);
}

TEST(BoundedInputLog, DevZeroAFifoAndAFileOverTheLimitAreRefusedBeforeReading) {
  test::HostileFiles files;
  auto message = [](const std::string& path) {
    try {
      InputLogReader reader(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  };
  EXPECT_NE(message("/dev/zero").find("/dev/zero: the input log is a character device: expected a regular file"),
            std::string::npos);
  const std::string fifo = files.fifo();
  EXPECT_NE(message(fifo).find(fifo + ": the input log is a FIFO"), std::string::npos) << message(fifo);
  const std::string huge = files.sparse(kLogFileLimit + 1, "huge.agiinlog");
  EXPECT_NE(message(huge).find(huge + ": the input log has 2147483649 bytes: expected at most 2147483648 bytes (2 GiB)"),
            std::string::npos)
      << message(huge);
}

}  // namespace
}  // namespace agi
