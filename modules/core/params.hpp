#pragma once
// Parameter loading from YAML with errors that name the file, the line, the key path, the value and what was
// expected (DESIGN.md, "Conventions"). Used at set-up only; nothing here runs in the loop.
//
//   ParamNode quad = ParamNode::fromFile("hardware/quads/kingfisher.yaml");
//   double mass = quad.get<double>("mass");
//   quad.require(mass > 0.0, "mass", "a positive mass [kg]");
//   quad.finish();   // unknown keys are errors, not silently ignored
//
// Every key read through get/child/items is recorded; finish() rejects any key of the map that was not read.
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "modules/core/math.hpp"
#include "modules/core/param_error.hpp"

namespace agi {

/// Bad user input found at set-up. what() is the full message for the user.
/// Set-up rule of every module: bad user input (a file, a key, a value) is a ConfigError naming file, key, value
/// and what was expected; a violated precondition of the calling code stays std::logic_error (modules/README.md).
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The ConfigError for parameters given in code rather than read from a file (a constructor's own check):
/// "<component>: key '<key>': expected <expected>".
ConfigError paramError(const std::string& component, const ParamError& error);

/// The files the loaders open while it lives, on this thread: every ParamNode::fromFile and every getPath (a key
/// that names a file a loader reads: a quadrotor, a trajectory CSV), absolute and lexically normal, in order,
/// without repeats. An input log records exactly these (executive/replay), not every string that names a file.
class ParamFileLog {
 public:
  ParamFileLog();
  ~ParamFileLog();
  ParamFileLog(const ParamFileLog&) = delete;
  ParamFileLog& operator=(const ParamFileLog&) = delete;
  const std::vector<std::string>& files() const { return files_; }
  /// Called by the loaders; does nothing when no log lives on this thread.
  static void note(const std::string& path);

 private:
  ParamFileLog* outer_;
  std::vector<std::string> files_;
};

class ParamNode {
 public:
  /// Loads a YAML file; a missing file or a syntax error throws ConfigError naming the file (and line).
  static ParamNode fromFile(const std::string& path);
  /// Parses YAML text; `name` stands for the file in messages.
  static ParamNode fromString(const std::string& text, const std::string& name);

  ParamNode(YAML::Node node, std::string file, std::string key_path);

  const std::string& file() const { return *file_; }
  /// Dotted path of this node from the file's root ("" for the root).
  const std::string& keyPath() const { return key_path_; }
  /// Directory against which relative paths in this file resolve.
  std::string directory() const;

  bool has(const std::string& key) const;
  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  std::size_t size() const { return node_.size(); }

  /// Required value. Supported T: double, int, bool, std::string, Vector3, Vector4, std::vector<double>.
  template <class T>
  T get(const std::string& key) const;
  /// Optional value: `fallback` when the key is absent (a present key of the wrong type is still an error).
  template <class T>
  T get(const std::string& key, const T& fallback) const {
    return has(key) ? get<T>(key) : fallback;
  }
  /// A path string resolved against this file's directory (absolute paths are kept).
  std::string getPath(const std::string& key) const;

  /// Required map (or any node) under key.
  ParamNode child(const std::string& key) const;
  /// The map under key, or, when the value is a string, the root map of the YAML file it names (resolved like
  /// getPath). Lets configurations share sections (a pipeline, a simulator) without copying them.
  ParamNode childOrFile(const std::string& key) const;
  /// Elements of the sequence under key.
  std::vector<ParamNode> items(const std::string& key) const;
  /// Elements of this node if it is a sequence.
  std::vector<ParamNode> elements() const;
  /// Scalar conversion of this node itself (for sequence elements).
  template <class T>
  T as() const;

  /// Throws ConfigError: "<file>:<line>: key '<path.key>' = '<value>': expected <expected>".
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  [[noreturn]] void fail(const ParamError& error) const { fail(error.key, error.expected); }
  /// fail(*error) if there is one (the result of a validate-style function). With `within` (e.g. "initial_std"),
  /// only an error under that child map counts, its key taken relative to it: called on the child node, the
  /// message then shows the child's line and value.
  void check(const std::optional<ParamError>& error, const std::string& within = "") const;
  /// fail(key, expected) unless ok.
  void require(bool ok, const std::string& key, const std::string& expected) const {
    if (!ok) fail(key, expected);
  }
  /// Rejects every key of this map that no get/child/items call has read.
  void finish() const;
  /// Marks a key as known without reading it (e.g. 'type', read by a registry before dispatch).
  void markRead(const std::string& key) const { read_->insert(key); }

 private:
  YAML::Node lookup(const std::string& key) const;
  std::string fullKey(const std::string& key) const;
  std::string location(const YAML::Node& n) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string key_path_;
  std::shared_ptr<std::set<std::string>> read_;
};

}  // namespace agi
