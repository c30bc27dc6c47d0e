#include "rt_tools/trace/trace_analysis.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <unordered_map>

#include "rt_tools/text_util.hpp"

namespace agi::trace {

using rt::LatencyStats;
using rt::detail::formatUs;
using rt::detail::jsonString;

bool stageOf(Event e, Stage* stage, bool* begins) {
  const auto v = static_cast<std::uint16_t>(e);
  if (v > static_cast<std::uint16_t>(Event::kInnerEnd)) return false;
  // The stage events are the first twelve, begin/end pairs in kStageNames order.
  *stage = static_cast<Stage>(v / 2);
  *begins = (v % 2) == 0;
  return true;
}
static_assert(static_cast<int>(Event::kTickBegin) == 0 && static_cast<int>(Event::kInnerEnd) == 11 &&
                  static_cast<int>(Event::kOuterBegin) == 2 * static_cast<int>(Stage::kOuter),
              "stage events are begin/end pairs in Stage order");

LatencyStats statsOf(const std::vector<std::int64_t>& ns) {
  rt::LatencyRecorder rec(ns.size());
  for (const std::int64_t x : ns) rec.record(x);
  return rec.summarize();
}

std::vector<std::vector<const Record*>> recordsByThread(const TraceData& trace) {
  std::vector<std::vector<const Record*>> out(trace.threads.size());
  for (auto& v : out) v.reserve(trace.records.size() / std::max<std::size_t>(1, trace.threads.size()));
  for (const Record& r : trace.records) {
    if (r.thread < out.size()) out[r.thread].push_back(&r);
  }
  return out;
}

namespace {

std::string sampleKindName(const Record& r) {
  if (static_cast<Event>(r.event) == Event::kIpcIn) return "ipc";
  const auto k = static_cast<std::size_t>(sampleKind(r.id));
  return k < static_cast<std::size_t>(SampleKind::kCount) ? kSampleKindNames[k] : "unknown";
}

bool parseInt(const std::string* s, std::int64_t* out) {
  if (s == nullptr || s->empty()) return false;
  char* end = nullptr;
  const long long v = std::strtoll(s->c_str(), &end, 10);
  if (end == nullptr || *end != '\0') return false;
  *out = v;
  return true;
}

// ns as ms with 3 decimals, rounded to the microsecond.
std::string formatMs(std::int64_t ns) { return formatUs(ns >= 0 ? (ns + 500) / 1000 : (ns - 500) / 1000); }

}  // namespace

TraceAnalysis analyzeTrace(const TraceData& trace) {
  TraceAnalysis a;
  std::vector<std::vector<std::int64_t>> durations(kStageCount);
  a.unmatched.assign(kStageCount, 0);
  std::unordered_map<std::uint64_t, CommandChain> chains;
  std::unordered_map<std::uint64_t, bool> command_from_inner;
  const auto chain = [&chains](std::uint64_t id) -> CommandChain& {
    CommandChain& c = chains[id];
    c.id = id;
    return c;
  };
  std::vector<std::int64_t> periods;
  std::vector<std::int64_t> sim_periods;
  std::map<std::string, std::vector<std::int64_t>> ages;
  std::map<std::uint32_t, std::uint64_t> queue_drops;

  for (const auto& records : recordsByThread(trace)) {
    struct Open {
      Stage stage;
      std::int64_t t;
    };
    std::vector<Open> stack;
    bool tick_open = false;
    std::int64_t tick_sim = 0;
    bool have_prev = false;
    std::int64_t prev_t = 0;
    std::int64_t prev_sim = 0;
    std::vector<std::pair<std::string, std::int64_t>> waiting;  // samples delivered between ticks
    for (const Record* rp : records) {
      const Record& r = *rp;
      const auto e = static_cast<Event>(r.event);
      Stage s{};
      bool begins = false;
      if (stageOf(e, &s, &begins)) {
        if (begins) {
          stack.push_back({s, r.t_ns});
          if (s == Stage::kTick) {
            tick_open = true;
            tick_sim = r.sim_ns;
            ++a.ticks;
            CommandChain& c = chain(r.id);
            c.has_tick = true;
            c.tick_sim_ns = r.sim_ns;
            if (have_prev) {
              periods.push_back(r.t_ns - prev_t);
              sim_periods.push_back(r.sim_ns - prev_sim);
            }
            have_prev = true;
            prev_t = r.t_ns;
            prev_sim = r.sim_ns;
            for (const auto& [kind, stamp] : waiting) ages[kind].push_back(tick_sim - stamp);
            waiting.clear();
          }
          continue;
        }
        // An end closes the innermost open begin of its stage; begins above it never ended.
        std::size_t k = stack.size();
        while (k > 0 && stack[k - 1].stage != s) --k;
        if (k == 0) {
          ++a.unmatched[static_cast<std::size_t>(s)];
          continue;
        }
        for (std::size_t j = k; j < stack.size(); ++j) ++a.unmatched[static_cast<std::size_t>(stack[j].stage)];
        const Open open = stack[k - 1];
        stack.resize(k - 1);
        durations[static_cast<std::size_t>(s)].push_back(r.t_ns - open.t);
        if (s == Stage::kTick) tick_open = false;
        if (s == Stage::kEstimate) {
          CommandChain& c = chain(r.id);
          c.has_estimate = true;
          c.t_estimate_end = r.t_ns;
        } else if (s == Stage::kInner || (s == Stage::kOuter && !command_from_inner[r.id])) {
          CommandChain& c = chain(r.id);
          c.has_command = true;
          c.t_command = r.t_ns;
          c.t_command_begin = open.t;
          c.command_thread = r.thread;
          if (s == Stage::kInner) command_from_inner[r.id] = true;
        }
        continue;
      }
      switch (e) {
        case Event::kBridgeSend: {
          CommandChain& c = chain(r.id);
          if (!c.has_send) {
            c.has_send = true;
            c.t_send = r.t_ns;
            c.sim_send = r.sim_ns;
          }
          break;
        }
        case Event::kFrameQueued: {
          CommandChain& c = chain(r.id);
          if (!c.has_queued) {
            c.has_queued = true;
            c.t_queued = r.t_ns;
          }
          break;
        }
        case Event::kFrameWritten: {
          // Another thread's record: it may be read before or after the queueing one (rings are drained in
          // turn), so both are kept by id and paired after the walk.
          CommandChain& c = chain(r.id);
          if (!c.has_written) {
            c.has_written = true;
            c.t_written = r.t_ns;
          }
          break;
        }
        case Event::kLlcReceive: {
          CommandChain& c = chain(r.id);
          if (!c.has_llc) {
            c.has_llc = true;
            c.sim_llc = r.sim_ns;
          }
          break;
        }
        case Event::kMotorCommand: {
          CommandChain& c = chain(r.id);
          if (!c.has_motor) {
            c.has_motor = true;
            c.sim_motor = r.sim_ns;
          }
          break;
        }
        case Event::kThrustReached: {
          CommandChain& c = chain(r.id);
          if (!c.has_thrust) {
            c.has_thrust = true;
            c.sim_thrust = r.sim_ns;
            c.thrust_fraction_permille = r.arg;
          }
          break;
        }
        case Event::kSensorIn:
        case Event::kIpcIn:
          if (tick_open) {
            ages[sampleKindName(r)].push_back(tick_sim - r.sim_ns);
          } else {
            waiting.emplace_back(sampleKindName(r), r.sim_ns);
          }
          break;
        case Event::kOverrun:
          ++a.overrun_events;
          a.overrun_periods += r.arg;
          break;
        case Event::kQueueDrop:
          ++queue_drops[r.arg];
          ++a.queue_drops_total;
          break;
        case Event::kGuardTrip:
          ++a.guard_trips;
          break;
        default:
          break;
      }
    }
    for (const Open& o : stack) ++a.unmatched[static_cast<std::size_t>(o.stage)];
  }

  for (std::size_t i = 0; i < kStageCount; ++i) a.stages.push_back({kStageNames[i], "wall", statsOf(durations[i])});
  a.stage_samples = std::move(durations);

  // Tick period and jitter.
  a.tick_period = statsOf(periods);
  std::int64_t nominal = 0;
  if (parseInt(trace.meta("period_ns"), &nominal) && nominal > 0) {
    a.nominal_period_source = "metadata period_ns";
  } else if (!sim_periods.empty()) {
    std::vector<std::int64_t> sorted = sim_periods;
    std::sort(sorted.begin(), sorted.end());
    nominal = rt::nearestRankPercentile(sorted, 50.0);
    a.nominal_period_source = "median simulated period";
  } else {
    nominal = 0;
    a.nominal_period_source = "none";
  }
  a.nominal_period_ns = nominal;
  if (nominal > 0) {
    std::vector<std::int64_t> jitter;
    jitter.reserve(periods.size());
    for (const std::int64_t p : periods) jitter.push_back(std::llabs(p - nominal));
    a.tick_jitter = statsOf(jitter);
  }
  if (const std::string* rt = trace.meta("realtime")) {
    a.realtime_known = true;
    a.realtime = *rt == "true" || *rt == "1";
  }
  std::int64_t overruns = 0;
  if (parseInt(trace.meta("overruns"), &overruns) && overruns >= 0) {
    a.overruns_meta_known = true;
    a.overruns_meta = static_cast<std::uint64_t>(overruns);
  }

  // The command chain.
  a.chains.reserve(chains.size());
  for (auto& [id, c] : chains) {
    if (!c.has_send && c.has_tick) c.sim_send = c.tick_sim_ns;
    if (c.has_send && c.sim_send == 0 && c.has_tick) c.sim_send = c.tick_sim_ns;
    a.chains.push_back(c);
  }
  std::sort(a.chains.begin(), a.chains.end(),
            [](const CommandChain& x, const CommandChain& y) { return x.id < y.id; });
  std::vector<std::int64_t> est_cmd, cmd_send, serial_tx, send_llc, llc_motor, cmd_thrust;
  for (const CommandChain& c : a.chains) {
    if (c.has_command) ++a.commands;
    if (c.has_send) ++a.commands_sent;
    if (c.has_thrust) ++a.commands_with_thrust;
    const bool has_command_time = c.has_send || c.has_tick;
    if (c.has_estimate && c.has_command) est_cmd.push_back(c.t_command - c.t_estimate_end);
    if (c.has_command && c.has_send) cmd_send.push_back(c.t_send - c.t_command);
    if (c.has_queued && c.has_written) serial_tx.push_back(c.t_written - c.t_queued);
    if (has_command_time && c.has_llc) send_llc.push_back(c.sim_llc - c.sim_send);
    if (c.has_llc && c.has_motor) llc_motor.push_back(c.sim_motor - c.sim_llc);
    if (has_command_time && c.has_thrust) cmd_thrust.push_back(c.sim_thrust - c.sim_send);
  }
  a.chain.push_back({"estimate_to_command", "wall", statsOf(est_cmd)});
  a.chain.push_back({"command_to_bridge_send", "wall", statsOf(cmd_send)});
  a.chain.push_back({"serial_tx", "wall", statsOf(serial_tx)});
  a.chain.push_back({"send_to_llc", "sim", statsOf(send_llc)});
  a.chain.push_back({"llc_to_motor", "sim", statsOf(llc_motor)});
  a.chain.push_back({"command_to_thrust", "sim", statsOf(cmd_thrust)});

  // Sample ages: kinds in SampleKind order, then ipc, then all.
  std::vector<std::int64_t> all;
  const auto addAge = [&](const std::string& name) {
    const auto it = ages.find(name);
    if (it == ages.end()) return;
    all.insert(all.end(), it->second.begin(), it->second.end());
    a.sample_age.push_back({name, "sim", statsOf(it->second)});
    ages.erase(it);
  };
  for (const char* name : kSampleKindNames) addAge(name);
  addAge("ipc");
  while (!ages.empty()) addAge(ages.begin()->first);
  if (!a.sample_age.empty()) a.sample_age.push_back({"all", "sim", statsOf(all)});

  for (const auto& [queue, n] : queue_drops) a.queue_drops.emplace_back(queue, n);
  a.ring_drops = trace.droppedTotal();
  a.ring_drops_known = trace.complete;
  return a;
}

const NamedStats* TraceAnalysis::find(const std::string& name) const {
  for (const auto* list : {&stages, &chain, &sample_age}) {
    for (const NamedStats& s : *list) {
      if (s.name == name) return &s;
    }
  }
  return nullptr;
}

namespace {

std::string statsRow(const char* fmt_label, const std::string& label, const std::string& clock,
                     const LatencyStats& s, bool ms, const std::string& extra) {
  const auto f = [ms](std::int64_t ns) { return ms ? formatMs(ns) : formatUs(ns); };
  char buf[256];
  if (s.count == 0) {
    std::snprintf(buf, sizeof buf, fmt_label, label.c_str());
    std::string out = buf;
    std::snprintf(buf, sizeof buf, " %-5s %8s %10s %10s %10s %10s %s\n", clock.c_str(), "0", "-", "-", "-", "-",
                  extra.c_str());
    return out + buf;
  }
  std::snprintf(buf, sizeof buf, fmt_label, label.c_str());
  std::string out = buf;
  std::snprintf(buf, sizeof buf, " %-5s %8llu %10s %10s %10s %10s %s\n", clock.c_str(),
                static_cast<unsigned long long>(s.count), f(s.p50_ns).c_str(), f(s.p99_ns).c_str(),
                f(s.p999_ns).c_str(), f(s.max_ns).c_str(), extra.c_str());
  return out + buf;
}

std::string humanChainName(const std::string& n) {
  if (n == "estimate_to_command") return "estimate to command";
  if (n == "command_to_bridge_send") return "command to bridge send";
  if (n == "serial_tx") return "serial tx (queued->wire)";
  if (n == "send_to_llc") return "send to low-level ctrl";
  if (n == "llc_to_motor") return "low-level to motors";
  if (n == "command_to_thrust") return "command to thrust";
  return n;
}

std::string countsJson(const TraceAnalysis& a) {
  std::string out;
  const auto field = [&out](const char* k, const std::string& v) {
    out += ",\"";
    out += k;
    out += "\":";
    out += v;
  };
  field("ticks", std::to_string(a.ticks));
  field("commands", std::to_string(a.commands));
  field("commands_sent", std::to_string(a.commands_sent));
  field("commands_with_thrust", std::to_string(a.commands_with_thrust));
  field("overruns", std::to_string(a.overrun_events));
  field("overrun_periods", std::to_string(a.overrun_periods));
  field("overruns_loop", a.overruns_meta_known ? std::to_string(a.overruns_meta) : "null");
  field("queue_drops", std::to_string(a.queue_drops_total));
  field("ring_drops", a.ring_drops_known ? std::to_string(a.ring_drops) : "null");
  field("guard_trips", std::to_string(a.guard_trips));
  return out;
}

}  // namespace

std::string TraceAnalysis::toText(const TraceData& trace) const {
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "trace %s: %s, %zu threads, %zu records\n", trace.path.c_str(),
                trace.complete ? "complete" : "UNFINISHED (no footer)", trace.threads.size(), trace.records.size());
  out += buf;
  for (const std::string& w : trace.warnings) {
    out += "  warning: ";
    out += w;
    out += '\n';
  }
  if (!trace.metadata.empty()) {
    out += "  metadata:";
    for (const auto& [k, v] : trace.metadata) {
      out += ' ';
      out += k;
      out += '=';
      out += v;
    }
    out += '\n';
  }
  for (const TraceThread& t : trace.threads) {
    if (t.has_counts) {
      std::snprintf(buf, sizeof buf, "  thread %u '%s': %llu records, %llu pushed, %llu dropped (ring of %u)\n",
                    t.index, t.name.c_str(), static_cast<unsigned long long>(t.records),
                    static_cast<unsigned long long>(t.pushed), static_cast<unsigned long long>(t.dropped),
                    t.capacity);
    } else {
      std::snprintf(buf, sizeof buf, "  thread %u '%s': %llu records (ring of %u)\n", t.index, t.name.c_str(),
                    static_cast<unsigned long long>(t.records), t.capacity);
    }
    out += buf;
  }

  std::snprintf(buf, sizeof buf, "\nstage durations [us]\n  %-24s %-5s %8s %10s %10s %10s %10s %s\n", "stage",
                "clock", "count", "p50", "p99", "p99.9", "max", "unmatched");
  out += buf;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    out += statsRow("  %-24s", stages[i].name, stages[i].clock, stages[i].stats, false,
                    std::to_string(unmatched[i]));
  }
  out += statsRow("  %-24s", "tick period", "wall", tick_period, false, "");
  if (nominal_period_ns > 0) {
    std::string note = "T = ";
    note += formatUs(nominal_period_ns);
    note += " us (";
    note += nominal_period_source;
    note += ')';
    if (!realtime_known) {
      note += "; no metadata 'realtime': in lockstep, wall periods are the simulation's compute speed";
    } else if (!realtime) {
      note += "; lockstep: wall periods are the simulation's compute speed";
    }
    out += statsRow("  %-24s", "tick jitter |period-T|", "wall", tick_jitter, false, note);
  }

  std::snprintf(buf, sizeof buf, "\ncommand chain [ms]\n  %-24s %-5s %8s %10s %10s %10s %10s\n", "stage", "clock",
                "count", "p50", "p99", "p99.9", "max");
  out += buf;
  for (const NamedStats& s : chain) out += statsRow("  %-24s", humanChainName(s.name), s.clock, s.stats, true, "");
  if (!sample_age.empty()) {
    std::snprintf(buf, sizeof buf, "\nsample age at use [ms]\n  %-24s %-5s %8s %10s %10s %10s %10s\n", "sample",
                  "clock", "count", "p50", "p99", "p99.9", "max");
    out += buf;
    for (const NamedStats& s : sample_age) out += statsRow("  %-24s", s.name, s.clock, s.stats, true, "");
  }

  std::string loop_note;
  if (overruns_meta_known) {
    loop_note = ", the loop counted ";
    loop_note += std::to_string(overruns_meta);
  }
  const std::string ring_note = ring_drops_known ? std::to_string(ring_drops) : std::string("unknown (no footer)");
  std::snprintf(buf, sizeof buf,
                "\nticks %llu, commands %llu, sent %llu, reached thrust %llu\n"
                "overruns %llu (%llu periods skipped)%s, queue drops %llu, ring drops %s, guard trips %llu\n",
                static_cast<unsigned long long>(ticks), static_cast<unsigned long long>(commands),
                static_cast<unsigned long long>(commands_sent), static_cast<unsigned long long>(commands_with_thrust),
                static_cast<unsigned long long>(overrun_events), static_cast<unsigned long long>(overrun_periods),
                loop_note.c_str(),
                static_cast<unsigned long long>(queue_drops_total),
                ring_note.c_str(),
                static_cast<unsigned long long>(guard_trips));
  out += buf;
  for (const auto& [queue, n] : queue_drops) {
    std::snprintf(buf, sizeof buf, "  queue %u: %llu dropped\n", queue, static_cast<unsigned long long>(n));
    out += buf;
  }
  if (const NamedStats* c = find("command_to_thrust"); c != nullptr && c->stats.count > 0) {
    std::snprintf(buf, sizeof buf, "command to thrust: p50 %s ms, p99 %s ms, max %s ms (%llu commands)\n",
                  formatMs(c->stats.p50_ns).c_str(), formatMs(c->stats.p99_ns).c_str(),
                  formatMs(c->stats.max_ns).c_str(), static_cast<unsigned long long>(c->stats.count));
    out += buf;
  } else {
    out += "command to thrust: no command reached its thrust in this trace\n";
  }
  return out;
}

std::string TraceAnalysis::toJson(const TraceData& trace) const {
  std::string out = "{\"file\":";
  out += jsonString(trace.path);
  out += ",\"complete\":";
  out += trace.complete ? "true" : "false";
  out += ",\"records\":";
  out += std::to_string(trace.records.size());
  out += ",\"warnings\":[";
  for (std::size_t i = 0; i < trace.warnings.size(); ++i) {
    if (i > 0) out += ',';
    out += jsonString(trace.warnings[i]);
  }
  out += "],\"threads\":[";
  for (std::size_t i = 0; i < trace.threads.size(); ++i) {
    const TraceThread& t = trace.threads[i];
    if (i > 0) out += ',';
    out += "{\"name\":";
    out += jsonString(t.name);
    out += ",\"records\":";
    out += std::to_string(t.records);
    out += ",\"pushed\":";
    out += t.has_counts ? std::to_string(t.pushed) : "null";
    out += ",\"dropped\":";
    out += t.has_counts ? std::to_string(t.dropped) : "null";
    out += '}';
  }
  out += "],\"metadata\":{";
  for (std::size_t i = 0; i < trace.metadata.size(); ++i) {
    if (i > 0) out += ',';
    out += jsonString(trace.metadata[i].first);
    out += ':';
    out += jsonString(trace.metadata[i].second);
  }
  out += '}';
  const auto group = [&out](const char* name, const std::vector<NamedStats>& list,
                            const std::vector<std::uint64_t>* extra) {
    out += ",\"";
    out += name;
    out += "\":{";
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (i > 0) out += ',';
      out += jsonString(list[i].name);
      out += ':';
      std::string s = list[i].stats.toJson();
      s.pop_back();  // '}'
      out += s;
      out += ",\"clock\":\"";
      out += list[i].clock;
      out += '"';
      if (extra != nullptr) {
        out += ",\"unmatched\":";
        out += std::to_string((*extra)[i]);
      }
      out += '}';
    }
    out += '}';
  };
  group("stages", stages, &unmatched);
  out += ",\"tick_period\":";
  out += tick_period.toJson();
  out += ",\"tick_jitter\":";
  out += tick_jitter.toJson();
  out += ",\"nominal_period_ns\":";
  out += std::to_string(nominal_period_ns);
  group("chain", chain, nullptr);
  group("sample_age", sample_age, nullptr);
  out += countsJson(*this);
  const NamedStats* c = find("command_to_thrust");
  const bool have = c != nullptr && c->stats.count > 0;
  out += ",\"command_to_thrust_p50_ms\":";
  out += have ? formatMs(c->stats.p50_ns) : "null";
  out += ",\"command_to_thrust_p99_ms\":";
  out += have ? formatMs(c->stats.p99_ns) : "null";
  out += ",\"command_to_thrust_max_ms\":";
  out += have ? formatMs(c->stats.max_ns) : "null";
  out += '}';
  return out;
}

}  // namespace agi::trace
