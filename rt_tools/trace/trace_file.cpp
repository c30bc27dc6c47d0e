#include "rt_tools/trace/trace_file.hpp"

#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <type_traits>

#include "modules/core/params.hpp"
#include "rt_tools/text_util.hpp"
#include "rt_tools/trace/tracer.hpp"

namespace agi::trace {

using rt::detail::concat;

// ------------------------------------------------------------------------------------------------------------ crc32

namespace {

constexpr std::array<std::uint32_t, 256> makeCrcTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = makeCrcTable();

}  // namespace

std::uint32_t crc32(const unsigned char* data, std::size_t n, std::uint32_t crc) noexcept {
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = kCrcTable[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

// ------------------------------------------------------------------------------------------------ little-endian I/O

namespace {

constexpr std::size_t kPreambleBytes = 16;
constexpr std::size_t kChunkHeadBytes = 12;
constexpr std::size_t kRecordBytes = 32;
constexpr std::uint32_t kClockMonotonic = 1;  // Linux's CLOCK_MONOTONIC, named in the file for other readers
// A chunk larger than this is a corrupt length, not data (a records chunk holds at most 1 << 20 records, 32 MiB).
constexpr std::uint32_t kMaxChunkBytes = 64u << 20;

template <class T>
void put(std::vector<unsigned char>& out, T v) {
  static_assert(std::is_integral_v<T>);
  using U = std::make_unsigned_t<T>;
  U u = static_cast<U>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<unsigned char>(u & 0xFFu));
    if constexpr (sizeof(T) > 1) u = static_cast<U>(u >> 8);
  }
}

void putString16(std::vector<unsigned char>& out, const std::string& s) {
  const std::size_t n = s.size() < 0xFFFF ? s.size() : 0xFFFF;
  put<std::uint16_t>(out, static_cast<std::uint16_t>(n));
  out.insert(out.end(), s.begin(), s.begin() + static_cast<std::ptrdiff_t>(n));
}

void putRecord(unsigned char* p, const Record& r) {
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(p, &r, kRecordBytes);  // the struct's layout is the file's (static_assert in trace_event.hpp)
  } else {
    std::vector<unsigned char> tmp;
    put(tmp, r.t_ns);
    put(tmp, r.sim_ns);
    put(tmp, r.id);
    put(tmp, r.event);
    put(tmp, r.thread);
    put(tmp, r.arg);
    std::memcpy(p, tmp.data(), kRecordBytes);
  }
}

template <class T>
T get(const unsigned char* p) {
  using U = std::make_unsigned_t<T>;
  U u = 0;
  for (std::size_t i = sizeof(T); i-- > 0;) {
    if constexpr (sizeof(T) > 1) u = static_cast<U>(u << 8);
    u = static_cast<U>(u | p[i]);
  }
  return static_cast<T>(u);
}

Record getRecord(const unsigned char* p) {
  Record r{};
  r.t_ns = get<std::int64_t>(p);
  r.sim_ns = get<std::int64_t>(p + 8);
  r.id = get<std::uint64_t>(p + 16);
  r.event = get<std::uint16_t>(p + 24);
  r.thread = get<std::uint16_t>(p + 26);
  r.arg = get<std::uint32_t>(p + 28);
  return r;
}

std::int64_t clockNs(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

// ------------------------------------------------------------------------------------------------ TraceWriterOptions

TraceWriterOptions TraceWriterOptions::fromParams(const ParamNode& node) {
  TraceWriterOptions o;
  o.drain_period_ms = node.get<int>("drain_period_ms", o.drain_period_ms);
  node.require(o.drain_period_ms >= 1 && o.drain_period_ms <= 1000, "drain_period_ms",
               "a drain period in [1, 1000] ms");
  const int block = node.get<int>("block_records", static_cast<int>(o.block_records));
  node.require(block >= 1 && block <= (1 << 20), "block_records", "records per block in [1, 1048576]");
  o.block_records = static_cast<std::uint32_t>(block);
  node.finish();
  return o;
}

// ------------------------------------------------------------------------------------------------------ TraceEncoder

TraceEncoder::~TraceEncoder() {
  if (file_ != nullptr) std::fclose(file_);
}

bool TraceEncoder::open(const std::string& path, std::int64_t monotonic_start_ns, std::int64_t realtime_start_ns,
                        std::uint32_t drain_period_us) {
  path_ = path;
  error_.clear();
  bytes_ = 0;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    error_ = concat({path, ": cannot create the trace file: ", std::strerror(errno)});
    return false;
  }
  unsigned char preamble[kPreambleBytes] = {};
  std::memcpy(preamble, kTraceMagic, sizeof kTraceMagic);
  preamble[8] = static_cast<unsigned char>(kTraceVersion & 0xFFu);
  preamble[9] = static_cast<unsigned char>(kTraceVersion >> 8);
  preamble[10] = static_cast<unsigned char>(kRecordBytes);  // 32: the high byte and the reserved u32 stay 0
  raw(preamble, sizeof preamble);

  std::vector<unsigned char> p;
  put<std::int64_t>(p, monotonic_start_ns);
  put<std::int64_t>(p, realtime_start_ns);
  put<std::uint32_t>(p, kClockMonotonic);
  put<std::uint32_t>(p, drain_period_us);
  put<std::uint16_t>(p, kEventCount);
  for (const char* name : kEventNames) {
    const std::size_t n = std::strlen(name);
    put<std::uint8_t>(p, static_cast<std::uint8_t>(n));
    for (std::size_t i = 0; i < n; ++i) p.push_back(static_cast<unsigned char>(name[i]));
  }
  chunk(ChunkType::kHeader, p);
  return !failed();
}

void TraceEncoder::thread(std::uint16_t index, std::uint32_t capacity, const std::string& name) {
  std::vector<unsigned char> p;
  put<std::uint16_t>(p, index);
  put<std::uint32_t>(p, capacity);
  putString16(p, name);
  chunk(ChunkType::kThread, p);
}

void TraceEncoder::records(const Record* r, std::size_t n) {
  if (n == 0) return;
  buffer_.resize(4 + n * kRecordBytes);
  buffer_[0] = static_cast<unsigned char>(n & 0xFFu);
  buffer_[1] = static_cast<unsigned char>((n >> 8) & 0xFFu);
  buffer_[2] = static_cast<unsigned char>((n >> 16) & 0xFFu);
  buffer_[3] = static_cast<unsigned char>((n >> 24) & 0xFFu);
  for (std::size_t i = 0; i < n; ++i) putRecord(buffer_.data() + 4 + i * kRecordBytes, r[i]);
  chunk(ChunkType::kRecords, buffer_);
}

void TraceEncoder::metadata(const std::string& key, const std::string& value) {
  std::vector<unsigned char> p;
  putString16(p, key);
  put<std::uint32_t>(p, static_cast<std::uint32_t>(value.size()));
  p.insert(p.end(), value.begin(), value.end());
  chunk(ChunkType::kMetadata, p);
}

void TraceEncoder::footer(std::int64_t monotonic_stop_ns, const std::vector<ThreadCounts>& threads) {
  std::vector<unsigned char> p;
  put<std::int64_t>(p, monotonic_stop_ns);
  put<std::uint16_t>(p, static_cast<std::uint16_t>(threads.size()));
  for (const ThreadCounts& t : threads) {
    put<std::uint16_t>(p, t.index);
    put<std::uint64_t>(p, t.records);
    put<std::uint64_t>(p, t.pushed);
    put<std::uint64_t>(p, t.dropped);
  }
  chunk(ChunkType::kFooter, p);
}

void TraceEncoder::chunk(ChunkType type, const std::vector<unsigned char>& payload) {
  unsigned char head[kChunkHeadBytes];
  const auto put32 = [&head](std::size_t at, std::uint32_t v) {
    for (std::size_t i = 0; i < 4; ++i) head[at + i] = static_cast<unsigned char>((v >> (8 * i)) & 0xFFu);
  };
  put32(0, static_cast<std::uint32_t>(type));
  put32(4, static_cast<std::uint32_t>(payload.size()));
  put32(8, crc32(payload.data(), payload.size()));
  raw(head, sizeof head);
  raw(payload.data(), payload.size());
}

void TraceEncoder::raw(const void* data, std::size_t n) {
  if (file_ == nullptr || failed() || n == 0) return;
  if (std::fwrite(data, 1, n, file_) != n) {
    error_ = concat({path_, ": writing the trace failed: ", std::strerror(errno)});
    return;
  }
  bytes_ += n;
}

void TraceEncoder::flush() {
  if (file_ != nullptr && !failed() && std::fflush(file_) != 0) {
    error_ = concat({path_, ": writing the trace failed: ", std::strerror(errno)});
  }
}

bool TraceEncoder::close() {
  if (file_ != nullptr) {
    if (std::fclose(file_) != 0 && !failed()) {
      error_ = concat({path_, ": closing the trace failed: ", std::strerror(errno)});
    }
    file_ = nullptr;
  }
  return !failed();
}

// ------------------------------------------------------------------------------------------------------- TraceWriter

namespace {
std::atomic<bool> g_writer_running{false};  // the rings have one consumer
}

TraceWriter::TraceWriter(TraceWriterOptions options) : options_(options) {
  if (options_.block_records < 1) options_.block_records = 1;
}

TraceWriter::~TraceWriter() {
  if (running_) stop();
}

void TraceWriter::start(const std::string& path) {
  if (running_) throw std::logic_error(concat({"TraceWriter: already writing ", path_}));
  bool expected = false;
  if (!g_writer_running.compare_exchange_strong(expected, true)) {
    throw std::logic_error("TraceWriter: another trace writer runs (the rings have one consumer)");
  }
  path_ = path;
  const std::int64_t mono = clockNs(CLOCK_MONOTONIC);
  const std::int64_t real = clockNs(CLOCK_REALTIME);
  if (!encoder_.open(path, mono, real, static_cast<std::uint32_t>(options_.drain_period_ms) * 1000u)) {
    const std::string why = encoder_.error();
    encoder_.close();
    g_writer_running.store(false);
    throw std::runtime_error(why);
  }
  block_.clear();
  block_.reserve(options_.block_records);
  in_file_.clear();
  records_.store(0, std::memory_order_relaxed);
  bytes_.store(encoder_.bytesWritten(), std::memory_order_relaxed);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = false;
    error_.clear();
  }
  drainOnce();  // rings and metadata that exist already, right after the header
  if (options_.enable_tracer) Tracer::instance().setEnabled(true);
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

bool TraceWriter::stop() {
  if (!running_) return error().empty();
  if (options_.enable_tracer) Tracer::instance().setEnabled(false);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
  running_ = false;

  drainOnce();
  std::vector<TraceEncoder::ThreadCounts> counts;
  Tracer::instance().forEachRing([&](const ThreadRing& ring) {
    if (ring.index() < in_file_.size()) {
      counts.push_back({ring.index(), in_file_[ring.index()], ring.written(), ring.dropped()});
    }
  });
  encoder_.footer(clockNs(CLOCK_MONOTONIC), counts);
  encoder_.close();
  bytes_.store(encoder_.bytesWritten(), std::memory_order_relaxed);
  g_writer_running.store(false);
  std::lock_guard<std::mutex> lock(mutex_);
  if (error_.empty() && encoder_.failed()) error_ = encoder_.error();
  return error_.empty();
}

void TraceWriter::setMetadata(const std::string& key, const std::string& value) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_metadata_.emplace_back(key, value);
}

std::string TraceWriter::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

void TraceWriter::run() {
  const auto period = std::chrono::milliseconds(options_.drain_period_ms);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, period, [this] { return stop_; });
    if (stop_) break;
    lock.unlock();
    drainOnce();
    lock.lock();
  }
}

void TraceWriter::declareNewRings() {
  std::vector<std::pair<std::uint32_t, std::string>> fresh;
  const std::size_t known = in_file_.size();
  Tracer::instance().forEachRing([&](const ThreadRing& ring) {
    if (ring.index() >= known) fresh.emplace_back(static_cast<std::uint32_t>(ring.capacity()), ring.name());
  });
  for (const auto& [capacity, name] : fresh) {
    encoder_.thread(static_cast<std::uint16_t>(in_file_.size()), capacity, name);
    in_file_.push_back(0);
  }
}

void TraceWriter::drainOnce() {
  // New rings first (also those without records yet: their names belong in the file).
  declareNewRings();
  const auto flushBlock = [this](std::vector<Record>& block) {
    encoder_.records(block.data(), block.size());
    records_.fetch_add(block.size(), std::memory_order_relaxed);
    block.clear();
  };
  Tracer::instance().drain([&](const ThreadRing& ring, const Record* r, std::size_t n) {
    if (ring.index() >= in_file_.size()) {
      // Attached since declareNewRings(): its records wait in late_ until it is declared (forEachRing cannot run
      // inside drain: both take the tracer's lock).
      late_.insert(late_.end(), r, r + n);
      return;
    }
    in_file_[ring.index()] += n;
    for (std::size_t i = 0; i < n; ++i) {
      block_.push_back(r[i]);
      if (block_.size() >= options_.block_records) flushBlock(block_);
    }
  });
  if (!block_.empty()) flushBlock(block_);
  if (!late_.empty()) {
    declareNewRings();
    for (const Record& r : late_) {
      if (r.thread < in_file_.size()) ++in_file_[r.thread];
      block_.push_back(r);
      if (block_.size() >= options_.block_records) flushBlock(block_);
    }
    late_.clear();
    if (!block_.empty()) flushBlock(block_);
  }
  std::vector<std::pair<std::string, std::string>> meta;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    meta.swap(pending_metadata_);
  }
  for (const auto& [k, v] : meta) encoder_.metadata(k, v);
  encoder_.flush();
  bytes_.store(encoder_.bytesWritten(), std::memory_order_relaxed);
  if (encoder_.failed()) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error_.empty()) error_ = encoder_.error();
  }
}

// --------------------------------------------------------------------------------------------------------- TraceData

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

// ------------------------------------------------------------------------------------------------------- TraceReader

namespace {

const char* chunkName(std::uint32_t type) {
  switch (static_cast<ChunkType>(type)) {
    case ChunkType::kHeader: return "header";
    case ChunkType::kThread: return "thread";
    case ChunkType::kRecords: return "records";
    case ChunkType::kMetadata: return "metadata";
    case ChunkType::kFooter: return "footer";
  }
  return "unknown";
}

// Cursor over one chunk's payload; every read is bounds-checked against the payload.
class Payload {
 public:
  Payload(const std::string& file, const unsigned char* data, std::size_t size, std::size_t offset,
          const char* what)
      : file_(file), data_(data), size_(size), offset_(offset), what_(what) {}

  template <class T>
  T read(const char* field) {
    need(sizeof(T), field);
    const T v = get<T>(data_ + pos_);
    pos_ += sizeof(T);
    return v;
  }
  std::string string(std::size_t n, const char* field) {
    need(n, field);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  const unsigned char* bytes(std::size_t n, const char* field) {
    need(n, field);
    const unsigned char* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  void end() const {
    if (pos_ != size_) {
      fail(pos_, concat({"the ", what_, " chunk ends here but its length says ", std::to_string(size_ - pos_),
                         " more bytes"}));
    }
  }
  std::size_t offset() const { return offset_ + pos_; }
  [[noreturn]] void fail(std::size_t at, const std::string& msg) const {
    throw TraceFormatError(concat({file_, ": byte ", std::to_string(offset_ + at), ": ", msg}));
  }

 private:
  void need(std::size_t n, const char* field) const {
    if (size_ - pos_ < n) {
      fail(pos_, concat({"expected ", std::to_string(n), " bytes of ", field, " in the ", what_, " chunk, ",
                         std::to_string(size_ - pos_), " left in it"}));
    }
  }
  const std::string& file_;
  const unsigned char* data_;
  std::size_t size_;
  std::size_t offset_;  // of the payload in the file
  const char* what_;
  std::size_t pos_{0};
};

[[noreturn]] void failAt(const std::string& path, std::size_t at, const std::string& msg) {
  throw TraceFormatError(concat({path, ": byte ", std::to_string(at), ": ", msg}));
}

}  // namespace

TraceData TraceReader::read(const std::string& path, const TraceReadOptions& options) {
  const auto fail = [&path](std::size_t at, const std::string& msg) { failAt(path, at, msg); };
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw TraceFormatError(concat({path, ": cannot open the trace file: ", std::strerror(errno)}));
  const std::streamoff file_size = in.tellg();
  std::vector<unsigned char> bytes(file_size > 0 ? static_cast<std::size_t>(file_size) : 0);
  in.seekg(0);
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()))) {
    throw TraceFormatError(concat({path, ": reading the trace file failed"}));
  }

  TraceData t;
  t.path = path;
  const std::size_t size = bytes.size();
  if (size < kPreambleBytes) {
    fail(0, concat({"expected a 16-byte preamble (magic 'AGITRACE', version, record size), the file has ",
                    std::to_string(size), " bytes"}));
  }
  if (std::memcmp(bytes.data(), kTraceMagic, sizeof kTraceMagic) != 0) {
    std::string got;
    for (std::size_t i = 0; i < 8; ++i) {
      const char c = static_cast<char>(bytes[i]);
      got += (c >= 0x20 && c < 0x7F) ? c : '?';
    }
    fail(0, concat({"expected the magic 'AGITRACE', got '", got, "' (not an agi trace file)"}));
  }
  t.version = get<std::uint16_t>(bytes.data() + 8);
  if (t.version != kTraceVersion) {
    fail(8, concat({"unknown version ", std::to_string(t.version), " (this build reads version ",
                    std::to_string(kTraceVersion), ")"}));
  }
  const auto record_bytes = get<std::uint16_t>(bytes.data() + 10);
  if (record_bytes != kRecordBytes) {
    fail(10, concat({"expected 32-byte records, the file says ", std::to_string(record_bytes)}));
  }

  t.records.reserve(size / kRecordBytes);  // an upper bound: one allocation, no copies while blocks append
  bool have_header = false;
  std::size_t at = kPreambleBytes;
  std::size_t last_complete = at;
  std::size_t blocks = 0;
  const auto unfinished = [&](const std::string& why) {
    if (!have_header) fail(at, concat({why, " before the header was complete (not a readable trace)"}));
    std::string msg = concat({path, ": byte ", std::to_string(at), ": ", why,
                              ": no footer, the writer did not finish; read ", std::to_string(blocks),
                              " complete record blocks (", std::to_string(t.records.size()),
                              " records) up to byte ", std::to_string(last_complete)});
    if (!options.allow_unfinished) throw TraceFormatError(msg);
    t.warnings.push_back(std::move(msg));
  };

  while (true) {
    if (at == size) {
      if (!have_header) fail(at, "expected the header chunk after the preamble, the file ends");
      unfinished("the file ends after a complete chunk");
      break;
    }
    if (size - at < kChunkHeadBytes) {
      unfinished(concat({"the file ends inside a chunk head (expected 12 bytes, ", std::to_string(size - at),
                         " left)"}));
      break;
    }
    const unsigned char* head = bytes.data() + at;
    const auto type = get<std::uint32_t>(head);
    const auto length = get<std::uint32_t>(head + 4);
    const auto crc = get<std::uint32_t>(head + 8);
    if (type < static_cast<std::uint32_t>(ChunkType::kHeader) || type > static_cast<std::uint32_t>(ChunkType::kFooter)) {
      fail(at, concat({"expected a chunk type in [1, 5] (header, thread, records, metadata, footer), got ",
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
    const std::size_t body = at + kChunkHeadBytes;
    const unsigned char* data = bytes.data() + body;
    const std::uint32_t actual = crc32(data, length);
    if (actual != crc) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "checksum mismatch in the %s chunk of %u bytes: stored %08x, computed %08x",
                    chunkName(type), length, crc, actual);
      fail(at + 8, concat({buf, " (corrupt file)"}));
    }
    Payload p(path, data, length, body, chunkName(type));
    const auto ctype = static_cast<ChunkType>(type);
    if (!have_header && ctype != ChunkType::kHeader) {
      fail(at, concat({"expected the header chunk first, got a ", chunkName(type), " chunk"}));
    }
    bool footer = false;
    switch (ctype) {
      case ChunkType::kHeader: {
        if (have_header) fail(at, "a second header chunk (expected one, first)");
        have_header = true;
        t.monotonic_start_ns = p.read<std::int64_t>("monotonic start");
        t.realtime_start_ns = p.read<std::int64_t>("realtime start");
        const auto clock = p.read<std::uint32_t>("clock id");
        if (clock != kClockMonotonic) {
          p.fail(p.offset() - 4 - body, concat({"expected stamps of CLOCK_MONOTONIC (clock id 1), got clock id ",
                                                std::to_string(clock)}));
        }
        t.drain_period_us = p.read<std::uint32_t>("drain period");
        const auto n = p.read<std::uint16_t>("event count");
        for (std::uint16_t i = 0; i < n; ++i) {
          const std::size_t name_at = p.offset();
          const auto len = p.read<std::uint8_t>("event name length");
          std::string name = p.string(len, "event name");
          if (i < kEventCount && name != kEventNames[i]) {
            fail(name_at, concat({"event ", std::to_string(i), " is named '", name, "' in the file, '",
                                  kEventNames[i], "' in this build (a renamed event is a new format version)"}));
          }
          t.event_names.push_back(std::move(name));
        }
        p.end();
        break;
      }
      case ChunkType::kThread: {
        const auto index = p.read<std::uint16_t>("thread index");
        const auto capacity = p.read<std::uint32_t>("ring capacity");
        const auto len = p.read<std::uint16_t>("thread name length");
        std::string name = p.string(len, "thread name");
        p.end();
        if (index != t.threads.size()) {
          fail(body, concat({"expected thread index ", std::to_string(t.threads.size()),
                             " (threads are declared in order, once), got ", std::to_string(index)}));
        }
        TraceThread th;
        th.index = index;
        th.name = std::move(name);
        th.capacity = capacity;
        t.threads.push_back(std::move(th));
        break;
      }
      case ChunkType::kRecords: {
        const auto n = p.read<std::uint32_t>("record count");
        if (length != 4 + static_cast<std::uint64_t>(n) * kRecordBytes) {
          fail(body, concat({"records chunk of ", std::to_string(length), " bytes says ", std::to_string(n),
                             " records: expected 4 + 32 n = ",
                             std::to_string(4 + static_cast<std::uint64_t>(n) * kRecordBytes), " bytes"}));
        }
        const unsigned char* rp = p.bytes(static_cast<std::size_t>(n) * kRecordBytes, "records");
        for (std::uint32_t i = 0; i < n; ++i) {
          const Record r = getRecord(rp + static_cast<std::size_t>(i) * kRecordBytes);
          const std::size_t rec_at = body + 4 + static_cast<std::size_t>(i) * kRecordBytes;
          if (r.event >= t.event_names.size()) {
            fail(rec_at + 24, concat({"record ", std::to_string(i), " of the block: event id ",
                                      std::to_string(r.event), " out of range (the file names ",
                                      std::to_string(t.event_names.size()), " events)"}));
          }
          if (r.event >= kEventCount) {
            fail(rec_at + 24, concat({"record ", std::to_string(i), " of the block: event '",
                                      t.event_names[r.event], "' (id ", std::to_string(r.event),
                                      ") is unknown to this build (it knows ", std::to_string(kEventCount),
                                      " events)"}));
          }
          if (r.thread >= t.threads.size()) {
            fail(rec_at + 26, concat({"record ", std::to_string(i), " of the block: thread ",
                                      std::to_string(r.thread), " not declared (", std::to_string(t.threads.size()),
                                      " threads so far)"}));
          }
          ++t.threads[r.thread].records;
          t.records.push_back(r);
        }
        ++blocks;
        break;
      }
      case ChunkType::kMetadata: {
        const auto klen = p.read<std::uint16_t>("key length");
        std::string key = p.string(klen, "key");
        const auto vlen = p.read<std::uint32_t>("value length");
        std::string value = p.string(vlen, "value");
        p.end();
        bool replaced = false;
        for (auto& kv : t.metadata) {
          if (kv.first == key) {
            kv.second = value;
            replaced = true;
          }
        }
        if (!replaced) t.metadata.emplace_back(std::move(key), std::move(value));
        break;
      }
      case ChunkType::kFooter: {
        t.monotonic_stop_ns = p.read<std::int64_t>("monotonic stop");
        const auto n = p.read<std::uint16_t>("thread count");
        for (std::uint16_t i = 0; i < n; ++i) {
          const std::size_t entry_at = p.offset();
          const auto index = p.read<std::uint16_t>("thread index");
          const auto records = p.read<std::uint64_t>("records");
          const auto pushed = p.read<std::uint64_t>("pushed");
          const auto dropped = p.read<std::uint64_t>("dropped");
          if (index >= t.threads.size()) {
            fail(entry_at, concat({"footer counts for thread ", std::to_string(index), ", which was never declared"}));
          }
          TraceThread& th = t.threads[index];
          if (th.records != records) {
            fail(entry_at + 2, concat({"the footer says thread ", std::to_string(index), " ('", th.name, "') has ",
                                       std::to_string(records), " records in the file, the blocks hold ",
                                       std::to_string(th.records)}));
          }
          th.has_counts = true;
          th.pushed = pushed;
          th.dropped = dropped;
        }
        p.end();
        footer = true;
        break;
      }
    }
    at = body + length;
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
