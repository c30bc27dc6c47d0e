#pragma once
// Limits and rules that yaml-cpp does not enforce on a parsed document, checked once after YAML::Load:
// - at most `max_nodes` nodes, counting every visit through an alias (a "billion laughs" document of a few lines
//   expands to a tree no loader should walk), and at most `max_depth` levels of nesting;
// - every key of a map a scalar (a sequence or map as key has no name to report, and converting it to a string
//   throws yaml-cpp's bare "bad conversion" far from the file);
// - no key twice in one map: yaml-cpp keeps both pairs and `node[key]` silently returns the first.
// Errors are ConfigErrors naming the file, the line (both lines for a duplicate) and the key path. Set-up only.
#include <cstddef>
#include <string>

#include <yaml-cpp/yaml.h>

namespace agi {

struct YamlLimits {
  /// Our largest configuration has a few hundred nodes; a sampled reference belongs in a CSV, not in YAML.
  std::size_t max_nodes = 1'000'000;
  /// Our deepest configuration nests 5 levels.
  int max_depth = 64;
};

/// Throws ConfigError at the first node that breaks a rule above; `name` is the file in messages.
void checkYamlDocument(const YAML::Node& root, const std::string& name, const YamlLimits& limits = {});

}  // namespace agi
