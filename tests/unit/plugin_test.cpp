// The plugin loader: a good plugin registers; every broken one is refused with the file and the
// reason, leaves nothing behind, and never crashes the process.
#include "core/plugin_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include "core/registry.h"
#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

std::string Plugin(const std::string& name) {
  return std::string(COUNTERPOISE_TEST_PLUGIN_DIR) + "/" + name + ".so";
}

std::string LoadError(const std::string& path) {
  try {
    LoadPlugin(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PluginLoader, GoodPluginRegistersItsComponents) {
  LoadPlugin(Plugin("good_plugin"));
  const auto* entry = GetRegistry<PayloadEstimator>().Find("test_constant");
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->origin, Plugin("good_plugin"));
  EXPECT_EQ(entry->list_keys().at(0).key, "mass");
  auto estimator = CreateComponent(*entry, entry->read_config(ConfigSource(), YAML::Load("{mass: 2.5}"), "e"),
                                   BuildContext{});
  auto state = estimator->AllocateState();
  WristSample sample;
  EXPECT_DOUBLE_EQ(estimator->Update(EstimatorInput{sample, nullptr}, *state).mass, 2.5);
  // Loading the same file again is harmless.
  EXPECT_NO_THROW(LoadPlugin(Plugin("good_plugin")));
}

TEST(PluginLoader, MissingFile) {
  EXPECT_THAT(LoadError("/nonexistent/libnothing.so"),
              ContainsRegex(R"(plugin /nonexistent/libnothing\.so refused: no such file)"));
}

TEST(PluginLoader, NotASharedLibrary) {
  const auto dir = testing::FreshDir("plugins");
  testing::WriteText(dir / "text.so", "this is not an ELF file\n");
  EXPECT_THAT(LoadError((dir / "text.so").string()),
              ContainsRegex(R"(text\.so refused: dlopen failed: .*)"));
}

TEST(PluginLoader, NotACounterpoisePlugin) {
  EXPECT_THAT(LoadError(Plugin("not_a_plugin")),
              ContainsRegex(R"(not_a_plugin\.so refused: it is not a Counterpoise plugin: it has no symbol counterpoise_plugin_api_version)"));
}

TEST(PluginLoader, WrongApiVersionSaysBothVersions) {
  EXPECT_THAT(LoadError(Plugin("wrong_version_plugin")),
              ContainsRegex(R"(wrong_version_plugin\.so refused: it was built against plugin API version 999, this Counterpoise has API version 1)"));
  EXPECT_EQ(GetRegistry<PayloadEstimator>().Find("test_other_version"), nullptr);
}

TEST(PluginLoader, DuplicateNameIsRefused) {
  EXPECT_THAT(LoadError(Plugin("duplicate_plugin")),
              ContainsRegex(R"(duplicate_plugin\.so refused: estimator type 'none' is already registered by built-in)"));
  EXPECT_EQ(GetRegistry<PayloadEstimator>().Find("none")->origin, "built-in");
}

TEST(PluginLoader, UnresolvedSymbolIsRefusedAtLoad) {
  EXPECT_THAT(LoadError(Plugin("unresolved_plugin")),
              ContainsRegex(R"(unresolved_plugin\.so refused: dlopen failed: .*undefined symbol: counterpoise_test_function_nobody_defines)"));
  EXPECT_EQ(GetRegistry<PayloadEstimator>().Find("test_unresolved"), nullptr);
}

TEST(PluginLoader, ThrowingFactoryIsAnErrorNamingThePlugin) {
  LoadPlugin(Plugin("throwing_plugin"));
  const auto& entry = GetRegistry<PayloadEstimator>().Get("test_throwing");
  try {
    CreateComponent(entry, entry.read_config(ConfigSource(), YAML::Node(), "e"), BuildContext{});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ContainsRegex(R"(estimator 'test_throwing' \(.*throwing_plugin\.so\) could not be built: calibration file missing)"));
  }
}

TEST(PluginLoader, DirectoriesFromTheEnvironment) {
  const auto dir = testing::FreshDir("env");
  std::filesystem::copy_file(Plugin("good_plugin"), dir / "good_copy.so");
  setenv(kPluginPathVariable, dir.c_str(), 1);
  // A copy registers the same names as the original: refused as a duplicate, with its path.
  try {
    LoadPluginsFromEnvironment();
    LoadPlugin(Plugin("good_plugin"));
    SUCCEED();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("already registered by"));
  }
  setenv(kPluginPathVariable, "/nonexistent/plugins", 1);
  try {
    LoadPluginsFromEnvironment();
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("COUNTERPOISE_PLUGIN_PATH: /nonexistent/plugins: no such directory"));
  }
  unsetenv(kPluginPathVariable);
}

TEST(Registry, UnknownTypeListsTheRegisteredOnes) {
  try {
    GetRegistry<BalanceController>().Get("hold_postur");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no controller type 'hold_postur' is registered; registered: "));
    EXPECT_THAT(e.what(), HasSubstr("hold_posture"));
  }
}

}  // namespace
}  // namespace counterpoise
