// Config: YAML parsing, located errors, checked conversions and unknown-key detection.
#include "galileo/core/config.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "testing/testing.hpp"

namespace galileo {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

using galileo::testing::contains;

TEST(Config, SyntaxErrorsNameLineAndColumn) {
  const std::string e =
      error_of([] { Config::from_yaml_string("a: 1\nb: [1, 2\nc: 3\n", "f.yaml"); });
  EXPECT_TRUE(contains(e, "f.yaml:")) << e;
  EXPECT_TRUE(contains(e, "YAML syntax error")) << e;
  EXPECT_TRUE(contains(e, ":3:") || contains(e, ":2:")) << e;
}

TEST(Config, ASecondDocumentIsRefusedNotIgnored) {
  const std::string e =
      error_of([] { Config::from_yaml_string("name: x\n---\nname: y\n", "f.yaml"); });
  EXPECT_TRUE(contains(e, "f.yaml:2:1: a second YAML document (after '---')")) << e;
}

TEST(Config, DeepNestingIsNamedAsSuchNotAsABadFile) {
  const std::string deep = "a: " + std::string(3000, '[') + std::string(3000, ']') + "\n";
  const std::string e = error_of([&] { Config::from_yaml_string(deep, "f.yaml"); });
  EXPECT_TRUE(contains(e, "f.yaml:1:")) << e;
  EXPECT_TRUE(contains(e, "levels deep")) << e;
  EXPECT_FALSE(contains(e, "bad file")) << e;
}

TEST(Config, AliasExpansionIsBoundedInBytesNotOnlyInNodes) {
  // 3 kB of text behind 30 x 30 x 30 aliases: 27,000 nodes (under the node limit) of 30 kB.
  std::string text = "a0: &a0 \"" + std::string(30000, 'x') + "\"\n";
  for (int i = 1; i <= 3; ++i) {
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 30; ++k) text += (k ? ", *a" : "*a") + std::to_string(i - 1);
    text += "]\n";
  }
  const std::string e = error_of([&] { Config::from_yaml_string(text, "f.yaml"); });
  EXPECT_TRUE(contains(e, "more than 64 MB of text once its aliases are expanded")) << e;
}

TEST(Config, NumbersOutOfRangeAreCalledSoAndIntegralNumbersAreIntegers) {
  const Config c = Config::from_yaml_string(
      "big: 1e309\nwide: 4294967297\nsci: 1e6\nhalf: 2.5\ntiny: 1e-400\n", "f.yaml");
  std::string e = error_of([&] { c.at("big").as_double(); });
  EXPECT_TRUE(contains(e, "f.yaml:1:6: big: '1e309' is out of range")) << e;
  e = error_of([&] { c.at("big").as_int(); });
  EXPECT_TRUE(contains(e, "'1e309' is out of range: an integer here is at most 2147483647")) << e;
  e = error_of([&] { c.at("wide").as_int(); });
  EXPECT_TRUE(contains(e, "'4294967297' is out of range: an integer here is at most 2147483647"))
      << e;
  EXPECT_EQ(c.at("sci").as_int(), 1000000);
  e = error_of([&] { c.at("half").as_int(); });
  EXPECT_TRUE(contains(e, "expected an integer, got '2.5'")) << e;
  EXPECT_EQ(c.at("tiny").as_double(), 0.0);
  EXPECT_TRUE(std::isinf(c.at("big").as_bound(0.0)));  // a bound past the largest double
}

TEST(Config, ASymbolicLinkLoopIsCalledSo) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("galileo_config_loop_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::create_symlink(dir / "b.yaml", dir / "a.yaml");
  std::filesystem::create_symlink(dir / "a.yaml", dir / "b.yaml");
  const std::string e = error_of([&] { Config::from_yaml_file((dir / "a.yaml").string()); });
  std::filesystem::remove_all(dir);
  EXPECT_TRUE(contains(e, "a.yaml': Too many levels of symbolic links")) << e;
}

TEST(Config, UnknownKeysAreRefusedWithASuggestion) {
  const Config c = Config::from_yaml_string("segments: 4\nsegmnts: 5\n", "f.yaml");
  EXPECT_EQ(c.get("segments", 1), 4);
  const std::string e = error_of([&] { c.check_all_used(); });
  EXPECT_TRUE(contains(e, "f.yaml:2:1")) << e;
  EXPECT_TRUE(contains(e, "unknown key 'segmnts'")) << e;
  EXPECT_TRUE(contains(e, "did you mean 'segments'")) << e;
}

TEST(Config, NestedUnknownKeysNameTheirPath) {
  const Config c = Config::from_yaml_string("phases:\n  - name: a\n    degre: 3\n", "f.yaml");
  const Config& p = c.at("phases")[0];
  p.get("name", "x");
  p.get("degree", 4);
  const std::string e = error_of([&] { c.check_all_used(); });
  EXPECT_TRUE(contains(e, "f.yaml:3:5: phases[0]: unknown key 'degre' (did you mean 'degree'?)"))
      << e;
}

TEST(Config, TypeErrorsSayWhatWasExpected) {
  const Config c = Config::from_yaml_string("n: four\nv: [1, x]\nb: maybe\n", "f.yaml");
  EXPECT_TRUE(
      contains(error_of([&] { c.get("n", 1); }), "f.yaml:1:4: n: expected an integer, got 'four'"));
  EXPECT_TRUE(contains(error_of([&] { c.at("v").as_vector(); }), "expected a number, got 'x'"));
  EXPECT_TRUE(contains(error_of([&] { c.get("b", true); }), "expected true or false"));
  EXPECT_TRUE(contains(error_of([&] { c.at("v").as_vector(3); }), "expected 3 numbers, got 2"));
  EXPECT_TRUE(contains(error_of([&] { c.at("missing"); }), "missing required key 'missing'"));
}

TEST(Config, NonFiniteNumbersAreRefusedExceptAsBounds) {
  const Config c = Config::from_yaml_string("a: .nan\nb: .inf\nc: [null, -.inf, 2]\n", "f.yaml");
  EXPECT_TRUE(contains(error_of([&] { c.at("a").as_double(); }), "finite"));
  EXPECT_TRUE(contains(error_of([&] { c.at("b").as_double(); }), "finite"));
  const auto lo = c.at("c").as_bounds(3, -INFINITY);
  EXPECT_TRUE(std::isinf(lo[0]) && lo[0] < 0);
  EXPECT_TRUE(std::isinf(lo[1]) && lo[1] < 0);
  EXPECT_EQ(lo[2], 2.0);
  EXPECT_FALSE(error_of([&] { c.at("a").as_bound(0.0); }).empty());  // NaN is never a bound
}

TEST(Config, DuplicateKeysAreErrors) {
  const std::string e = error_of([] { Config::from_yaml_string("a: 1\na: 2\n", "f.yaml"); });
  EXPECT_TRUE(contains(e, "duplicate key 'a'")) << e;
}

TEST(Config, OptionalVectorsTurnNullIntoNaN) {
  const Config c = Config::from_yaml_string("x: [1, null, 3]\n");
  const auto v = c.at("x").as_optional_vector(3);
  EXPECT_EQ(v[0], 1.0);
  EXPECT_TRUE(std::isnan(v[1]));
  EXPECT_EQ(v[2], 3.0);
}

TEST(Config, BuiltTreesReportTheirPaths) {
  Config root = Config::map();
  Config inner = Config::map();
  inner.set("k", "word");
  root.set("outer", inner);
  const std::string e = error_of([&] { root.at("outer").at("k").as_double(); });
  EXPECT_TRUE(contains(e, "outer.k")) << e;
}

TEST(Config, ClonesAreDeepAndUnread) {
  const Config c = Config::from_yaml_string("a: {b: [1, 2]}\nc: 3\n", "f.yaml");
  Config copy = c.clone();
  EXPECT_EQ(copy.at("a").at("b").as_vector(), (std::vector<double>{1, 2}));
  copy.set("c", 4.0);
  EXPECT_EQ(c.get("c", 0), 3);
  // The clone's reads marked only its own nodes: the original still finds 'a' unread.
  Config fresh = Config::from_yaml_string("a: {b: [1, 2]}\nc: 3\n", "f.yaml");
  Config read = fresh.clone();
  read.at("a").at("b");
  read.get("c", 0);
  EXPECT_NO_THROW(read.check_all_used());
  fresh.get("c", 0);
  EXPECT_TRUE(contains(error_of([&] { fresh.check_all_used(); }), "unknown key 'a'"));
  // Nested nodes keep their file positions and paths.
  const std::string e = error_of([&] { c.clone().at("a").at("b")[1].as_bool(); });
  EXPECT_TRUE(contains(e, "f.yaml:1:12: a.b[1]: expected true or false")) << e;
  EXPECT_EQ(e, error_of([&] { c.at("a").at("b")[1].as_bool(); }));
}

// Content, not identity: a clone or a second parse of the same text is the same; a changed
// value, a key in another order, another length or another file is not. Nothing is read.
TEST(Config, SameContentComparesTextsKeysAndFiles) {
  const std::string text = "a: {b: [1, 2]}\nc: x\n";
  const Config c = Config::from_yaml_string(text, "f.yaml");
  EXPECT_TRUE(c.same_content(c.clone()));
  EXPECT_TRUE(c.same_content(Config::from_yaml_string(text, "f.yaml")));
  EXPECT_FALSE(c.same_content(Config::from_yaml_string("a: {b: [1, 3]}\nc: x\n", "f.yaml")));
  EXPECT_FALSE(c.same_content(Config::from_yaml_string("c: x\na: {b: [1, 2]}\n", "f.yaml")));
  EXPECT_FALSE(c.same_content(Config::from_yaml_string("a: {b: [1, 2, 3]}\nc: x\n", "f.yaml")));
  EXPECT_FALSE(c.same_content(Config::from_yaml_string(text, "g.yaml")));
  EXPECT_TRUE(contains(error_of([&] { c.check_all_used(); }), "unknown key 'a'"));
}

// Numbers a program writes are kept as doubles (Config::number, Config::numbers): each reads
// back, and answers every question, as the YAML text of its shortest form does.
TEST(Config, WrittenNumbersReadAsTheTextOfTheirShortestForm) {
  Config w = Config::map();
  w.set("x", 0.1);
  w.set("v", std::vector<double>{1.5, -0.0, 1e-300, 3});
  w.set("b", std::vector<double>{-INFINITY, 2});
  w.set("n", std::vector<double>{1, NAN});
  const Config y =
      Config::from_yaml_string("x: 0.1\nv: [1.5, -0, 1e-300, 3]\nb: [-.inf, 2]\nn: [1, .nan]\n");
  EXPECT_EQ(w.at("x").as_string(), "0.1");
  EXPECT_EQ(w.at("x").as_double(), y.at("x").as_double());
  EXPECT_EQ(w.at("v").size(), 4u);
  const std::vector<double> wv = w.at("v").as_vector(4), yv = y.at("v").as_vector(4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(wv[i], yv[i]);
    EXPECT_EQ(std::signbit(wv[i]), std::signbit(yv[i]));
    EXPECT_EQ(w.at("v")[i].as_string(), y.at("v")[i].as_string());
  }
  EXPECT_EQ(w.at("v")[3].as_int(), 3);
  EXPECT_EQ(w.at("b").as_bounds(2, 0.0), y.at("b").as_bounds(2, 0.0));
  // Refusals name the item, as for parsed text.
  const std::string e = error_of([&] { w.at("b").as_vector(); });
  EXPECT_TRUE(contains(e, "b[0]: expected a finite number, got '-.inf'")) << e;
  EXPECT_TRUE(contains(error_of([&] { w.at("n").as_bounds(2, 0.0); }),
                       "n[1]: expected a number or null, got '.nan'"));
  EXPECT_TRUE(contains(error_of([&] { w.at("v").as_vector(3); }), "expected 3 numbers, got 4"));
  EXPECT_TRUE(
      contains(error_of([&] { w.at("x").as_bool(); }), "expected true or false, got '0.1'"));
  // Content: as number() items would be; -0 is not 0, NaN is NaN; clones are deep.
  Config items = Config::sequence();
  for (double v : {1.5, -0.0, 1e-300, 3.0}) items.push_back(Config::number(v));
  EXPECT_TRUE(Config::numbers({1.5, -0.0, 1e-300, 3}).same_content(items));
  EXPECT_TRUE(items.same_content(Config::numbers({1.5, -0.0, 1e-300, 3})));
  EXPECT_FALSE(Config::numbers({1.5, 0.0, 1e-300, 3}).same_content(items));
  EXPECT_TRUE(Config::numbers({NAN}).same_content(Config::numbers({NAN})));
  EXPECT_FALSE(Config::numbers({1}).same_content(Config::numbers({1, 2})));
  Config copy = w.at("v").clone();
  copy.push_back(Config::number(7));
  EXPECT_EQ(copy.as_vector(), (std::vector<double>{1.5, -0.0, 1e-300, 3, 7}));
  EXPECT_EQ(w.at("v").size(), 4u);
}

}  // namespace
}  // namespace galileo
