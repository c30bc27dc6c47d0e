#include "rt_tools/trace/chrome_export.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <queue>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "rt_tools/text_util.hpp"

namespace agi::trace {

using rt::detail::concat;

namespace {

constexpr int kWallPid = 1;
constexpr int kSimPid = 2;
constexpr std::int64_t kSimMarkNs = 100'000;  // drawn length of a simulated event (shorter when the next is closer)
constexpr std::uint64_t kSampleFlowBase = std::uint64_t{1} << 40;  // sample flow ids, apart from command ids
constexpr std::uint64_t kJsonExactInt = std::uint64_t{1} << 53;    // larger ids go out as strings

// -------------------------------------------------------------------------------------------- text of one event

void appendInt(std::string& s, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

void appendU64(std::string& s, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  if (v >= kJsonExactInt) s += '"';
  s.append(buf, r.ptr);
  if (v >= kJsonExactInt) s += '"';
}

// ns as microseconds with three decimals (exact: ns resolution).
void appendUs(std::string& s, std::int64_t ns) {
  const bool negative = ns < 0;
  const std::uint64_t a = negative ? 0ULL - static_cast<std::uint64_t>(ns) : static_cast<std::uint64_t>(ns);
  if (negative) s += '-';
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, a / 1000);
  s.append(buf, r.ptr);
  const unsigned frac = static_cast<unsigned>(a % 1000);
  s += '.';
  s += static_cast<char>('0' + frac / 100);
  s += static_cast<char>('0' + (frac / 10) % 10);
  s += static_cast<char>('0' + frac % 10);
}

void appendMs(std::string& s, std::int64_t ns) { appendUs(s, ns / 1000); }  // ms with us resolution

void appendStr(std::string& s, std::string_view v) {
  s += '"';
  for (const char c : v) {
    switch (c) {
      case '"': s += "\\\""; break;
      case '\\': s += "\\\\"; break;
      case '\n': s += "\\n"; break;
      case '\r': s += "\\r"; break;
      case '\t': s += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          s += buf;
        } else {
          s += c;
        }
    }
  }
  s += '"';
}

// Common head: {"name":..,"cat":..,"ph":..,"ts":..,"pid":..,"tid":..
void head(std::string& s, std::string_view name, std::string_view cat, char ph, std::int64_t ts, int pid, int tid) {
  s += "{\"name\":";
  appendStr(s, name);
  s += ",\"cat\":";
  appendStr(s, cat);
  s += ",\"ph\":\"";
  s += ph;
  s += "\",\"ts\":";
  appendUs(s, ts);
  s += ",\"pid\":";
  appendInt(s, pid);
  s += ",\"tid\":";
  appendInt(s, tid);
}

std::string flowEvent(char ph, std::string_view name, std::string_view cat, std::uint64_t id, std::int64_t ts,
                      int pid, int tid) {
  std::string s;
  head(s, name, cat, ph, ts, pid, tid);
  s += ",\"id\":";
  appendU64(s, id);
  if (ph != 's') s += ",\"bp\":\"e\"";  // bind to the enclosing slice
  s += '}';
  return s;
}

// ------------------------------------------------------------------------------------------------- the output

class JsonOut {
 public:
  explicit JsonOut(const std::string& path) : path_(path) {
    file_ = std::fopen(path.c_str(), "wb");
    if (file_ == nullptr) {
      throw std::runtime_error(concat({path, ": cannot create the export: ", std::strerror(errno)}));
    }
    buf_.reserve(kBufferBytes + 4096);
  }
  ~JsonOut() {
    if (file_ != nullptr) std::fclose(file_);
  }
  JsonOut(const JsonOut&) = delete;
  JsonOut& operator=(const JsonOut&) = delete;

  void raw(std::string_view s) {
    buf_ += s;
    if (buf_.size() >= kBufferBytes) spill();
  }
  void event(std::string_view e) {
    if (!first_) raw(",\n");
    first_ = false;
    raw(e);
    ++events_;
  }
  void close() {
    spill();
    if (std::fclose(file_) != 0) {
      file_ = nullptr;
      throw std::runtime_error(concat({path_, ": closing the export failed: ", std::strerror(errno)}));
    }
    file_ = nullptr;
  }
  std::uint64_t events() const { return events_; }
  std::uint64_t bytes() const { return bytes_ + buf_.size(); }

 private:
  static constexpr std::size_t kBufferBytes = 1 << 20;
  void spill() {
    if (buf_.empty()) return;
    if (std::fwrite(buf_.data(), 1, buf_.size(), file_) != buf_.size()) {
      throw std::runtime_error(concat({path_, ": writing the export failed: ", std::strerror(errno)}));
    }
    bytes_ += buf_.size();
    buf_.clear();
  }
  std::string path_;
  std::FILE* file_{nullptr};
  std::string buf_;
  bool first_{true};
  std::uint64_t events_{0};
  std::uint64_t bytes_{0};
};

// Events of one track waiting for the ones that may still come before them (sorted by ts, longer slices first,
// then in creation order).
struct Pending {
  std::int64_t ts;
  std::int64_t dur;  // -1 for flow events
  std::uint64_t seq;
  std::string json;
};
struct PendingLater {
  bool operator()(const Pending& a, const Pending& b) const {
    if (a.ts != b.ts) return a.ts > b.ts;
    if (a.dur != b.dur) return a.dur < b.dur;
    return a.seq > b.seq;
  }
};

class Exporter {
 public:
  Exporter(const TraceData& trace, const TraceAnalysis& analysis, const ChromeExportOptions& options,
           JsonOut& out)
      : trace_(trace), analysis_(analysis), options_(options), out_(out) {
    for (const CommandChain& c : analysis.chains) chains_[c.id] = &c;
    origin_ = trace.records.empty() ? trace.monotonic_start_ns : trace.records.front().t_ns;
    for (const Record& r : trace.records) origin_ = std::min(origin_, r.t_ns);
    // Simulated time onto the wall axis: the first tick's sim_ns at its wall stamp.
    sim_offset_ = 0;
    for (const Record& r : trace.records) {
      if (static_cast<Event>(r.event) == Event::kTickBegin) {
        sim_offset_ = r.t_ns - r.sim_ns;
        break;
      }
    }
  }

  void run() {
    metadata();
    const auto by_thread = recordsByThread(trace_);
    for (std::size_t i = 0; i < by_thread.size(); ++i) thread(static_cast<std::uint16_t>(i), by_thread[i]);
    simulated();
  }
  std::uint64_t flows() const { return flows_; }

 private:
  std::int64_t wall(std::int64_t t_ns) const { return t_ns - origin_; }
  std::int64_t simTs(std::int64_t sim_ns) const { return sim_ns + sim_offset_ - origin_; }
  static int tidOf(std::uint16_t thread) { return static_cast<int>(thread) + 1; }

  void meta(const char* name, int pid, int tid, const char* key, const std::string& value, bool number) {
    std::string s = "{\"name\":\"";
    s += name;
    s += "\",\"ph\":\"M\",\"pid\":";
    appendInt(s, pid);
    s += ",\"tid\":";
    appendInt(s, tid);
    s += ",\"args\":{\"";
    s += key;
    s += "\":";
    if (number) {
      s += value;
    } else {
      appendStr(s, value);
    }
    s += "}}";
    out_.event(s);
  }

  void metadata() {
    meta("process_name", kWallPid, 0, "name", "agi (wall clock)", false);
    meta("process_sort_index", kWallPid, 0, "sort_index", "1", true);
    for (const TraceThread& t : trace_.threads) {
      meta("thread_name", kWallPid, tidOf(t.index), "name", t.name.empty() ? "thread" : t.name, false);
      meta("thread_sort_index", kWallPid, tidOf(t.index), "sort_index", std::to_string(t.index), true);
    }
    meta("process_name", kSimPid, 0, "name", "simulated time", false);
    meta("process_sort_index", kSimPid, 0, "sort_index", "2", true);
    const char* tracks[] = {"ticks (simulated)", "low-level controller receive", "motor command", "thrust reached"};
    for (int i = 0; i < 4; ++i) {
      meta("thread_name", kSimPid, i + 1, "name", tracks[i], false);
      meta("thread_sort_index", kSimPid, i + 1, "sort_index", std::to_string(i), true);
    }
  }

  void push(std::int64_t ts, std::int64_t dur, std::string json) {
    pending_.push(Pending{ts, dur, seq_++, std::move(json)});
  }
  void flushBelow(std::int64_t watermark) {
    while (!pending_.empty() && pending_.top().ts < watermark) {
      out_.event(pending_.top().json);
      pending_.pop();
    }
  }
  void flushAll() {
    while (!pending_.empty()) {
      out_.event(pending_.top().json);
      pending_.pop();
    }
  }

  const CommandChain* chainOf(std::uint64_t id) const {
    const auto it = chains_.find(id);
    return it == chains_.end() ? nullptr : it->second;
  }
  // The flow of a command goes on only when something follows the command stage.
  static bool commandFlowHasFollower(const CommandChain& c) {
    return c.has_send || c.has_llc || c.has_motor || c.has_thrust;
  }
  static std::int64_t commandMid(const CommandChain& c) { return c.t_command_begin + (c.t_command - c.t_command_begin) / 2; }

  void thread(std::uint16_t index, const std::vector<const Record*>& records) {
    const int tid = tidOf(index);
    struct Open {
      Stage stage;
      std::int64_t t;
      std::int64_t sim;
      std::uint64_t id;
    };
    std::vector<Open> stack;
    bool tick_open = false;
    std::uint64_t tick_id = 0;
    for (std::size_t i = 0; i < records.size(); ++i) {
      const Record& r = *records[i];
      const auto e = static_cast<Event>(r.event);
      Stage s{};
      bool begins = false;
      if (stageOf(e, &s, &begins)) {
        if (begins) {
          stack.push_back({s, r.t_ns, r.sim_ns, r.id});
          if (s == Stage::kTick) {
            tick_open = true;
            tick_id = r.id;
          }
        } else {
          std::size_t k = stack.size();
          while (k > 0 && stack[k - 1].stage != s) --k;
          if (k == 0) {
            instant(r, tid, "(no begin)");
          } else {
            for (std::size_t j = k; j < stack.size(); ++j) unmatchedBegin(stack[j], tid);
            const Open open = stack[k - 1];
            stack.resize(k - 1);
            slice(s, open.t, r.t_ns - open.t, open.id, open.sim, tid);
            if (s == Stage::kTick) tick_open = false;
            const CommandChain* c = chainOf(open.id);
            if (options_.command_flows && c != nullptr && c->has_command && c->command_thread == index &&
                c->t_command == r.t_ns && c->t_command_begin == open.t && commandFlowHasFollower(*c)) {
              push(wall(commandMid(*c)), -1, flowEvent('s', "command", "command", c->id, wall(commandMid(*c)),
                                                        kWallPid, tid));
              ++flows_;
            }
          }
        }
      } else {
        switch (e) {
          case Event::kLlcReceive:
          case Event::kMotorCommand:
          case Event::kThrustReached:
            break;  // drawn on simulated time
          case Event::kBridgeSend: {
            instant(r, tid, "");
            const CommandChain* c = chainOf(r.id);
            if (options_.command_flows && c != nullptr && c->has_command && c->has_send && c->t_send == r.t_ns &&
                commandFlowHasFollower(*c)) {
              const bool last = !(c->has_llc || c->has_motor || c->has_thrust);
              push(wall(r.t_ns), -1, flowEvent(last ? 'f' : 't', "command", "command", c->id, wall(r.t_ns),
                                                kWallPid, tid));
            }
            break;
          }
          case Event::kSensorIn:
          case Event::kIpcIn: {
            instant(r, tid, "");
            if (!options_.sample_flows) break;
            std::uint64_t target = 0;
            bool found = tick_open;
            if (tick_open) {
              target = tick_id;
            } else {
              for (std::size_t j = i + 1; j < records.size(); ++j) {
                if (static_cast<Event>(records[j]->event) == Event::kTickBegin) {
                  target = records[j]->id;
                  found = true;
                  break;
                }
              }
            }
            const CommandChain* c = found ? chainOf(target) : nullptr;
            if (c == nullptr || !c->has_command) break;
            const std::uint64_t flow = kSampleFlowBase + sample_flows_++;
            push(wall(r.t_ns), -1, flowEvent('s', "sample", "sample", flow, wall(r.t_ns), kWallPid, tid));
            std::string finish = flowEvent('f', "sample", "sample", flow, wall(commandMid(*c)), kWallPid,
                                           tidOf(c->command_thread));
            if (c->command_thread == index) {
              push(wall(commandMid(*c)), -1, std::move(finish));
            } else {
              out_.event(finish);  // another thread's track: flows need no order in the file
            }
            ++flows_;
            break;
          }
          default:
            instant(r, tid, "");
        }
      }
      flushBelow(stack.empty() ? wall(r.t_ns) : std::min(wall(stack.front().t), wall(r.t_ns)));
    }
    for (const Open& o : stack) unmatchedBegin(o, tid);
    flushAll();
  }

  void slice(Stage s, std::int64_t t, std::int64_t dur, std::uint64_t id, std::int64_t sim, int tid) {
    std::string j;
    head(j, kStageNames[static_cast<std::size_t>(s)], "stage", 'X', wall(t), kWallPid, tid);
    j += ",\"dur\":";
    appendUs(j, std::max<std::int64_t>(dur, 0));
    j += ",\"args\":{\"command\":";
    appendU64(j, id);
    if (s == Stage::kTick) {
      j += ",\"sim_ms\":";
      appendMs(j, sim);
    }
    j += "}}";
    push(wall(t), std::max<std::int64_t>(dur, 0), std::move(j));
  }

  void unmatchedBegin(const auto& open, int tid) {
    std::string name = kStageNames[static_cast<std::size_t>(open.stage)];
    name += " (no end)";
    std::string j;
    head(j, name, "stage", 'i', wall(open.t), kWallPid, tid);
    j += ",\"s\":\"t\",\"args\":{\"command\":";
    appendU64(j, open.id);
    j += "}}";
    push(wall(open.t), 0, std::move(j));
  }

  void instant(const Record& r, int tid, const char* suffix) {
    const auto e = static_cast<Event>(r.event);
    std::string name = toString(e);
    if (suffix[0] != '\0') {
      name += ' ';
      name += suffix;
    }
    std::string j;
    head(j, name, "event", 'i', wall(r.t_ns), kWallPid, tid);
    j += ",\"s\":\"t\",\"args\":{";
    switch (e) {
      case Event::kSensorIn: {
        const auto k = static_cast<std::size_t>(sampleKind(r.id));
        j += "\"kind\":";
        appendStr(j, k < static_cast<std::size_t>(SampleKind::kCount) ? kSampleKindNames[k] : "unknown");
        j += ",\"seq\":";
        appendU64(j, r.id & ((std::uint64_t{1} << 56) - 1));
        j += ",\"stamp_sim_ms\":";
        appendMs(j, r.sim_ns);
        break;
      }
      case Event::kBridgeSend:
        j += "\"command\":";
        appendU64(j, r.id);
        j += ",\"mode\":";
        appendInt(j, r.arg);
        j += ",\"sim_ms\":";
        appendMs(j, r.sim_ns);
        break;
      default:
        j += "\"id\":";
        appendU64(j, r.id);
        j += ",\"arg\":";
        appendInt(j, r.arg);
        j += ",\"sim_ms\":";
        appendMs(j, r.sim_ns);
    }
    j += "}}";
    push(wall(r.t_ns), 0, std::move(j));
  }

  // The simulated tracks, each sorted by simulated time.
  void simulated() {
    struct Mark {
      std::int64_t sim;
      const CommandChain* c;
    };
    std::vector<Mark> ticks, llc, motor, thrust;
    for (const CommandChain& c : analysis_.chains) {
      if (c.has_tick) ticks.push_back({c.tick_sim_ns, &c});
      if (c.has_llc) llc.push_back({c.sim_llc, &c});
      if (c.has_motor) motor.push_back({c.sim_motor, &c});
      if (c.has_thrust) thrust.push_back({c.sim_thrust, &c});
    }
    const auto bySim = [](const Mark& a, const Mark& b) { return a.sim != b.sim ? a.sim < b.sim : a.c->id < b.c->id; };
    for (auto* v : {&ticks, &llc, &motor, &thrust}) std::stable_sort(v->begin(), v->end(), bySim);

    // Ticks: each lasts until the next one (the last: the nominal period).
    for (std::size_t i = 0; i < ticks.size(); ++i) {
      const std::int64_t dur = i + 1 < ticks.size() ? ticks[i + 1].sim - ticks[i].sim
                                                     : std::max<std::int64_t>(analysis_.nominal_period_ns, 0);
      std::string j;
      head(j, "tick", "simulated", 'X', simTs(ticks[i].sim), kSimPid, 1);
      j += ",\"dur\":";
      appendUs(j, std::max<std::int64_t>(dur, 0));
      j += ",\"args\":{\"command\":";
      appendU64(j, ticks[i].c->id);
      j += ",\"sim_ms\":";
      appendMs(j, ticks[i].sim);
      j += "}}";
      out_.event(j);
    }
    const auto track = [this](std::vector<Mark>& marks, int tid, const char* name, int which) {
      for (std::size_t i = 0; i < marks.size(); ++i) {
        const CommandChain& c = *marks[i].c;
        std::int64_t dur = kSimMarkNs;
        if (i + 1 < marks.size()) dur = std::min(dur, marks[i + 1].sim - marks[i].sim);
        dur = std::max<std::int64_t>(dur, 0);
        const std::int64_t ts = simTs(marks[i].sim);
        std::string j;
        head(j, name, "simulated", 'X', ts, kSimPid, tid);
        j += ",\"dur\":";
        appendUs(j, dur);
        j += ",\"args\":{\"command\":";
        appendU64(j, c.id);
        j += ",\"sim_ms\":";
        appendMs(j, marks[i].sim);
        if (which == 1) {
          j += ",\"send_to_llc_ms\":";
          appendMs(j, c.sim_llc - c.sim_send);
        } else if (which == 3) {
          j += ",\"command_to_thrust_ms\":";
          appendMs(j, c.sim_thrust - c.sim_send);
          j += ",\"fraction_permille\":";
          appendInt(j, c.thrust_fraction_permille);
        }
        j += "}}";
        out_.event(j);
        if (options_.command_flows && c.has_command && commandFlowHasFollower(c)) {
          const bool last = (which == 3) || (which == 2 && !c.has_thrust) ||
                            (which == 1 && !c.has_motor && !c.has_thrust);
          out_.event(flowEvent(last ? 'f' : 't', "command", "command", c.id, ts + dur / 2, kSimPid, tid));
        }
      }
    };
    track(llc, 2, "llc_receive", 1);
    track(motor, 3, "motor_command", 2);
    track(thrust, 4, "thrust_reached", 3);
  }

  const TraceData& trace_;
  const TraceAnalysis& analysis_;
  const ChromeExportOptions& options_;
  JsonOut& out_;
  std::unordered_map<std::uint64_t, const CommandChain*> chains_;
  std::int64_t origin_{0};
  std::int64_t sim_offset_{0};
  std::priority_queue<Pending, std::vector<Pending>, PendingLater> pending_;
  std::uint64_t seq_{0};
  std::uint64_t flows_{0};
  std::uint64_t sample_flows_{0};
};

}  // namespace

ChromeExportResult exportChromeTrace(const TraceData& trace, const TraceAnalysis& analysis,
                                     const std::string& out_path, const ChromeExportOptions& options) {
  JsonOut out(out_path);
  std::string headText = "{\"displayTimeUnit\":\"ns\",\"otherData\":{\"source\":";
  appendStr(headText, trace.path);
  headText += ",\"complete\":";
  headText += trace.complete ? "true" : "false";
  headText += ",\"metadata\":{";
  for (std::size_t i = 0; i < trace.metadata.size(); ++i) {
    if (i > 0) headText += ',';
    appendStr(headText, trace.metadata[i].first);
    headText += ':';
    appendStr(headText, trace.metadata[i].second);
  }
  headText += "}},\"traceEvents\":[\n";
  out.raw(headText);
  Exporter exporter(trace, analysis, options, out);
  exporter.run();
  out.raw("\n]}\n");
  ChromeExportResult result;
  result.events = out.events();
  result.bytes = out.bytes();
  result.flows = exporter.flows();
  out.close();
  return result;
}

}  // namespace agi::trace
