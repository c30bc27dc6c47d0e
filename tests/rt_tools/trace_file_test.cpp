// Trace files: the writer's drain thread against live producers (run under TSan too), exact drop counts, and the
// reader's validation of damaged files.
#include "rt_tools/trace/trace_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "modules/core/params.hpp"
#include "modules/core/bounded_file.hpp"
#include "tests/support/hostile_files.hpp"
#include "rt_tools/child_process.hpp"
#include "rt_tools/trace/tracer.hpp"
#include "tests/rt_tools/trace_synthetic.hpp"
#include "tests/support/config_error.hpp"

namespace agi::trace {
namespace {

std::vector<unsigned char> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void writeBytes(const std::string& path, const std::vector<unsigned char>& b) {
  // A new file rather than a truncated one: ext4 flushes a file truncated and rewritten at close (auto_da_alloc).
  std::filesystem::remove(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// The message of the TraceFormatError that reading `path` throws ("" when it reads).
std::string readError(const std::string& path, TraceReadOptions options = {}) {
  try {
    TraceReader::read(path, options);
  } catch (const TraceFormatError& e) {
    return e.what();
  }
  return "";
}

class TraceFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(dir_.error().empty()) << dir_.error();
    Tracer::instance().setEnabled(false);
    Tracer::instance().resetForTest();
  }
  void TearDown() override {
    Tracer::instance().setEnabled(false);
    Tracer::instance().resetForTest();
  }
  std::string file(const std::string& name) const { return dir_.file(name); }

  // A small valid file: one thread, `n` records with id = index, event cycling through every event.
  std::string smallFile(const std::string& name, std::size_t n) {
    const std::string path = file(name);
    TraceEncoder enc;
    EXPECT_TRUE(enc.open(path, 100, 200, 20'000)) << enc.error();
    enc.thread(0, 64, "executive");
    enc.metadata("config", "race");
    std::vector<Record> r;
    for (std::size_t i = 0; i < n; ++i) {
      r.push_back(Record{static_cast<std::int64_t>(1000 + i), static_cast<std::int64_t>(i * 7), i,
                         static_cast<std::uint16_t>(i % kEventCount), 0, static_cast<std::uint32_t>(i)});
    }
    for (std::size_t i = 0; i < n; i += 5) enc.records(r.data() + i, std::min<std::size_t>(5, n - i));
    enc.footer(5000, {{0, n, n, 0}});
    EXPECT_TRUE(enc.close());
    return path;
  }

  rt::TempDir dir_{"agi_trace_test"};
};

TEST_F(TraceFileTest, EncodedRecordsReadBackBitForBit) {
  const std::string path = smallFile("small.agitrace", 23);
  const TraceData t = TraceReader::read(path);
  EXPECT_TRUE(t.complete);
  EXPECT_TRUE(t.warnings.empty());
  EXPECT_EQ(t.version, kTraceVersion);
  EXPECT_EQ(t.monotonic_start_ns, 100);
  EXPECT_EQ(t.realtime_start_ns, 200);
  EXPECT_EQ(t.monotonic_stop_ns, 5000);
  EXPECT_EQ(t.drain_period_us, 20'000u);
  ASSERT_EQ(t.event_names.size(), kEventCount);
  EXPECT_EQ(t.event_names[static_cast<int>(Event::kThrustReached)], "thrust_reached");
  ASSERT_EQ(t.threads.size(), 1u);
  EXPECT_EQ(t.threads[0].name, "executive");
  EXPECT_EQ(t.threads[0].capacity, 64u);
  EXPECT_EQ(t.threads[0].records, 23u);
  ASSERT_NE(t.meta("config"), nullptr);
  EXPECT_EQ(*t.meta("config"), "race");
  ASSERT_EQ(t.records.size(), 23u);
  for (std::size_t i = 0; i < 23; ++i) {
    const Record& r = t.records[i];
    EXPECT_EQ(r.t_ns, static_cast<std::int64_t>(1000 + i));
    EXPECT_EQ(r.sim_ns, static_cast<std::int64_t>(i * 7));
    EXPECT_EQ(r.id, i);
    EXPECT_EQ(r.event, i % kEventCount);
    EXPECT_EQ(r.arg, i);
  }
}

TEST_F(TraceFileTest, FileLayoutIsLittleEndianWithMagicVersionAndChunks) {
  const std::string path = smallFile("layout.agitrace", 1);
  const auto b = readBytes(path);
  ASSERT_GE(b.size(), 28u);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 8), "AGITRACE");
  EXPECT_EQ(b[8], 2);   // version 2, little-endian
  EXPECT_EQ(b[9], 0);
  EXPECT_EQ(b[10], 32); // record bytes
  EXPECT_EQ(b[16], 1);  // first chunk: header
  const std::uint32_t len = b[20] | (b[21] << 8) | (b[22] << 16) | (static_cast<std::uint32_t>(b[23]) << 24);
  const std::uint32_t crc = b[24] | (b[25] << 8) | (b[26] << 16) | (static_cast<std::uint32_t>(b[27]) << 24);
  EXPECT_EQ(crc, crc32(b.data() + 28, len));
  // The header's first field: CLOCK_MONOTONIC at start = 100.
  EXPECT_EQ(b[28], 100);
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string s = "123456789";  // CRC-32/IEEE check value 0xCBF43926
  EXPECT_EQ(crc32(reinterpret_cast<const unsigned char*>(s.data()), s.size()), 0xCBF43926u);
}

TEST_F(TraceFileTest, WriterDrainsLiveProducersWithoutLosingOrReorderingRecords) {
  // Three producers push while the writer drains every millisecond; each thread's records reach the file in
  // order, and every record is either in the file or counted as dropped.
  constexpr int kThreads = 3;
  constexpr std::uint64_t kPerThread = 20000;
  const std::string path = file("live.agitrace");
  TraceWriterOptions options;
  options.drain_period_ms = 1;
  options.block_records = 1000;
  TraceWriter writer(options);
  writer.setMetadata("config", "before-start");
  writer.start(path);
  EXPECT_TRUE(Tracer::instance().enabled());
  std::atomic<int> attached{0};
  std::vector<std::thread> producers;
  for (int k = 0; k < kThreads; ++k) {
    producers.emplace_back([k, &attached] {
      Tracer::instance().attachThisThread("producer " + std::to_string(k), 1024);
      attached.fetch_add(1);
      for (std::uint64_t i = 0; i < kPerThread; ++i) {
        point(Event::kSensorIn, i, static_cast<std::int64_t>(k), static_cast<std::uint32_t>(k));
        if (i % 256 == 0) std::this_thread::yield();
      }
    });
  }
  for (auto& p : producers) p.join();
  writer.setMetadata("rate_hz", "500");
  writer.setMetadata("config", "after");  // replaces the first value
  ASSERT_TRUE(writer.stop()) << writer.error();
  EXPECT_FALSE(Tracer::instance().enabled());
  EXPECT_EQ(writer.bytesWritten(), std::filesystem::file_size(path));

  const TraceData t = TraceReader::read(path);
  ASSERT_TRUE(t.complete);
  ASSERT_EQ(t.threads.size(), static_cast<std::size_t>(kThreads));
  EXPECT_EQ(writer.recordsWritten(), t.records.size());
  std::vector<std::vector<std::uint64_t>> ids(kThreads);
  for (const Record& r : t.records) {
    ASSERT_LT(r.thread, kThreads);
    EXPECT_EQ(r.event, static_cast<std::uint16_t>(Event::kSensorIn));
    EXPECT_EQ(r.arg, static_cast<std::uint32_t>(t.threads[r.thread].name.back() - '0'));
    ids[r.thread].push_back(r.id);
  }
  for (const TraceThread& th : t.threads) {
    ASSERT_TRUE(th.has_counts);
    EXPECT_EQ(th.records, th.pushed) << th.name;        // everything pushed was drained
    EXPECT_EQ(th.pushed + th.dropped, kPerThread) << th.name;  // and nothing is unaccounted for
    const auto& v = ids[th.index];
    for (std::size_t i = 1; i < v.size(); ++i) ASSERT_LT(v[i - 1], v[i]) << th.name << " out of order at " << i;
  }
  ASSERT_NE(t.meta("config"), nullptr);
  EXPECT_EQ(*t.meta("config"), "after");
  ASSERT_NE(t.meta("rate_hz"), nullptr);
  EXPECT_EQ(*t.meta("rate_hz"), "500");
}

TEST_F(TraceFileTest, AFullRingDropsExactlyTheRecordsThatDoNotFit) {
  ThreadRing& ring = Tracer::instance().attachThisThread("small ring", 8);
  ASSERT_EQ(ring.capacity(), 8u);
  Tracer::instance().setEnabled(true);
  for (std::uint64_t i = 0; i < 20; ++i) point(Event::kTickBegin, i);
  EXPECT_EQ(ring.written(), 8u);
  EXPECT_EQ(ring.dropped(), 12u);
  const std::string path = file("drops.agitrace");
  TraceWriter writer;
  writer.start(path);
  // After the drain made room, the ring takes records again.
  for (std::uint64_t i = 100; i < 103; ++i) point(Event::kTickEnd, i);
  ASSERT_TRUE(writer.stop());
  Tracer::detachThisThread();
  const TraceData t = TraceReader::read(path);
  ASSERT_EQ(t.threads.size(), 1u);
  EXPECT_EQ(t.threads[0].dropped, 12u);
  EXPECT_EQ(t.droppedTotal(), 12u);
  // The eight that fitted are the first eight, then whatever came after start().
  ASSERT_GE(t.records.size(), 8u);
  for (std::uint64_t i = 0; i < 8; ++i) EXPECT_EQ(t.records[i].id, i);
  EXPECT_EQ(t.threads[0].pushed, t.records.size());
}

TEST_F(TraceFileTest, AWriterThatIsNeverGivenRecordsStillWritesAValidFile) {
  const std::string path = file("empty.agitrace");
  {
    TraceWriter writer;
    writer.start(path);
  }  // the destructor stops it
  const TraceData t = TraceReader::read(path);
  EXPECT_TRUE(t.complete);
  EXPECT_TRUE(t.records.empty());
}

TEST_F(TraceFileTest, OnlyOneWriterRunsAtATime) {
  TraceWriter a;
  a.start(file("a.agitrace"));
  TraceWriter b;
  EXPECT_THROW(b.start(file("b.agitrace")), std::logic_error);
  EXPECT_TRUE(a.stop());
  b.start(file("b.agitrace"));
  EXPECT_TRUE(b.stop());
}

TEST_F(TraceFileTest, AnUnwritablePathIsReportedWithThePath) {
  TraceWriter w;
  const std::string path = file("no/such/dir/x.agitrace");
  try {
    w.start(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(w.running());
  TraceWriter again;  // the failed start left no writer registered
  again.start(file("ok.agitrace"));
  EXPECT_TRUE(again.stop());
}

TEST_F(TraceFileTest, BadMagicNamesFileOffsetAndExpectation) {
  const std::string path = smallFile("magic.agitrace", 3);
  auto b = readBytes(path);
  b[0] = 'X';
  writeBytes(path, b);
  const std::string err = readError(path);
  EXPECT_NE(err.find(path + ": byte 0: expected the magic 'AGITRACE', got 'XGITRACE'"), std::string::npos) << err;
}

TEST_F(TraceFileTest, UnknownVersionIsAnError) {
  const std::string path = smallFile("version.agitrace", 3);
  auto b = readBytes(path);
  b[8] = 9;
  writeBytes(path, b);
  const std::string err = readError(path);
  EXPECT_NE(err.find(path + ": byte 8: unknown version 9 (this build reads versions 1 to 2)"), std::string::npos) << err;
}

TEST_F(TraceFileTest, AFlippedBitIsAChecksumMismatchAtItsChunk) {
  const std::string path = smallFile("flip.agitrace", 10);
  auto b = readBytes(path);
  b[b.size() - 60] ^= 0x10;  // inside the last records chunk or the footer
  writeBytes(path, b);
  const std::string err = readError(path);
  EXPECT_NE(err.find(path + ": byte "), std::string::npos) << err;
  EXPECT_NE(err.find("checksum mismatch"), std::string::npos) << err;
}

TEST_F(TraceFileTest, EveryTruncationReadsAPrefixWithAWarningOrFailsInThePreamble) {
  const std::string full = smallFile("full.agitrace", 12);
  const auto b = readBytes(full);
  const TraceData whole = TraceReader::read(full);
  const std::size_t header_end = 28 + (b[20] | (b[21] << 8));  // preamble, chunk head, header payload
  std::size_t warned = 0;
  for (std::size_t n = 0; n < b.size(); ++n) {
    const std::string path = file("cut.agitrace");
    writeBytes(path, std::vector<unsigned char>(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n)));
    TraceData t;
    try {
      t = TraceReader::read(path);
    } catch (const TraceFormatError& e) {
      // Only a file without a complete header cannot be read at all.
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path + ": byte "), std::string::npos) << msg;
      EXPECT_LT(n, header_end) << "cut at " << n << ": " << msg;
      continue;
    }
    ++warned;
    EXPECT_GE(n, header_end);
    EXPECT_FALSE(t.complete) << n;
    ASSERT_EQ(t.warnings.size(), 1u) << n;
    EXPECT_NE(t.warnings[0].find("no footer, the writer did not finish"), std::string::npos) << t.warnings[0];
    ASSERT_LE(t.records.size(), whole.records.size());
    for (std::size_t i = 0; i < t.records.size(); ++i) EXPECT_EQ(t.records[i].id, whole.records[i].id);
    // Strict reading refuses the same file.
    EXPECT_NE(readError(path, TraceReadOptions{false}).find("no footer"), std::string::npos) << n;
  }
  EXPECT_GT(warned, b.size() / 2);
}

TEST_F(TraceFileTest, TruncatedBlockIsReportedWithItsOffsetAndSizes) {
  const std::string path = smallFile("trunc.agitrace", 12);
  const auto b = readBytes(path);
  ASSERT_GT(b.size(), 100u);
  // Cut inside the last records chunk (12 + 4 + 2 x 32 bytes), before the footer (12 + 36 bytes).
  writeBytes(path, std::vector<unsigned char>(b.begin(), b.end() - 100));
  const TraceData t = TraceReader::read(path);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find("the file ends inside a records chunk (expected "), std::string::npos)
      << t.warnings[0];
  EXPECT_EQ(t.records.size(), 10u);  // two complete blocks of five
  EXPECT_NE(t.warnings[0].find("read 2 complete record blocks (10 records)"), std::string::npos) << t.warnings[0];
}

TEST_F(TraceFileTest, EventIdOutOfRangeIsAnError) {
  const std::string path = file("event.agitrace");
  TraceEncoder enc;
  ASSERT_TRUE(enc.open(path, 0, 0, 1000));
  enc.thread(0, 8, "t");
  const Record r{1, 2, 3, 200, 0, 0};
  enc.records(&r, 1);
  enc.footer(0, {{0, 1, 1, 0}});
  ASSERT_TRUE(enc.close());
  const std::string err = readError(path);
  EXPECT_NE(err.find("record 0 of the block: event id 200 out of range (the file names " +
                     std::to_string(kEventCount) + " events)"),
            std::string::npos)
      << err;
  EXPECT_EQ(err.rfind(path + ": byte ", 0), 0u) << err;
}

TEST_F(TraceFileTest, RecordsOfUndeclaredThreadsAndWrongFooterCountsAreErrors) {
  {
    const std::string path = file("thread.agitrace");
    TraceEncoder enc;
    ASSERT_TRUE(enc.open(path, 0, 0, 1000));
    enc.thread(0, 8, "t");
    const Record r{1, 2, 3, 0, 1, 0};
    enc.records(&r, 1);
    ASSERT_TRUE(enc.close());
    EXPECT_NE(readError(path).find("thread 1 not declared"), std::string::npos) << readError(path);
  }
  {
    const std::string path = file("footer.agitrace");
    TraceEncoder enc;
    ASSERT_TRUE(enc.open(path, 0, 0, 1000));
    enc.thread(0, 8, "t");
    const Record r{1, 2, 3, 0, 0, 0};
    enc.records(&r, 1);
    enc.footer(0, {{0, 2, 2, 0}});
    ASSERT_TRUE(enc.close());
    EXPECT_NE(readError(path).find("the footer says thread 0 ('t') has 2 records in the file, the blocks hold 1"),
              std::string::npos)
        << readError(path);
  }
}

TEST_F(TraceFileTest, BytesAfterTheFooterAreAnError) {
  const std::string path = smallFile("tail.agitrace", 3);
  auto b = readBytes(path);
  const std::size_t size = b.size();
  b.push_back(0);
  writeBytes(path, b);
  EXPECT_NE(readError(path).find(": byte " + std::to_string(size) + ": expected the end of the file after the footer"),
            std::string::npos)
      << readError(path);
}

TEST_F(TraceFileTest, AMissingFileAndANonTraceFileAreNamed) {
  EXPECT_NE(readError(file("missing.agitrace")).find("missing.agitrace: cannot open"), std::string::npos);
  const std::string path = file("short.txt");
  writeBytes(path, {'h', 'i'});
  EXPECT_NE(readError(path).find(path + ": byte 0: expected a 16-byte preamble"), std::string::npos)
      << readError(path);
}

TEST_F(TraceFileTest, SyntheticFlightRoundTripsThroughTheFile) {
  test::SyntheticFlight f;
  f.ticks = 300;
  const std::string path = file("synthetic.agitrace");
  std::string error;
  ASSERT_TRUE(test::writeSyntheticTrace(path, f, {{"period_ns", "2000000"}}, error)) << error;
  const TraceData t = TraceReader::read(path);
  const auto expected = test::syntheticRecords(f);
  ASSERT_EQ(t.records.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    ASSERT_EQ(std::memcmp(&t.records[i], &expected[i], sizeof(Record)), 0) << i;
  }
}

TEST(TraceWriterOptions, LoadsAndValidatesItsKeys) {
  const auto ok = TraceWriterOptions::fromParams(ParamNode::fromString("drain_period_ms: 10\nblock_records: 512\n", "t.yaml"));
  EXPECT_EQ(ok.drain_period_ms, 10);
  EXPECT_EQ(ok.block_records, 512u);
  const auto load = [](const std::string& yaml) {
    return [yaml] { TraceWriterOptions::fromParams(ParamNode::fromString(yaml, "t.yaml")); };
  };
  EXPECT_TRUE(agi::test::configError(load("drain_period_ms: 0\n"),
                                     {"t.yaml:1:", "drain_period_ms", "= '0': expected a drain period in [1, 1000] ms"}));
  EXPECT_TRUE(agi::test::configError(load("drain_period: 10\n"), {"t.yaml:1:", "drain_period", "is not known here"}));
}

TEST(BoundedTraceFile, ADirectoryAFifoAndAFileOverTheLimitAreRefusedNamingTheFile) {
  agi::test::HostileFiles files;
  const std::string dir = files.directory();
  EXPECT_NE(readError(dir).find(dir + ": the trace file is a directory: expected a regular file"), std::string::npos)
      << readError(dir);
  const std::string fifo = files.fifo();
  EXPECT_NE(readError(fifo).find(fifo + ": the trace file is a FIFO"), std::string::npos) << readError(fifo);
  const std::string huge = files.sparse(kLogFileLimit + 1, "huge.agitrace");
  EXPECT_NE(readError(huge).find("the trace file has 2147483649 bytes: expected at most 2147483648 bytes (2 GiB)"),
            std::string::npos)
      << readError(huge);
}

}  // namespace
}  // namespace agi::trace
