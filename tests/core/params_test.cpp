#include "modules/core/params.hpp"

#include <gtest/gtest.h>

namespace agi {
namespace {

std::string errorOf(const auto& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(ParamNode, ReadsScalarsVectorsAndLists) {
  const ParamNode n = ParamNode::fromString("a: 1.5\nb: 3\nc: true\nd: text\ne: [1, 2, 3]\nf: [1, 2, 3, 4]\n", "t.yaml");
  EXPECT_EQ(n.get<double>("a"), 1.5);
  EXPECT_EQ(n.get<int>("b"), 3);
  EXPECT_TRUE(n.get<bool>("c"));
  EXPECT_EQ(n.get<std::string>("d"), "text");
  EXPECT_EQ(n.get<Vector3>("e"), Vector3(1, 2, 3));
  EXPECT_EQ(n.get<Vector4>("f"), Vector4(1, 2, 3, 4));
  EXPECT_NO_THROW(n.finish());
}

TEST(ParamNode, RejectsAnUnknownKeyNamingFileLineAndKeyPath) {
  const ParamNode n = ParamNode::fromString("outer:\n  known: 1\n  typo: 2\n", "configs/x.yaml");
  const ParamNode outer = n.child("outer");
  outer.get<double>("known");
  const std::string msg = errorOf([&] { outer.finish(); });
  EXPECT_NE(msg.find("configs/x.yaml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'outer.typo'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("known"), std::string::npos) << msg;  // lists the keys it knows
}

TEST(ParamNode, AcceptsAKeyMarkedRead) {
  const ParamNode n = ParamNode::fromString("type: x\n", "t.yaml");
  n.markRead("type");
  EXPECT_NO_THROW(n.finish());
}

TEST(ParamNode, NamesTheFullPathOfAMissingKey) {
  const ParamNode n = ParamNode::fromString("outer:\n  inner: {a: 1}\n", "t.yaml");
  const std::string msg = errorOf([&] { n.child("outer").child("inner").get<double>("b"); });
  EXPECT_NE(msg.find("t.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'outer.inner.b' is missing"), std::string::npos) << msg;
}

TEST(ParamNode, FallsBackOnlyWhenTheKeyIsAbsent) {
  const ParamNode n = ParamNode::fromString("a: word\n", "t.yaml");
  EXPECT_EQ(n.get<double>("b", 2.0), 2.0);
  const std::string msg = errorOf([&] { n.get<double>("a", 2.0); });
  EXPECT_NE(msg.find("'a' = 'word': expected a number"), std::string::npos) << msg;
}

TEST(ParamNode, RejectsAListOfTheWrongLength) {
  const ParamNode n = ParamNode::fromString("v: [1, 2]\n", "t.yaml");
  const std::string msg = errorOf([&] { n.get<Vector3>("v"); });
  EXPECT_NE(msg.find("t.yaml:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'v' = '[1, 2]': expected a list of 3 numbers"), std::string::npos) << msg;
}

TEST(ParamNode, RejectsNonFiniteNumbers) {
  const ParamNode n = ParamNode::fromString("a: .nan\n", "t.yaml");
  EXPECT_NE(errorOf([&] { n.get<double>("a"); }).find("a finite number"), std::string::npos);
}

TEST(ParamNode, ResolvesRelativePathsAgainstTheFileDirectory) {
  const ParamNode n = ParamNode::fromString("rel: ../tracks/a.csv\nabs: /data/b.csv\nhere: c.csv\n",
                                            "configs/sim/scenario.yaml");
  EXPECT_EQ(n.directory(), "configs/sim");
  EXPECT_EQ(n.getPath("rel"), "configs/tracks/a.csv");
  EXPECT_EQ(n.getPath("abs"), "/data/b.csv");
  EXPECT_EQ(ParamNode::fromString("here: c.csv\n", "top.yaml").getPath("here"), "c.csv");
}

TEST(ParamNode, ReportsASyntaxErrorWithFileAndLine) {
  const std::string msg = errorOf([] { ParamNode::fromString("a: 1\nb: [1, 2\n", "bad.yaml"); });
  EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
}

TEST(ParamNode, ReportsAMissingFile) {
  const std::string msg = errorOf([] { ParamNode::fromFile("no/such/file.yaml"); });
  EXPECT_NE(msg.find("no/such/file.yaml: cannot open"), std::string::npos) << msg;
}

TEST(ParamNode, NamesListElementsByIndex) {
  const ParamNode n = ParamNode::fromString("items:\n  - {x: 1}\n  - {x: oops}\n", "t.yaml");
  const auto items = n.items("items");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].get<double>("x"), 1.0);
  const std::string msg = errorOf([&] { items[1].get<double>("x"); });
  EXPECT_NE(msg.find("t.yaml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'items[1].x' = 'oops'"), std::string::npos) << msg;
}

}  // namespace
}  // namespace agi
