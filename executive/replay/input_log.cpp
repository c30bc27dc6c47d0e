// The input log's content types: configuration capture, field orders, fingerprints.
#include "executive/replay/input_log.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include <yaml-cpp/yaml.h>

#include "modules/core/bounded_file.hpp"
#include "modules/core/params.hpp"

namespace agi {
namespace {

namespace fs = std::filesystem;

std::string readBytes(const std::string& path) {
  try {
    return readBoundedFile(path, kConfigFileLimit, "a configuration file (to record it in the input log)");
  } catch (const FileReadError& e) {
    throw ConfigError(e.what());
  }
}

// Each file once, in order, with its bytes and fingerprint.
class FileCollector {
 public:
  explicit FileCollector(RecordedConfig* out) : out_(out) {}

  void add(const std::string& path) {
    const std::string abs = fs::absolute(fs::path(path)).lexically_normal().string();
    if (!seen_.insert(abs).second) return;
    RecordedFile f;
    f.path = abs;
    f.bytes = readBytes(abs);
    f.fnv1a = fnv1a64(f.bytes);
    out_->files.push_back(std::move(f));
  }

 private:
  RecordedConfig* out_;
  std::set<std::string> seen_;
};

}  // namespace

const char* toString(InputRecordType t) {
  switch (t) {
    case InputRecordType::kState: return "state";
    case InputRecordType::kImu: return "imu";
    case InputRecordType::kPose: return "pose";
    case InputRecordType::kRotorSpeeds: return "rotor";
    case InputRecordType::kTask: return "task";
    case InputRecordType::kTick: return "tick";
    case InputRecordType::kEnd: return "end";
  }
  return "?";
}

const std::array<const char*, kStateFieldCount> kStateFields{
    "t",      "p[0]",   "p[1]",   "p[2]",   "q.w",    "q.x",    "q.y",    "q.z",    "v[0]",   "v[1]",
    "v[2]",   "w[0]",   "w[1]",   "w[2]",   "a[0]",   "a[1]",   "a[2]",   "tau[0]", "tau[1]", "tau[2]",
    "j[0]",   "j[1]",   "j[2]",   "s[0]",   "s[1]",   "s[2]",   "bw[0]",  "bw[1]",  "bw[2]",  "ba[0]",
    "ba[1]",  "ba[2]",  "fd[0]",  "fd[1]",  "fd[2]",  "f[0]",   "f[1]",   "f[2]",   "f[3]"};

const std::array<const char*, kCommandFieldCount> kCommandFields{
    "t", "thrusts[0]", "thrusts[1]", "thrusts[2]", "thrusts[3]", "collective_thrust",
    "body_rates[0]", "body_rates[1]", "body_rates[2]"};

std::array<double, kStateFieldCount> packState(const QuadState& s) {
  std::array<double, kStateFieldCount> v{};
  std::size_t i = 0;
  v[i++] = s.t;
  auto put3 = [&](const Vector3& x) {
    for (int k = 0; k < 3; ++k) v[i++] = x[k];
  };
  put3(s.p);
  v[i++] = s.q.w();
  v[i++] = s.q.x();
  v[i++] = s.q.y();
  v[i++] = s.q.z();
  put3(s.v);
  put3(s.w);
  put3(s.a);
  put3(s.tau);
  put3(s.j);
  put3(s.s);
  put3(s.bw);
  put3(s.ba);
  put3(s.fd);
  for (int k = 0; k < 4; ++k) v[i++] = s.f[k];
  return v;
}

QuadState unpackState(const std::array<double, kStateFieldCount>& v) {
  QuadState s;
  std::size_t i = 0;
  s.t = v[i++];
  auto get3 = [&](Vector3& x) {
    for (int k = 0; k < 3; ++k) x[k] = v[i++];
  };
  get3(s.p);
  s.q.w() = v[i++];
  s.q.x() = v[i++];
  s.q.y() = v[i++];
  s.q.z() = v[i++];
  get3(s.v);
  get3(s.w);
  get3(s.a);
  get3(s.tau);
  get3(s.j);
  get3(s.s);
  get3(s.bw);
  get3(s.ba);
  get3(s.fd);
  for (int k = 0; k < 4; ++k) s.f[k] = v[i++];
  return s;
}

std::array<double, kCommandFieldCount> packCommand(const Command& c) {
  return {c.t,          c.thrusts[0],    c.thrusts[1],    c.thrusts[2],   c.thrusts[3],
          c.collective_thrust, c.body_rates[0], c.body_rates[1], c.body_rates[2]};
}

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

RecordedConfig RecordedConfig::collect(const std::string& config, const std::string& pipeline_file) {
  return ofOpenedFiles(config, pipeline_file, {});
}

RecordedConfig RecordedConfig::ofOpenedFiles(const std::string& config, const std::string& pipeline_file,
                                             const std::vector<std::string>& opened) {
  RecordedConfig c;
  c.config = fs::absolute(fs::path(config)).lexically_normal().string();
  if (!pipeline_file.empty()) c.pipeline_file = fs::absolute(fs::path(pipeline_file)).lexically_normal().string();
  FileCollector collector(&c);
  collector.add(c.config);
  if (!c.pipeline_file.empty()) collector.add(c.pipeline_file);
  for (const std::string& path : opened) {
    std::error_code ec;
    if (fs::is_regular_file(path, ec)) collector.add(path);  // a getPath whose file the loader did not need
  }
  return c;
}

const RecordedFile* RecordedConfig::find(const std::string& path) const {
  for (const RecordedFile& f : files) {
    if (f.path == path) return &f;
  }
  return nullptr;
}

RecordedTick RecordedTick::of(std::uint64_t index, double t, bool outer, const Pilot& pilot) {
  RecordedTick r;
  r.index = index;
  r.t = t;
  r.outer = outer;
  r.pilot = pilot.state();
  r.pipeline = pilot.activePipeline();
  r.guard = pilot.guardTrip();
  const ForwardPass& pass = pilot.lastPass();
  r.estimate = pass.estimate;
  r.setpoint = pass.setpoint.state;
  r.command = pass.command;
  return r;
}

InputLogError::InputLogError(const std::string& file, std::size_t offset, const std::string& expected)
    : std::runtime_error(file + ": byte " + std::to_string(offset) + ": " + expected), offset_(offset) {}

std::string unsafeRecordedPath(const std::string& path) {
  if (path.empty()) return "an empty path";
  if (path.size() > 4096) return "a path longer than 4096 bytes";
  if (path.find('\0') != std::string::npos) return "a path with a NUL byte";
  if (path[0] != '/') return "a relative path (recorded paths are absolute)";
  if (path.size() > 1 && path.back() == '/') return "a path that ends in '/'";
  if (path.find("//") != std::string::npos) return "a path with an empty component ('//')";
  std::size_t at = 1;
  while (at <= path.size()) {
    const std::size_t end = std::min(path.find('/', at), path.size());
    const std::string part = path.substr(at, end - at);
    if (part == "." || part == "..") return "a path with a '" + part + "' component (it could leave the replay's folder)";
    at = end + 1;
  }
  return {};
}

}  // namespace agi
