// TraceReader: a trace file read back and validated (the format is in trace_file.hpp).
#include <cstdio>
#include <cstring>

#include "modules/core/bounded_file.hpp"
#include "rt_tools/text_util.hpp"
#include "rt_tools/trace/trace_file.hpp"
#include "rt_tools/trace/trace_format.hpp"

namespace agi::trace {

using rt::detail::concat;
using namespace format;

const std::string* TraceData::meta(const std::string& key) const {
  for (const auto& [k, v] : metadata) {
    if (k == key) return &v;
  }
  return nullptr;
}

std::uint64_t TraceData::droppedTotal() const {
  std::uint64_t n = 0;
  for (const TraceThread& t : threads) n += t.dropped;
  return n;
}

namespace {

const char* chunkName(std::uint32_t type) {
  switch (static_cast<ChunkType>(type)) {
    case ChunkType::kHeader: return "header";
    case ChunkType::kThread: return "thread";
    case ChunkType::kRecords: return "records";
    case ChunkType::kMetadata: return "metadata";
    case ChunkType::kFooter: return "footer";
    case ChunkType::kClock: return "clock";
  }
  return "unknown";
}

[[noreturn]] void failAt(const std::string& path, std::size_t at, const std::string& msg) {
  throw TraceFormatError(concat({path, ": byte ", std::to_string(at), ": ", msg}));
}

// A trace is user input like any file: regular, and at most kLogFileLimit (modules/core/bounded_file.hpp).
std::string readWholeFile(const std::string& path) {
  try {
    return readBoundedFile(path, kLogFileLimit, "the trace file");
  } catch (const FileReadError& e) {
    throw TraceFormatError(e.what());
  }
}

// The file's chunks, one parse() per chunk; every field read is bounds-checked against its chunk (ShortRead).
class ChunkParser {
 public:
  ChunkParser(const std::string& path, TraceData& t) : path_(path), t_(t) {}

  void preamble(const std::string& file) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(file.data());
    const std::size_t size = file.size();
    if (size < kPreambleBytes) {
      fail(0, concat({"expected a 16-byte preamble (magic 'AGITRACE', version, record size), the file has ",
                      std::to_string(size), " bytes"}));
    }
    if (std::memcmp(bytes, kTraceMagic, sizeof kTraceMagic) != 0) {
      std::string got;
      for (std::size_t i = 0; i < 8; ++i) {
        const char c = static_cast<char>(bytes[i]);
        got += (c >= 0x20 && c < 0x7F) ? c : '?';
      }
      fail(0, concat({"expected the magic 'AGITRACE', got '", got, "' (not an agi trace file)"}));
    }
    t_.version = rt::loadLe<std::uint16_t>(bytes + 8);
    if (t_.version < kTraceOldestVersion || t_.version > kTraceVersion) {
      fail(8, concat({"unknown version ", std::to_string(t_.version), " (this build reads versions ",
                      std::to_string(kTraceOldestVersion), " to ", std::to_string(kTraceVersion), ")"}));
    }
    const auto record_bytes = rt::loadLe<std::uint16_t>(bytes + 10);
    if (record_bytes != kRecordBytes) {
      fail(10, concat({"expected 32-byte records, the file says ", std::to_string(record_bytes)}));
    }
  }

  /// One chunk's payload at `body`, checksum verified. Returns true for the footer.
  bool parse(std::size_t at, std::uint32_t type, const unsigned char* data, std::uint32_t length) {
    const std::size_t body = at + kChunkHeadBytes;
    const auto ctype = static_cast<ChunkType>(type);
    if (!have_header_ && ctype != ChunkType::kHeader) {
      fail(at, concat({"expected the header chunk first, got a ", chunkName(type), " chunk"}));
    }
    if (expect_clock_ && ctype != ChunkType::kClock) {
      fail(at, concat({"expected the clock chunk right after a header whose stamps are counter ticks, got a ",
                       chunkName(type), " chunk"}));
    }
    rt::ByteReader p(data, length, body);
    try {
      switch (ctype) {
        case ChunkType::kHeader: header(at, p); break;
        case ChunkType::kClock: clock(at, p); break;
        case ChunkType::kThread: thread(body, p); break;
        case ChunkType::kRecords: records(body, length, p); break;
        case ChunkType::kMetadata: metadata(p); break;
        case ChunkType::kFooter: footer(p); break;
      }
    } catch (const rt::ShortRead& e) {
      fail(e.offset(), concat({"expected ", std::to_string(e.needed()), " bytes of ", e.field(), " in the ",
                               chunkName(type), " chunk, ", std::to_string(e.left()), " left in it"}));
    }
    if (!p.atEnd()) {
      fail(p.offset(), concat({"the ", chunkName(type), " chunk ends here but its length says ",
                               std::to_string(p.left()), " more bytes"}));
    }
    return ctype == ChunkType::kFooter;
  }

  bool haveHeader() const { return have_header_; }
  std::size_t blocks() const { return blocks_; }
  [[noreturn]] void fail(std::size_t at, const std::string& msg) const { failAt(path_, at, msg); }

 private:
  void header(std::size_t at, rt::ByteReader& p) {
    if (have_header_) fail(at, "a second header chunk (expected one, first)");
    have_header_ = true;
    t_.monotonic_start_ns = p.i64("monotonic start");
    t_.realtime_start_ns = p.i64("realtime start");
    const std::size_t clock_at = p.offset();
    const auto clock = p.u32("clock id");
    const bool tsc_allowed = t_.version >= 2;
    if (clock == static_cast<std::uint32_t>(ClockSource::kTsc) && tsc_allowed) {
      t_.clock = ClockSource::kTsc;
      expect_clock_ = true;
    } else if (clock != static_cast<std::uint32_t>(ClockSource::kMonotonic)) {
      fail(clock_at, concat({"expected stamps of CLOCK_MONOTONIC (clock id 1)", tsc_allowed ? " or counter ticks (2)" : "",
                             ", got clock id ", std::to_string(clock)}));
    }
    t_.drain_period_us = p.u32("drain period");
    const auto n = p.u16("event count");
    for (std::uint16_t i = 0; i < n; ++i) {
      const std::size_t name_at = p.offset();
      const auto len = p.u8("event name length");
      std::string name = p.string(len, "event name");
      if (i < kEventCount && name != kEventNames[i]) {
        fail(name_at, concat({"event ", std::to_string(i), " is named '", name, "' in the file, '", kEventNames[i],
                              "' in this build (a renamed event is a new format version)"}));
      }
      t_.event_names.push_back(std::move(name));
    }
  }

  void clock(std::size_t at, rt::ByteReader& p) {
    if (!expect_clock_) {
      fail(at, t_.version < 2 ? "a clock chunk in a version-1 file (they have none)"
                              : "a clock chunk in a trace whose stamps are not counter ticks, or a second one");
    }
    expect_clock_ = false;
    TscCalibration& c = t_.calibration;
    c.tsc0 = p.i64("counter at t0");
    c.ns0 = p.i64("monotonic at t0");
    const std::size_t mult_at = p.offset();
    c.mult = p.u64("mult");
    c.shift = p.u32("shift");
    c.window_us = p.u32("calibration window");
    if (!c.finish()) {
      fail(mult_at, concat({"expected a counter rate (mult > 0, shift <= 63), got mult ", std::to_string(c.mult),
                            ", shift ", std::to_string(c.shift)}));
    }
  }

  void thread(std::size_t body, rt::ByteReader& p) {
    const auto index = p.u16("thread index");
    const auto capacity = p.u32("ring capacity");
    const auto len = p.u16("thread name length");
    std::string name = p.string(len, "thread name");
    if (!p.atEnd()) return;  // parse() names the extra bytes
    if (index != t_.threads.size()) {
      fail(body, concat({"expected thread index ", std::to_string(t_.threads.size()),
                         " (threads are declared in order, once), got ", std::to_string(index)}));
    }
    TraceThread th;
    th.index = index;
    th.name = std::move(name);
    th.capacity = capacity;
    t_.threads.push_back(std::move(th));
  }

  void records(std::size_t body, std::uint32_t length, rt::ByteReader& p) {
    const auto n = p.u32("record count");
    const std::uint64_t expected = 4 + static_cast<std::uint64_t>(n) * kRecordBytes;
    if (length != expected) {
      fail(body, concat({"records chunk of ", std::to_string(length), " bytes says ", std::to_string(n),
                         " records: expected 4 + 32 n = ", std::to_string(expected), " bytes"}));
    }
    const unsigned char* rp = p.bytes(static_cast<std::size_t>(n) * kRecordBytes, "records");
    const bool tsc = t_.clock == ClockSource::kTsc;
    for (std::uint32_t i = 0; i < n; ++i) {
      Record r = loadRecord(rp + static_cast<std::size_t>(i) * kRecordBytes);
      const std::size_t rec_at = body + 4 + static_cast<std::size_t>(i) * kRecordBytes;
      const std::string which = concat({"record ", std::to_string(i), " of the block: "});
      if (r.event >= t_.event_names.size()) {
        fail(rec_at + 24, concat({which, "event id ", std::to_string(r.event), " out of range (the file names ",
                                  std::to_string(t_.event_names.size()), " events)"}));
      }
      if (r.event >= kEventCount) {
        fail(rec_at + 24, concat({which, "event '", t_.event_names[r.event], "' (id ", std::to_string(r.event),
                                  ") is unknown to this build (it knows ", std::to_string(kEventCount), " events)"}));
      }
      if (r.thread >= t_.threads.size()) {
        fail(rec_at + 26, concat({which, "thread ", std::to_string(r.thread), " not declared (",
                                  std::to_string(t_.threads.size()), " threads so far)"}));
      }
      if (tsc) r.t_ns = t_.calibration.toNs(r.t_ns);
      ++t_.threads[r.thread].records;
      t_.records.push_back(r);
    }
    ++blocks_;
  }

  void metadata(rt::ByteReader& p) {
    const auto klen = p.u16("key length");
    std::string key = p.string(klen, "key");
    const auto vlen = p.u32("value length");
    std::string value = p.string(vlen, "value");
    if (!p.atEnd()) return;  // parse() names the extra bytes
    for (auto& kv : t_.metadata) {
      if (kv.first == key) {
        kv.second = std::move(value);
        return;
      }
    }
    t_.metadata.emplace_back(std::move(key), std::move(value));
  }

  void footer(rt::ByteReader& p) {
    t_.monotonic_stop_ns = p.i64("monotonic stop");
    const auto n = p.u16("thread count");
    for (std::uint16_t i = 0; i < n; ++i) {
      const std::size_t entry_at = p.offset();
      const auto index = p.u16("thread index");
      const auto records = p.u64("records");
      const auto pushed = p.u64("pushed");
      const auto dropped = p.u64("dropped");
      if (index >= t_.threads.size()) {
        fail(entry_at, concat({"footer counts for thread ", std::to_string(index), ", which was never declared"}));
      }
      TraceThread& th = t_.threads[index];
      if (th.records != records) {
        fail(entry_at + 2, concat({"the footer says thread ", std::to_string(index), " ('", th.name, "') has ",
                                   std::to_string(records), " records in the file, the blocks hold ",
                                   std::to_string(th.records)}));
      }
      th.has_counts = true;
      th.pushed = pushed;
      th.dropped = dropped;
    }
  }

  const std::string& path_;
  TraceData& t_;
  bool have_header_{false};
  bool expect_clock_{false};  // a TSC header was read, its clock chunk not yet
  std::size_t blocks_{0};
};

}  // namespace

TraceData TraceReader::read(const std::string& path, const TraceReadOptions& options) {
  const std::string file = readWholeFile(path);
  const auto* bytes = reinterpret_cast<const unsigned char*>(file.data());
  TraceData t;
  t.path = path;
  ChunkParser parser(path, t);
  parser.preamble(file);
  const auto fail = [&parser](std::size_t at, const std::string& msg) { parser.fail(at, msg); };

  const std::size_t size = file.size();
  t.records.reserve(size / kRecordBytes);  // an upper bound: one allocation, no copies while blocks append
  std::size_t at = kPreambleBytes;
  std::size_t last_complete = at;
  const auto unfinished = [&](const std::string& why) {
    if (!parser.haveHeader()) fail(at, concat({why, " before the header was complete (not a readable trace)"}));
    std::string msg = concat({path, ": byte ", std::to_string(at), ": ", why,
                              ": no footer, the writer did not finish; read ", std::to_string(parser.blocks()),
                              " complete record blocks (", std::to_string(t.records.size()),
                              " records) up to byte ", std::to_string(last_complete)});
    if (!options.allow_unfinished) throw TraceFormatError(msg);
    t.warnings.push_back(std::move(msg));
  };

  const auto last_type = static_cast<std::uint32_t>(t.version >= 2 ? ChunkType::kClock : ChunkType::kFooter);
  while (true) {
    if (at == size) {
      if (!parser.haveHeader()) fail(at, "expected the header chunk after the preamble, the file ends");
      unfinished("the file ends after a complete chunk");
      break;
    }
    if (size - at < kChunkHeadBytes) {
      unfinished(concat({"the file ends inside a chunk head (expected 12 bytes, ", std::to_string(size - at),
                         " left)"}));
      break;
    }
    const unsigned char* head = bytes + at;
    const auto type = rt::loadLe<std::uint32_t>(head);
    const auto length = rt::loadLe<std::uint32_t>(head + 4);
    const auto crc = rt::loadLe<std::uint32_t>(head + 8);
    if (type < static_cast<std::uint32_t>(ChunkType::kHeader) || type > last_type) {
      fail(at, concat({"expected a chunk type in [1, ", std::to_string(last_type),
                       "] (header, thread, records, metadata, footer", t.version >= 2 ? ", clock" : "", "), got ",
                       std::to_string(type)}));
    }
    if (length > kMaxChunkBytes) {
      fail(at + 4, concat({"implausible ", chunkName(type), " chunk length ", std::to_string(length),
                           " bytes (at most ", std::to_string(kMaxChunkBytes), ")"}));
    }
    if (size - at - kChunkHeadBytes < length) {
      unfinished(concat({"the file ends inside a ", chunkName(type), " chunk (expected ", std::to_string(length),
                         " bytes of payload, ", std::to_string(size - at - kChunkHeadBytes), " left)"}));
      break;
    }
    const unsigned char* data = head + kChunkHeadBytes;
    const std::uint32_t actual = crc32(data, length);
    if (actual != crc) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "checksum mismatch in the %s chunk of %u bytes: stored %08x, computed %08x",
                    chunkName(type), length, crc, actual);
      fail(at + 8, concat({buf, " (corrupt file)"}));
    }
    const bool footer = parser.parse(at, type, data, length);
    at += kChunkHeadBytes + length;
    last_complete = at;
    if (footer) {
      t.complete = true;
      if (at != size) {
        fail(at, concat({"expected the end of the file after the footer, ", std::to_string(size - at),
                         " more bytes"}));
      }
      break;
    }
  }
  return t;
}

}  // namespace agi::trace
