#include "executive/replay/replay.hpp"

#include <bit>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "executive/flight/flight.hpp"
#include "modules/core/bounded_file.hpp"
#include "modules/core/params.hpp"
#include "rt_tools/command_line.hpp"
#include "rt_tools/json_text.hpp"

namespace agi {
namespace {

namespace fs = std::filesystem;

bool isYaml(const std::string& p) {
  const fs::path path(p);
  return path.extension() == ".yaml" || path.extension() == ".yml";
}

bool pathChar(char c) { return c != '\0' && c != ' ' && c != '\t' && c != '\n' && c != '\r' && c != '"' &&
                               c != '\'' && c != ',' && c != '[' && c != ']' && c != '{' && c != '}' && c != '#'; }

// Every occurrence of `from` in `text` that stands alone as a path (no path character on either side) -> `to`.
std::string replacePath(const std::string& text, const std::string& from, const std::string& to) {
  std::string out;
  std::size_t at = 0;
  for (std::size_t hit = text.find(from); hit != std::string::npos; hit = text.find(from, hit + 1)) {
    const std::size_t end = hit + from.size();
    const bool left = hit == 0 || !pathChar(text[hit - 1]) || text[hit - 1] == ':';
    const bool right = end == text.size() || !pathChar(text[end]);
    if (!left || !right) continue;
    out.append(text, at, hit - at);
    out += to;
    at = end;
  }
  out.append(text, at, std::string::npos);
  return out;
}

// A private copy of the recorded configuration files, each at <root><its absolute path>, so that relative paths
// between them resolve inside the copy; absolute paths written in YAML files are redirected into it.
class ConfigCopy {
 public:
  explicit ConfigCopy(const RecordedConfig& config) : config_(config) {
    std::string templ = (fs::temp_directory_path() / "agi-replay-XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("replay: cannot create a temporary folder");
    root_ = templ;
    try {
      for (const RecordedFile& f : config_.files) {  // every path checked before the first file is written
        if (const std::string why = unsafeRecordedPath(f.path); !why.empty()) {
          throw ConfigError("replay: the recorded file '" + f.path + "' is " + why + "; nothing written");
        }
      }
      for (const RecordedFile& f : config_.files) {
        std::string bytes = f.bytes;
        if (isYaml(f.path)) {
          for (const RecordedFile& other : config_.files) bytes = replacePath(bytes, other.path, root_ + other.path);
        }
        write(f.path, bytes);
      }
    } catch (...) {
      std::error_code ec;
      fs::remove_all(root_, ec);
      throw;
    }
  }
  ~ConfigCopy() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }
  ConfigCopy(const ConfigCopy&) = delete;
  ConfigCopy& operator=(const ConfigCopy&) = delete;

  std::string local(const std::string& recorded) const { return recorded.empty() ? recorded : root_ + recorded; }
  /// Error messages name the recorded paths, not the copy's.
  std::string unmap(std::string message) const {
    for (std::size_t at = message.find(root_); at != std::string::npos; at = message.find(root_, at))
      message.erase(at, root_.size());
    return message;
  }

  /// `key.path=value` into the copy (see replay.hpp).
  void apply(const std::string& spec) {
    const std::size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0) bad(spec, "expected key.path=value");
    const std::string key = spec.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(spec.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      bad(spec, "the value is not YAML (" + e.msg + ")");
    }
    std::vector<std::string> parts;
    std::stringstream ss(key);
    for (std::string part; std::getline(ss, part, '.');) {
      if (part.empty()) bad(spec, "an empty key in the path '" + key + "'");
      parts.push_back(part);
    }
    if (key.back() == '.') bad(spec, "an empty key in the path '" + key + "'");
    // The file that replaced `pipeline:` holds what pipeline.* means.
    std::string file = config_.config;
    std::size_t first = 0;
    if (!config_.pipeline_file.empty() && parts.size() > 1 && parts[0] == "pipeline") {
      file = config_.pipeline_file;
      first = 1;
    }
    YAML::Node node = document(file);
    std::string walked;
    for (std::size_t i = first; i < parts.size(); ++i) {
      const std::string& part = parts[i];
      const bool last = i + 1 == parts.size();
      if (node.IsSequence()) {
        char* end = nullptr;
        const long index = std::strtol(part.c_str(), &end, 10);
        if (*end != '\0' || index < 0 || static_cast<std::size_t>(index) >= node.size())
          bad(spec, "'" + walked + "' is a list of " + std::to_string(node.size()) + ": '" + part +
                        "' is not an index into it");
        if (last) {
          node[static_cast<std::size_t>(index)] = value;
          break;
        }
        node.reset(node[static_cast<std::size_t>(index)]);
      } else if (node.IsMap()) {
        if (last) {
          node[part] = value;
          break;
        }
        if (!node[part].IsDefined() || node[part].IsNull()) node[part] = YAML::Node(YAML::NodeType::Map);
        YAML::Node next = node[part];
        if (next.IsScalar()) {
          // A section held in a file of its own (ParamNode::childOrFile): go on in that file.
          const std::string named = resolve(file, next.Scalar());
          if (named.empty() || !isYaml(named))
            bad(spec, "'" + (walked.empty() ? part : walked + "." + part) + "' is the value '" + next.Scalar() +
                          "', not a map or a YAML file of the recorded configuration");
          file = named;
          node.reset(document(file));
        } else {
          node.reset(next);
        }
      } else {
        bad(spec, "'" + walked + "' is the value '" + node.Scalar() + "', not a map");
      }
      walked += (walked.empty() ? "" : ".") + part;
    }
    edited_[file] = true;
  }

  /// Writes the files the overrides changed.
  void flush() {
    for (const auto& [file, changed] : edited_) {
      if (!changed) continue;
      YAML::Emitter out;
      out << documents_.at(file);
      write(file, std::string(out.c_str()) + "\n");
    }
  }

 private:
  [[noreturn]] static void bad(const std::string& spec, const std::string& why) {
    throw ConfigError("--set " + spec + ": " + why);
  }

  void write(const std::string& recorded, const std::string& bytes) const {
    // Never outside the private folder, whatever reached here (the reader refuses such paths already).
    if (const std::string why = unsafeRecordedPath(recorded); !why.empty()) {
      throw ConfigError("replay: the recorded file '" + recorded + "' is " + why + "; nothing written");
    }
    const fs::path p(local(recorded));
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out << bytes;
    if (!out) throw std::runtime_error("replay: cannot write " + p.string());
  }

  // The recorded file a string of `file` names (as ParamNode::getPath resolves it), or "" when none.
  std::string resolve(const std::string& file, const std::string& value) const {
    fs::path p(value);
    if (p.is_absolute()) {
      const std::string s = p.string();
      if (s.rfind(root_, 0) == 0) p = s.substr(root_.size());
    } else {
      p = (fs::path(file).parent_path() / p).lexically_normal();
    }
    return config_.find(p.string()) ? p.string() : std::string();
  }

  YAML::Node document(const std::string& file) {
    auto it = documents_.find(file);
    if (it != documents_.end()) return it->second;
    std::string text;
    try {
      text = readBoundedFile(local(file), kYamlFileLimit, "the recorded copy of " + file);
    } catch (const FileReadError& e) {
      throw ConfigError(e.what());
    }
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(file + " (recorded copy): YAML syntax error: " + e.msg);
    }
    documents_[file] = root;
    edited_.emplace(file, false);
    return root;
  }

  const RecordedConfig& config_;
  std::string root_;
  std::map<std::string, YAML::Node> documents_;
  std::map<std::string, bool> edited_;
};

std::string hexBits(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(std::bit_cast<std::uint64_t>(v)));
  return buf;
}

std::string doubleText(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g (%s)", v, hexBits(v).c_str());
  return buf;
}

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// The first field of `replayed` that differs from `recorded`, in the order the forward pass produces them.
std::optional<ReplayDifference> firstDifference(const RecordedTick& recorded, const RecordedTick& replayed) {
  ReplayDifference d;
  d.tick = recorded.index;
  d.t = recorded.t;
  d.pilot = recorded.pilot;
  auto states = [&](const char* prefix, const QuadState& a, const QuadState& b) {
    const auto va = packState(a);
    const auto vb = packState(b);
    for (std::size_t i = 0; i < kStateFieldCount; ++i) {
      if (sameBits(va[i], vb[i])) continue;
      d.field = std::string(prefix) + "." + kStateFields[i];
      d.recorded = doubleText(va[i]);
      d.replayed = doubleText(vb[i]);
      return true;
    }
    return false;
  };
  auto named = [&](const char* field, const char* a, const char* b) {
    if (std::string_view(a) == b) return false;
    d.field = field;
    d.recorded = a;
    d.replayed = b;
    return true;
  };
  if (states("estimate", recorded.estimate, replayed.estimate)) return d;
  if (states("setpoint", recorded.setpoint, replayed.setpoint)) return d;
  if (named("command.mode", toString(recorded.command.mode), toString(replayed.command.mode))) return d;
  const auto ca = packCommand(recorded.command);
  const auto cb = packCommand(replayed.command);
  for (std::size_t i = 0; i < kCommandFieldCount; ++i) {
    if (sameBits(ca[i], cb[i])) continue;
    d.field = std::string("command.") + kCommandFields[i];
    d.recorded = doubleText(ca[i]);
    d.replayed = doubleText(cb[i]);
    return d;
  }
  if (named("pilot", toString(recorded.pilot), toString(replayed.pilot))) return d;
  if (named("pipeline", toString(recorded.pipeline), toString(replayed.pipeline))) return d;
  if (named("guard", toString(recorded.guard), toString(replayed.guard))) return d;
  return std::nullopt;
}


template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

}  // namespace

std::string ReplayReport::toText() const {
  std::ostringstream os;
  for (const std::string& n : notes) os << "replay: note: " << n << "\n";
  if (identical()) {
    os << "replay: " << ticks << " ticks, every command bit-identical";
    if (tasks > 0) os << " (" << tasks << " tasks re-applied, same verdicts)";
    os << "\n";
    return os.str();
  }
  if (first) {
    char t[32];
    std::snprintf(t, sizeof t, "%.3f", first->t);
    os << "replay: first difference at tick " << first->tick << " (t = " << t << " s, pilot "
       << toString(first->pilot) << "): " << first->field << " recorded " << first->recorded << " replayed "
       << first->replayed << "\n";
  }
  os << "replay: " << differing_ticks << " of " << ticks << " ticks differ";
  if (!task_differences.empty()) os << "; " << task_differences.size() << " of " << tasks << " tasks got another verdict";
  os << "\n";
  for (const ReplayTaskDifference& d : task_differences) {
    os << "replay: task " << toString(d.type) << " before tick " << d.tick << ": recorded "
       << (d.recorded_accepted ? "accepted" : "refused") << ", replayed "
       << (d.replayed_accepted ? "accepted" : "refused: " + d.reason) << "\n";
  }
  return os.str();
}

std::string ReplayReport::toJson() const {
  json::Json j;
  j["file"] = file;
  j["overrides"] = overrides;
  j["ticks"] = ticks;
  j["identical"] = identical();
  j["differing_ticks"] = differing_ticks;
  j["first_difference"] = nullptr;
  if (first) {
    json::Json& d = j["first_difference"];
    d["tick"] = first->tick;
    d["t"] = first->t;
    d["pilot"] = toString(first->pilot);
    d["field"] = first->field;
    d["recorded"] = first->recorded;
    d["replayed"] = first->replayed;
  }
  j["tasks"] = tasks;
  j["task_differences"] = task_differences.size();
  j["notes"] = notes;
  return json::line(j);
}

ReplayReport replayInputLog(const std::string& path, const ReplayOptions& options) {
  InputLogReader reader(path);
  const InputLogHeader& header = reader.header();
  ReplayReport report;
  report.file = path;
  report.overrides = options.overrides;
  for (const RecordedFile& f : header.config.files) {
    // The recorded path comes from the log: it may name a FIFO or /dev/zero now, hence the bounded read.
    std::string now;
    std::error_code ec;
    if (!fs::exists(f.path, ec)) {
      report.notes.push_back(f.path + " is gone since the recording (replayed from the recorded copy)");
      continue;
    }
    try {
      now = readBoundedFile(f.path, kConfigFileLimit, "the recorded configuration file");
    } catch (const FileReadError& e) {
      report.notes.push_back(std::string(e.what()) + " (replayed from the recorded copy)");
      continue;
    }
    if (fnv1a64(now) != f.fnv1a) {
      report.notes.push_back(f.path + " changed since the recording (replayed from the recorded copy)");
    }
  }

  // The flight as `agi fly` composed it, from the recorded copy with the overrides.
  ConfigCopy copy(header.config);
  for (const std::string& spec : options.overrides) copy.apply(spec);
  copy.flush();
  std::unique_ptr<Flight> flight;
  try {
    flight = Flight::fromFile(copy.local(header.config.config), copy.local(header.config.pipeline_file));
  } catch (const ConfigError& e) {
    std::string with;
    for (const std::string& spec : options.overrides) with += " --set " + spec;
    throw ConfigError("the recorded configuration of " + path + (with.empty() ? "" : " with" + with) +
                      " does not load: " + copy.unmap(e.what()) +
                      (with.empty() ? "" : " (line numbers of a file --set changed count in its rewritten copy)"));
  }
  Pilot& pilot = flight->executive().pilot();
  // Fly tasks get the mission's reference; the flight owns it and outlives the replay (a non-owning pointer).
  const std::shared_ptr<const Reference> reference(std::shared_ptr<const Reference>(), &flight->reference());
  bool reference_noted = false;

  InputRecord record;
  std::uint64_t records = 0;
  while (reader.next(&record)) {
    const std::size_t at = reader.recordOffset();
    std::visit(
        Overloaded{
            [&](const QuadState& s) { pilot.addState(s); },
            [&](const ImuSample& s) { pilot.addImu(s); },
            [&](const Pose& s) { pilot.addPose(s); },
            [&](const RotorSpeedSample& s) { pilot.addRotorSpeeds(s); },
            [&](const RecordedTask& r) {
              Task task = r.task;
              if (task.type == TaskType::kFly) {
                task.reference = reference;
                const Setpoint start = reference->start();
                const bool same = sameBits(reference->duration(), r.reference_duration) &&
                                  sameBits(start.state.p.x(), r.reference_start.x()) &&
                                  sameBits(start.state.p.y(), r.reference_start.y()) &&
                                  sameBits(start.state.p.z(), r.reference_start.z());
                if (!same && !reference_noted) {
                  reference_noted = true;
                  report.notes.push_back("the mission reference differs from the recorded one (duration " +
                                         doubleText(r.reference_duration) + " recorded, " +
                                         doubleText(reference->duration()) + " now)");
                }
              }
              const TaskResult result = pilot.handle(task, r.t);
              ++report.tasks;
              if (result.accepted != r.accepted) {
                report.task_differences.push_back(
                    {r.tick, r.t, r.task.type, r.accepted, result.accepted, result.reason});
              }
            },
            [&](const RecordedTick& r) {
              if (r.index != report.ticks) {
                throw InputLogError(path, at, "tick " + std::to_string(report.ticks) + ", found tick " +
                                                  std::to_string(r.index) + " (ticks are recorded in order)");
              }
              pilot.tick(r.t, r.outer);
              const RecordedTick replayed = RecordedTick::of(r.index, r.t, r.outer, pilot);
              if (auto d = firstDifference(r, replayed)) {
                ++report.differing_ticks;
                if (!report.first) report.first = std::move(*d);
              }
              ++report.ticks;
            },
            [&](const RecordedEnd& e) {
              if (e.ticks != report.ticks || e.records != records) {
                throw InputLogError(path, at,
                                    "an end record counting " + std::to_string(report.ticks) + " ticks and " +
                                        std::to_string(records) + " records, found " + std::to_string(e.ticks) +
                                        " and " + std::to_string(e.records));
              }
            },
        },
        record);
    ++records;
  }
  return report;
}

int runReplayCommand(const std::vector<std::string>& args) {
  auto app = cli::makeApp("agi replay", "Re-run a recorded flight's pilot on its input log (agi fly "
                                        "--record-inputs) and check that every command comes out bit-identical, or "
                                        "name the first tick and field that differ. Exit code 0 identical, 1 a "
                                        "difference, 2 an unreadable log or configuration.");
  std::string file;
  ReplayOptions options;
  bool json = false;
  app->add_option("FILE", file, "the input log (e.g. out/race/flight_inputs.bin)")->required();
  app->add_option("--set", options.overrides, "change a recorded configuration value before the replay: dotted key "
                                              "path through the files the sections name, value in YAML (repeat "
                                              "for several; e.g. pipeline.controller.kp=[25,25,25])")
      ->type_name("KEY=VALUE")->allow_extra_args(false);
  app->add_flag("--json", json, "the report as one line of JSON on stdout (the text goes to stderr)");
  if (const std::optional<int> code = cli::parse(*app, args)) return *code;
  ReplayReport report;
  try {
    report = replayInputLog(file, options);
  } catch (const InputLogError& e) {
    std::fprintf(stderr, "agi replay: not a readable input log: %s\n", e.what());
    return 2;
  }
  std::fputs(report.toText().c_str(), json ? stderr : stdout);  // with --json, stdout holds the JSON only
  if (json) std::printf("%s\n", report.toJson().c_str());
  return report.identical() ? 0 : 1;
}

}  // namespace agi
