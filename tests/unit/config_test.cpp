// Strict config loading: every kind of bad input names FILE:LINE:COL, the key path, what was
// expected and what was found.
#include "core/framework/config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace counterpoise {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

struct Inner {
  double gain = 2.0;
  Eigen::Vector3d offset = Eigen::Vector3d(1, 2, 3);
  template <class A>
  void Visit(A& a) {
    a("gain", gain, Doc("a gain").Greater(0));
    a("offset", offset, Doc("an offset [m]"));
  }
};

struct Outer {
  int window = 200;
  std::string mode = "fast";
  bool enabled = true;
  std::vector<double> weights = {1.0, 2.0};
  std::map<std::string, double> posture;
  Inner inner;
  double low = 0.1, high = 0.5;
  template <class A>
  void Visit(A& a) {
    a("window", window, Doc("samples").Min(1).Max(10000));
    a("mode", mode, Doc("mode").OneOf({"fast", "slow"}));
    a("enabled", enabled, Doc("on or off"));
    a("weights", weights, Doc("weights"));
    a("posture", posture, Doc("joint angles"));
    a("inner", inner, Doc("nested"));
    a("low", low, Doc("lower"));
    a("high", high, Doc("upper"));
    a.Check(low < high, "high", "a value greater than low");
  }
};

Outer Parse(const std::string& text) {
  ConfigSource source("test.yaml");
  return ReadConfig<Outer>(source, YAML::Load(text), "section");
}

std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Config, DefaultsFillMissingKeys) {
  const Outer c = Parse("window: 50\ninner: {gain: 3}\n");
  EXPECT_EQ(c.window, 50);
  EXPECT_EQ(c.mode, "fast");
  EXPECT_DOUBLE_EQ(c.inner.gain, 3.0);
  EXPECT_DOUBLE_EQ(c.inner.offset.z(), 3.0);
}

TEST(Config, ReadsEveryType) {
  const Outer c = Parse(
      "window: 7\nmode: slow\nenabled: false\nweights: [0.5, 1.5, 2.5]\n"
      "posture: {knee: -0.3, hip: 0.1}\ninner: {offset: [0, 0, -1]}\n");
  EXPECT_EQ(c.window, 7);
  EXPECT_EQ(c.mode, "slow");
  EXPECT_FALSE(c.enabled);
  ASSERT_EQ(c.weights.size(), 3u);
  EXPECT_DOUBLE_EQ(c.weights[2], 2.5);
  EXPECT_DOUBLE_EQ(c.posture.at("knee"), -0.3);
  EXPECT_DOUBLE_EQ(c.inner.offset.z(), -1.0);
}

TEST(Config, UnknownKeyNamesLocationAndPath) {
  EXPECT_THAT(ErrorOf("window: 5\nwindwo: 6\n"),
              ContainsRegex(R"(^test\.yaml:2:1: unknown key 'section\.windwo': expected one of)"));
  EXPECT_THAT(ErrorOf("inner:\n  gian: 1\n"),
              ContainsRegex(R"(test\.yaml:2:3: unknown key 'section\.inner\.gian')"));
}

TEST(Config, WrongTypeSaysExpectedAndFound) {
  EXPECT_THAT(ErrorOf("window: many\n"),
              ContainsRegex(R"(test\.yaml:1:9: section\.window: expected an integer, found 'many')"));
  EXPECT_THAT(ErrorOf("window: 2.5\n"), HasSubstr("expected an integer, found '2.5'"));
  EXPECT_THAT(ErrorOf("enabled: maybe\n"), HasSubstr("section.enabled: expected true or false"));
  EXPECT_THAT(ErrorOf("inner: 3\n"), HasSubstr("section.inner: expected a map of keys, found '3'"));
  EXPECT_THAT(ErrorOf("weights: {a: 1}\n"), HasSubstr("section.weights: expected a list, found a map"));
  EXPECT_THAT(ErrorOf("inner: {offset: [1, 2]}\n"),
              HasSubstr("section.inner.offset: expected a list of 3 numbers, found a list of 2 items"));
  EXPECT_THAT(ErrorOf("weights: [1, x]\n"),
              ContainsRegex(R"(test\.yaml:1:14: section\.weights\[1\]: expected a number, found 'x')"));
}

TEST(Config, OutOfRangeSaysTheRange) {
  EXPECT_THAT(ErrorOf("window: 0\n"),
              HasSubstr("section.window: expected a number >= 1.0 and <= 10000.0, found '0'"));
  EXPECT_THAT(ErrorOf("inner: {gain: 0}\n"), HasSubstr("section.inner.gain: expected a number > 0.0"));
  EXPECT_THAT(ErrorOf("mode: medium\n"), HasSubstr("expected one of: fast, slow, found 'medium'"));
  EXPECT_THAT(ErrorOf("inner: {gain: .nan}\n"), HasSubstr("expected a finite number"));
}

TEST(Config, CrossKeyChecks) {
  EXPECT_THAT(ErrorOf("low: 1\nhigh: 0.5\n"),
              ContainsRegex(R"(test\.yaml:2:7: section\.high: expected a value greater than low)"));
}

TEST(Config, DuplicateKeysAreRefused) {
  EXPECT_THAT(ErrorOf("window: 1\nwindow: 2\n"),
              ContainsRegex(R"(test\.yaml:2:1: section\.window: expected each key once)"));
}

struct Needs {
  std::string name;
  template <class A>
  void Visit(A& a) { a("name", name, Doc("a name").Required()); }
};

TEST(Config, RequiredKeys) {
  ConfigSource source("n.yaml");
  try {
    ReadConfig<Needs>(source, YAML::Load("{}"), "thing");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing required key 'thing.name'"));
  }
}

TEST(Config, WriterRoundTripsEveryValue) {
  const Outer c = Parse("window: 9\nweights: [0.1, 0.2]\nposture: {a: 0.3}\ninner: {gain: 0.7}\n");
  const YAML::Node written = WriteConfig(c);
  const Outer back = ReadConfig<Outer>(ConfigSource("w.yaml"), YAML::Load(EmitYaml(written)), "s");
  EXPECT_EQ(back.window, 9);
  EXPECT_EQ(back.weights, c.weights);
  EXPECT_EQ(back.posture, c.posture);
  EXPECT_EQ(back.inner.gain, 0.7);  // shortest round-trip text: exact
}

TEST(Config, ListerShowsKeysDefaultsAndConstraints) {
  const auto keys = ListConfigKeys<Outer>();
  ASSERT_GE(keys.size(), 8u);
  EXPECT_EQ(keys[0].key, "window");
  EXPECT_EQ(keys[0].default_text, "200");
  EXPECT_EQ(keys[0].constraints, ">= 1.0 and <= 10000.0");
  bool found_nested = false;
  for (const auto& k : keys) found_nested |= k.key == "inner.gain" && k.default_text == "2.0";
  EXPECT_TRUE(found_nested);
}

TEST(Config, OverridesAreLocatedOnTheCommandLine) {
  YAML::Node root = YAML::Load("section: {window: 5}\n");
  ApplyOverride(root, "section.window", "zero");
  ConfigSource source("o.yaml");
  source.AddOverride("section.window", "section.window=zero");
  try {
    ReadConfig<Outer>(source, root["section"], "section");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--set section.window=zero: section.window: expected an integer"));
  }
}

TEST(Config, OverrideCreatesMissingMapsAndRefusesScalars) {
  YAML::Node root = YAML::Load("a: {b: 1}\n");
  ApplyOverride(root, "c.d.e", "[1, 2]");
  EXPECT_EQ(root["c"]["d"]["e"].size(), 2u);
  EXPECT_EQ(root["a"]["b"].as<int>(), 1);
  try {
    ApplyOverride(root, "a.b.c", "3");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'a.b' is not a map"));
  }
}

TEST(Config, ParseOverrideRejectsMalformedArguments) {
  EXPECT_THROW(ParseOverride("no_equals"), InputError);
  EXPECT_THROW(ParseOverride("=3"), InputError);
  EXPECT_THROW(ParseOverride("a..b=3"), InputError);
  const auto [key, value] = ParseOverride("estimator.type=static_wrench");
  EXPECT_EQ(key, "estimator.type");
  EXPECT_EQ(value, "static_wrench");
}

TEST(Config, YamlSyntaxErrorsNameTheFileAndLine) {
  const std::string path = ::testing::TempDir() + "/broken.yaml";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    std::fputs("a: 1\nb: [1, 2\nc: 3\n", f);
    std::fclose(f);
  }
  try {
    LoadYamlFile(path);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ContainsRegex("broken\\.yaml:[0-9]+:[0-9]+: not valid YAML"));
  }
  EXPECT_THROW(LoadYamlFile(path + ".missing"), InputError);
}

}  // namespace
}  // namespace counterpoise
