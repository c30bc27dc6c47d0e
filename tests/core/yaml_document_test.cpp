#include "modules/core/yaml_document.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "modules/core/params.hpp"

namespace agi {
namespace {

std::string loadError(const std::string& yaml) {
  try {
    ParamNode::fromString(yaml, "t.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(BoundedYaml, ADuplicateKeyIsAnErrorNamingBothLines) {
  const std::string msg = loadError("a: 1\nb: 2\na: 3\n");
  EXPECT_TRUE(has(msg, "t.yaml:3: key 'a': key given twice in one map (lines 1 and 3): expected each key once")) << msg;
}

TEST(BoundedYaml, ADuplicateKeyInANestedMapNamesItsKeyPath) {
  const std::string msg = loadError("outer:\n  list:\n    - {x: 1, y: 2, x: 3}\n");
  EXPECT_TRUE(has(msg, "t.yaml:3: key 'outer.list[0].x': key given twice in one map (lines 3 and 3)")) << msg;
}

TEST(BoundedYaml, TheSameKeyInTwoMapsIsFine) {
  EXPECT_NO_THROW(ParamNode::fromString("a: {x: 1}\nb: {x: 2}\n", "t.yaml"));
}

TEST(BoundedYaml, ANonScalarKeyNamesTheFileAndLineInsteadOfBadConversion) {
  const std::string msg = loadError("ok: 1\n? [1, 2]\n: 3\n");
  EXPECT_TRUE(has(msg, "t.yaml:2: a map key that is a sequence: expected a plain key (a name)")) << msg;
  EXPECT_FALSE(has(msg, "bad conversion")) << msg;
  const std::string nested = loadError("outer:\n  {a: 1}: 3\n");
  EXPECT_TRUE(has(nested, "t.yaml:2: key 'outer': a map key that is a map")) << nested;
}

TEST(BoundedYaml, NestingDeeperThanTheLimitIsRefused) {
  auto nested = [](int levels) { return "a: " + std::string(static_cast<std::size_t>(levels), '[') + "1" +
                                        std::string(static_cast<std::size_t>(levels), ']') + "\n"; };
  // The root map is level 0, 'a' level 1: 63 brackets put the scalar at level 64.
  EXPECT_NO_THROW(ParamNode::fromString(nested(63), "t.yaml"));
  const std::string msg = loadError(nested(64));
  EXPECT_TRUE(has(msg, "t.yaml:1: key 'a")) << msg;
  EXPECT_TRUE(has(msg, "nesting deeper than 64 levels")) << msg;
}

TEST(BoundedYaml, TheNodeCountLimitCountsExactly) {
  const YAML::Node list = YAML::Load("[1, 2, 3]");  // 4 nodes: the sequence and its elements
  EXPECT_NO_THROW(checkYamlDocument(list, "t.yaml", YamlLimits{4, 64}));
  try {
    checkYamlDocument(list, "t.yaml", YamlLimits{3, 64});
    ADD_FAILURE() << "4 nodes passed a limit of 3";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(has(e.what(), "t.yaml:1: key '[2]': more than 3 YAML nodes")) << e.what();
  }
}

TEST(BoundedYaml, AnAliasBombIsRefusedQuickly) {
  // Six lines whose aliases expand to 10^7 leaves: yaml-cpp shares the nodes, a walk would visit each.
  const std::string yaml =
      "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n"
      "l1: &l1 [*l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0, *l0]\n"
      "l2: &l2 [*l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1, *l1]\n"
      "l3: &l3 [*l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2, *l2]\n"
      "l4: &l4 [*l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3, *l3]\n"
      "l5: &l5 [*l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4, *l4]\n"
      "l6: [*l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5, *l5]\n";
  const auto start = std::chrono::steady_clock::now();
  const std::string msg = loadError(yaml);
  EXPECT_TRUE(has(msg, "more than 1000000 YAML nodes (aliases counted at each use)")) << msg;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST(BoundedYaml, FinishNamesANonScalarKeyOfANodeBuiltInCode) {
  const ParamNode n(YAML::Load("? [1, 2]\n: 3\n"), "code.yaml", "");
  try {
    n.finish();
    ADD_FAILURE() << "a sequence key passed finish()";
  } catch (const ConfigError& e) {
    EXPECT_TRUE(has(e.what(), "code.yaml:1: key '<root>' holds a key that is not a name")) << e.what();
  }
}

}  // namespace
}  // namespace agi
