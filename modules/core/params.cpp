#include "modules/core/params.hpp"

#include "modules/core/bounded_file.hpp"
#include "modules/core/yaml_document.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace agi {
namespace {

thread_local ParamFileLog* g_file_log = nullptr;  // the innermost ParamFileLog of this thread

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "<missing>";
  if (n.IsScalar()) return n.Scalar();
  std::ostringstream os;
  os << YAML::Dump(n);
  std::string s = os.str();
  for (char& c : s) {
    if (c == '\n') c = ' ';
  }
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

template <class T>
const char* expectedType();
template <>
const char* expectedType<double>() { return "a number"; }
template <>
const char* expectedType<int>() { return "an integer"; }
template <>
const char* expectedType<bool>() { return "true or false"; }
template <>
const char* expectedType<std::string>() { return "a string"; }

}  // namespace

ParamFileLog::ParamFileLog() : outer_(g_file_log) { g_file_log = this; }
ParamFileLog::~ParamFileLog() { g_file_log = outer_; }

void ParamFileLog::note(const std::string& path) {
  for (ParamFileLog* log = g_file_log; log != nullptr; log = log->outer_) {
    std::error_code ec;
    const std::string p = std::filesystem::absolute(std::filesystem::path(path), ec).lexically_normal().string();
    if (ec) continue;
    if (std::find(log->files_.begin(), log->files_.end(), p) == log->files_.end()) log->files_.push_back(p);
  }
}

namespace {
// The text of a configuration file, or a ConfigError naming the file and why it cannot be one.
std::string configText(const std::string& path) {
  try {
    return readBoundedFile(path, kYamlFileLimit, "the configuration file");
  } catch (const FileReadError& e) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) throw ConfigError(e.what());
    throw ConfigError(std::string(e.what()) + " (does it exist, relative to " +
                      std::filesystem::current_path().string() + "?)");
  }
}
}  // namespace

ParamNode ParamNode::fromFile(const std::string& path) {
  ParamFileLog::note(path);
  return fromString(configText(path), path);
}

ParamNode ParamNode::fromString(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(name + ": expected a YAML map at the top level");
  checkYamlDocument(root, name);
  return ParamNode(root, name, "");
}

ParamNode::ParamNode(YAML::Node node, std::string file, std::string key_path)
    : node_(std::move(node)),
      file_(std::make_shared<const std::string>(std::move(file))),
      key_path_(std::move(key_path)),
      read_(std::make_shared<std::set<std::string>>()) {}

std::string ParamNode::directory() const {
  const std::filesystem::path p(*file_);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

bool ParamNode::has(const std::string& key) const {
  if (!node_.IsMap()) return false;
  const YAML::Node n = node_[key];
  return n.IsDefined() && !n.IsNull();
}

std::string ParamNode::fullKey(const std::string& key) const {
  return key_path_.empty() ? key : key_path_ + "." + key;
}

std::string ParamNode::location(const YAML::Node& n) const {
  const YAML::Mark m = n.IsDefined() ? n.Mark() : node_.Mark();
  return m.line >= 0 ? *file_ + ":" + std::to_string(m.line + 1) : *file_;
}

void ParamNode::fail(const std::string& key, const std::string& expected) const {
  // An empty key names this node itself (sequence elements converted through as<T>()).
  const YAML::Node n = key.empty() ? node_ : node_.IsMap() ? node_[key] : YAML::Node();
  const std::string name = key.empty() ? key_path_ : fullKey(key);
  throw ConfigError(location(n) + ": key '" + name + "' = '" + describe(n) + "': expected " + expected);
}

void ParamNode::check(const std::optional<ParamError>& error, const std::string& within) const {
  if (!error) return;
  if (within.empty()) fail(*error);
  const std::string prefix = within + ".";
  if (error->key.rfind(prefix, 0) == 0) fail(error->key.substr(prefix.size()), error->expected);
}

ConfigError paramError(const std::string& component, const ParamError& error) {
  return ConfigError(component + ": key '" + error.key + "': expected " + error.expected);
}

YAML::Node ParamNode::lookup(const std::string& key) const {
  read_->insert(key);
  if (!node_.IsMap()) {
    throw ConfigError(location(node_) + ": key '" + (key_path_.empty() ? std::string("<root>") : key_path_) +
                      "': expected a map holding '" + key + "'");
  }
  const YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) {
    throw ConfigError(location(node_) + ": key '" + fullKey(key) + "' is missing");
  }
  return n;
}

namespace {
template <class T>
T scalarAs(const ParamNode& self, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) self.fail(key, expectedType<T>());
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    self.fail(key, expectedType<T>());
  }
}

std::vector<double> numberList(const ParamNode& self, const YAML::Node& n, const std::string& key, int want) {
  const std::string what = want > 0 ? "a list of " + std::to_string(want) + " numbers" : "a list of numbers";
  if (!n.IsSequence() || (want > 0 && static_cast<int>(n.size()) != want)) self.fail(key, what);
  std::vector<double> out;
  out.reserve(n.size());
  for (const auto& e : n) {
    try {
      out.push_back(e.as<double>());
    } catch (const YAML::Exception&) {
      self.fail(key, what);
    }
  }
  return out;
}
}  // namespace

template <>
double ParamNode::get<double>(const std::string& key) const {
  const double v = scalarAs<double>(*this, lookup(key), key);
  if (!std::isfinite(v)) fail(key, "a finite number");
  return v;
}
template <>
int ParamNode::get<int>(const std::string& key) const { return scalarAs<int>(*this, lookup(key), key); }
template <>
bool ParamNode::get<bool>(const std::string& key) const { return scalarAs<bool>(*this, lookup(key), key); }
template <>
std::string ParamNode::get<std::string>(const std::string& key) const {
  return scalarAs<std::string>(*this, lookup(key), key);
}
template <>
std::vector<double> ParamNode::get<std::vector<double>>(const std::string& key) const {
  return numberList(*this, lookup(key), key, 0);
}
template <>
Vector3 ParamNode::get<Vector3>(const std::string& key) const {
  const auto v = numberList(*this, lookup(key), key, 3);
  return Vector3(v[0], v[1], v[2]);
}
template <>
Vector4 ParamNode::get<Vector4>(const std::string& key) const {
  const auto v = numberList(*this, lookup(key), key, 4);
  return Vector4(v[0], v[1], v[2], v[3]);
}

template <>
double ParamNode::as<double>() const {
  try {
    return node_.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(location(node_) + ": key '" + key_path_ + "' = '" + describe(node_) + "': expected a number");
  }
}
template <>
std::string ParamNode::as<std::string>() const {
  if (!node_.IsScalar())
    throw ConfigError(location(node_) + ": key '" + key_path_ + "' = '" + describe(node_) + "': expected a string");
  return node_.Scalar();
}
template <>
Vector3 ParamNode::as<Vector3>() const {
  const auto v = numberList(*this, node_, "", 3);
  return Vector3(v[0], v[1], v[2]);
}

std::string ParamNode::getPath(const std::string& key) const {
  const std::filesystem::path p(get<std::string>(key));
  const std::string resolved =
      p.is_absolute() ? p.string() : (std::filesystem::path(directory()) / p).lexically_normal().string();
  ParamFileLog::note(resolved);
  return resolved;
}

ParamNode ParamNode::child(const std::string& key) const {
  ParamNode c(lookup(key), *file_, fullKey(key));
  c.file_ = file_;
  return c;
}

ParamNode ParamNode::childOrFile(const std::string& key) const {
  const YAML::Node n = lookup(key);
  if (n.IsScalar()) {
    // A file that cannot be a configuration is named with the key that points at it.
    const std::string path = getPath(key);
    std::string text;
    try {
      text = configText(path);
    } catch (const ConfigError& e) {
      fail(key, std::string("a map, or the path of a YAML file holding one (") + e.what() + ")");
    }
    return fromString(text, path);
  }
  if (!n.IsMap()) fail(key, "a map, or the path of a YAML file holding one");
  return child(key);
}

std::vector<ParamNode> ParamNode::items(const std::string& key) const {
  const YAML::Node n = lookup(key);
  if (!n.IsSequence()) fail(key, "a list");
  std::vector<ParamNode> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    ParamNode e(n[i], *file_, fullKey(key) + "[" + std::to_string(i) + "]");
    e.file_ = file_;
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<ParamNode> ParamNode::elements() const {
  std::vector<ParamNode> out;
  if (!node_.IsSequence()) return out;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    ParamNode e(node_[i], *file_, key_path_ + "[" + std::to_string(i) + "]");
    e.file_ = file_;
    out.push_back(std::move(e));
  }
  return out;
}

void ParamNode::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    // fromString refuses non-scalar keys; a node built in code may still hold one, and as<std::string>() would
    // throw yaml-cpp's bare "bad conversion".
    if (!kv.first.IsScalar()) {
      throw ConfigError(location(kv.first) + ": key '" + (key_path_.empty() ? std::string("<root>") : key_path_) +
                        "' holds a key that is not a name: expected plain keys");
    }
    const std::string key = kv.first.Scalar();
    if (read_->count(key) == 0) {
      std::string known;
      for (const auto& k : *read_) known += (known.empty() ? "" : ", ") + k;
      throw ConfigError(location(kv.first) + ": key '" + fullKey(key) + "' is not known here" +
                        (known.empty() ? std::string() : " (known keys: " + known + ")"));
    }
  }
}

}  // namespace agi
