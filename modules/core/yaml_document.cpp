#include "modules/core/yaml_document.hpp"

#include <map>
#include <vector>

#include "modules/core/params.hpp"

namespace agi {
namespace {

class DocumentWalk {
 public:
  DocumentWalk(const std::string& name, const YamlLimits& limits) : name_(name), limits_(limits) {}

  void visit(const YAML::Node& n, int depth) {
    if (++nodes_ > limits_.max_nodes) {
      fail(n, "more than " + std::to_string(limits_.max_nodes) +
                  " YAML nodes (aliases counted at each use): expected a configuration, not a data set");
    }
    if (depth > limits_.max_depth) {
      fail(n, "nesting deeper than " + std::to_string(limits_.max_depth) + " levels: expected at most " +
                  std::to_string(limits_.max_depth));
    }
    if (n.IsMap()) {
      // Keys by text, with the line of their first appearance.
      std::map<std::string, int> seen;
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) {
          fail(kv.first, "a map key that is a " + std::string(kv.first.IsMap() ? "map" : "sequence") +
                             ": expected a plain key (a name)");
        }
        const std::string& key = kv.first.Scalar();
        const int line = kv.first.Mark().line + 1;
        const auto [it, fresh] = seen.emplace(key, line);
        if (!fresh) {
          path_.push_back(key);
          fail(kv.first, "key given twice in one map (lines " + std::to_string(it->second) + " and " +
                             std::to_string(line) + "): expected each key once (YAML would keep the first silently)");
        }
        path_.push_back(key);
        visit(kv.second, depth + 1);
        path_.pop_back();
      }
    } else if (n.IsSequence()) {
      std::size_t i = 0;
      for (const auto& e : n) {
        // Appended, not chained with operator+ (GCC 12's false -Wrestrict).
        std::string index = "[";
        index += std::to_string(i++);
        index += ']';
        path_.push_back(std::move(index));
        visit(e, depth + 1);
        path_.pop_back();
      }
    }
  }

 private:
  [[noreturn]] void fail(const YAML::Node& at, const std::string& what) const {
    std::string key;
    for (const std::string& part : path_) {
      if (!key.empty() && part.front() != '[') key += '.';
      key += part;
    }
    const int line = at.Mark().line;
    const std::string where = line >= 0 ? name_ + ":" + std::to_string(line + 1) : name_;
    throw ConfigError(where + ": " + (key.empty() ? std::string() : "key '" + key + "': ") + what);
  }

  const std::string& name_;
  const YamlLimits& limits_;
  std::size_t nodes_{0};
  std::vector<std::string> path_;
};

}  // namespace

void checkYamlDocument(const YAML::Node& root, const std::string& name, const YamlLimits& limits) {
  DocumentWalk(name, limits).visit(root, 0);
}

}  // namespace agi
