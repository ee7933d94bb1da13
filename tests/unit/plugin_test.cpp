// The plugin loader: a good plugin registers; every broken one is refused with the file and the
// reason, leaves nothing behind, and never crashes the process.
#include "core/framework/plugin_loader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <filesystem>

#include "core/framework/install_layout.h"
#include "core/framework/plugin_registration.h"
#include "core/framework/registry.h"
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
  auto state = estimator->AllocateState(RunContext{});
  WristSample sample;
  EXPECT_DOUBLE_EQ(estimator->Update(EstimatorInput{sample, nullptr}, *state).mass, 2.5);
  // Loading the same file again is harmless.
  EXPECT_NO_THROW(LoadPlugin(Plugin("good_plugin")));
}

TEST(PluginLoader, MissingFile) {
  EXPECT_THAT(LoadError("/nonexistent/libnothing.so"),
              ContainsRegex(R"(plugin /nonexistent/libnothing\.so refused: no such file)"));
}

// What is at the path is named; "no such file" only when nothing is. (A folder or file that cannot
// be read needs a user other than root: tests/unit/bad_input_test.cpp runs those as nobody.)
TEST(PluginLoader, APathThatIsNotAFileSaysWhatItIs) {
  const auto dir = testing::FreshDir("plugins");
  std::filesystem::create_symlink(dir / "gone.so", dir / "dangling.so");
  EXPECT_THAT(LoadError((dir / "dangling.so").string()),
              HasSubstr("dangling.so refused: no such file: it is a symbolic link to '" + (dir / "gone.so").string() +
                        "', which does not exist"));
  testing::WriteText(dir / "notes.txt", "a file, not a folder\n");
  EXPECT_THAT(LoadError((dir / "notes.txt/plugin.so").string()),
              HasSubstr("notes.txt/plugin.so refused: cannot be read: Not a directory (a part of the path is a file)"));
  std::filesystem::create_directories(dir / "folder.so");
  EXPECT_THAT(LoadError((dir / "folder.so").string()), HasSubstr("folder.so refused: it is a directory, not a shared library"));
  ASSERT_EQ(mkfifo((dir / "pipe.so").c_str(), 0644), 0);
  EXPECT_THAT(LoadError((dir / "pipe.so").string()),
              HasSubstr("pipe.so refused: expected a shared library, found a named pipe"));
  // A symbolic link to a library is followed: the library itself is then checked.
  std::filesystem::create_symlink(Plugin("not_a_plugin"), dir / "link.so");
  EXPECT_THAT(LoadError((dir / "link.so").string()), HasSubstr("link.so refused: it is not a Counterpoise plugin"));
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
              ContainsRegex(R"(wrong_version_plugin\.so refused: it was built against plugin API version 999, this Counterpoise has API version )" +
                            std::to_string(kPluginApiVersion)));
  EXPECT_EQ(GetRegistry<PayloadEstimator>().Find("test_other_version"), nullptr);
}

// The sizes of the structures a plugin was compiled with are checked, not only the version.
TEST(PluginLoader, OtherStructureLayoutIsRefusedNamingTheStructure) {
  const std::string bigger = std::to_string(sizeof(BuildContext) + sizeof(void*));
  EXPECT_THAT(LoadError(Plugin("wrong_layout_plugin")),
              HasSubstr("wrong_layout_plugin.so refused: it was built against headers of another layout "
                        "(sizeof(BuildContext) = " + bigger + ", this Counterpoise has " +
                        std::to_string(sizeof(BuildContext)) + "): rebuild it against this Counterpoise"));
  EXPECT_EQ(GetRegistry<PayloadEstimator>().Find("test_other_layout"), nullptr);
}

// The built-ins come from the component folder beside the framework library, through the same
// loader; the plants' library, which this test program links directly, is registered once.
TEST(PluginLoader, BuiltinComponentsAreLoadedFromBesideTheFramework) {
  EXPECT_THAT(detail::BuiltinRegistrationErrors(), ::testing::IsEmpty());
  for (const char* name : {"simbody_humanoid", "pendulum"}) {
    const auto* entry = GetRegistry<Plant>().Find(name);
    ASSERT_NE(entry, nullptr) << name;
    EXPECT_EQ(entry->origin, "built-in");
  }
  EXPECT_EQ(GetRegistry<PayloadEstimator>().Find("ceres_inertial")->origin, "built-in");
  EXPECT_EQ(GetRegistry<BalanceController>().Find("com_zmp")->origin, "built-in");
  EXPECT_TRUE(std::filesystem::is_regular_file(BuiltinComponentDir() / "counterpoise_plants.so"));
  for (const auto& file : LoadedPlugins()) {
    EXPECT_NE(std::filesystem::path(file).parent_path(), BuiltinComponentDir()) << file;
  }
  // A built-in library named as a plugin is already loaded: nothing happens.
  EXPECT_NO_THROW(LoadPlugin((BuiltinComponentDir() / "counterpoise_plants.so").string()));
  EXPECT_NO_THROW(LoadPlugin((BuiltinComponentDir() / "counterpoise_estimators.so").string()));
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

std::string EnvironmentError(const std::string& value) {
  setenv(kPluginPathVariable, value.c_str(), 1);
  std::string message = "no error";
  try {
    LoadPluginsFromEnvironment();
  } catch (const InputError& e) {
    message = e.what();
  }
  unsetenv(kPluginPathVariable);
  return message;
}

TEST(PluginLoader, AnEntryOfThePluginPathThatIsNotAFolderSaysWhatItIs) {
  const auto dir = testing::FreshDir("env");
  testing::WriteText(dir / "plugin.so", "");
  EXPECT_THAT(EnvironmentError((dir / "plugin.so").string()),
              HasSubstr("COUNTERPOISE_PLUGIN_PATH: " + (dir / "plugin.so").string() +
                        ": is not a directory: expected a directory of *.so plugins, found a regular file"));
  std::filesystem::create_directory_symlink(dir / "gone", dir / "dangling");
  EXPECT_THAT(EnvironmentError((dir / "dangling").string()),
              HasSubstr((dir / "dangling").string() + ": no such directory: it is a symbolic link to '" +
                        (dir / "gone").string() + "', which does not exist"));
  EXPECT_THAT(EnvironmentError((dir / "plugin.so/sub").string()),
              HasSubstr((dir / "plugin.so/sub").string() + ": cannot be read: Not a directory (a part of the path is a file)"));
  // Every entry is checked, not only the first.
  std::filesystem::create_directories(dir / "empty");
  EXPECT_THAT(EnvironmentError((dir / "empty").string() + "::" + (dir / "missing").string()),
              HasSubstr((dir / "missing").string() + ": no such directory (expected a directory of *.so plugins)"));
  EXPECT_EQ(EnvironmentError((dir / "empty").string()), "no error");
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
