#include "modules/core/bounded_file.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "modules/core/params.hpp"
#include "tests/support/hostile_files.hpp"

namespace agi {
namespace {

template <class E = FileReadError, class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "<no error>";
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(BoundedFile, ReadsARegularFileWholeUpToAndIncludingTheLimit) {
  test::HostileFiles files;
  const std::string p = files.text("ten.txt", "0123456789");
  EXPECT_EQ(readBoundedFile(p, 10, "the file"), "0123456789");
  const std::string empty = files.text("empty.txt", "");
  EXPECT_EQ(readBoundedFile(empty, 10, "the file"), "");
}

TEST(BoundedFile, RefusesAFileOneByteOverTheLimitNamingFileSizeAndLimit) {
  test::HostileFiles files;
  const std::string p = files.text("eleven.txt", "0123456789a");
  const std::string msg = errorOf([&] { readBoundedFile(p, 10, "the test file"); });
  EXPECT_TRUE(has(msg, p + ": the test file has 11 bytes: expected at most 10 bytes")) << msg;
}

TEST(BoundedFile, RefusesTheEndlessCharacterDevice) {
  const std::string msg = errorOf([&] { readBoundedFile("/dev/zero", kConfigFileLimit, "the file"); });
  EXPECT_TRUE(has(msg, "/dev/zero: the file is a character device: expected a regular file")) << msg;
}

TEST(BoundedFile, RefusesAFifoWithoutWaitingForAWriter) {
  test::HostileFiles files;
  const std::string fifo = files.fifo();
  const auto start = std::chrono::steady_clock::now();
  const std::string msg = errorOf([&] { readBoundedFile(fifo, kConfigFileLimit, "the file"); });
  EXPECT_TRUE(has(msg, fifo + ": the file is a FIFO: expected a regular file")) << msg;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

TEST(BoundedFile, RefusesADirectory) {
  test::HostileFiles files;
  const std::string dir = files.directory();
  const std::string msg = errorOf([&] { readBoundedFile(dir, kConfigFileLimit, "the file"); });
  EXPECT_TRUE(has(msg, dir + ": the file is a directory: expected a regular file")) << msg;
}

TEST(BoundedFile, NamesAMissingFileAndTheReason) {
  const std::string msg = errorOf([&] { readBoundedFile("no/such/file.txt", 10, "the file"); });
  EXPECT_TRUE(has(msg, "no/such/file.txt: cannot open the file: No such file or directory")) << msg;
}

TEST(BoundedParamFile, ConfigurationFromDevZeroIsAConfigErrorNotAHang) {
  const std::string msg = errorOf<ConfigError>([] { ParamNode::fromFile("/dev/zero"); });
  EXPECT_TRUE(has(msg, "/dev/zero: the configuration file is a character device: expected a regular file")) << msg;
}

TEST(BoundedParamFile, ConfigurationFromAFifoOrADirectoryIsAConfigError) {
  test::HostileFiles files;
  EXPECT_TRUE(has(errorOf<ConfigError>([&] { ParamNode::fromFile(files.fifo()); }), "is a FIFO"));
  EXPECT_TRUE(has(errorOf<ConfigError>([&] { ParamNode::fromFile(files.directory()); }), "is a directory"));
}

TEST(BoundedParamFile, YamlOverOneMebibyteIsRefusedBeforeItIsParsed) {
  test::HostileFiles files;
  const std::string p = files.sparse(kYamlFileLimit + 1);
  const std::string msg = errorOf<ConfigError>([&] { ParamNode::fromFile(p); });
  EXPECT_TRUE(has(msg, p + ": the configuration file has 1048577 bytes: expected at most 1048576 bytes (1 MiB)"))
      << msg;
}

TEST(BoundedParamFile, ASectionPathOfDevZeroNamesTheDevice) {
  test::HostileFiles files;
  const std::string p = files.text("flight.yaml", "simulator: /dev/zero\n");
  const ParamNode root = ParamNode::fromFile(p);
  const std::string msg = errorOf<ConfigError>([&] { root.childOrFile("simulator"); });
  EXPECT_TRUE(has(msg, p + ":1: key 'simulator' = '/dev/zero': expected a map, or the path of a YAML file")) << msg;
  EXPECT_TRUE(has(msg, "(/dev/zero: the configuration file is a character device: expected a regular file)")) << msg;
}

}  // namespace
}  // namespace agi
