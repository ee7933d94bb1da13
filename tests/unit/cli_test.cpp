// The command line as a user meets it: exit codes and messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

testing::CommandResult Cli(const std::string& args) {
  return testing::RunCommand(std::string(COUNTERPOISE_CLI) + " " + args);
}

TEST(Cli, VersionAndHelp) {
  const auto version = Cli("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_THAT(version.output, ContainsRegex("^counterpoise [0-9]+\\.[0-9]+\\.[0-9]+"));
  const auto help = Cli("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.output, HasSubstr("run"));
  EXPECT_THAT(help.output, HasSubstr("validate"));
  EXPECT_THAT(help.output, HasSubstr("plugins"));
}

TEST(Cli, BadArgumentsExitTwo) {
  EXPECT_EQ(Cli("").exit_code, 2);
  EXPECT_EQ(Cli("frobnicate").exit_code, 2);
  EXPECT_EQ(Cli("run").exit_code, 2);
  const auto bad_set = Cli("validate " + testing::SourcePath("experiments/examples/pendulum.yaml") +
                           " --set noequals");
  EXPECT_EQ(bad_set.exit_code, 2);
  EXPECT_THAT(bad_set.output, HasSubstr("--set noequals: expected KEY.PATH=VALUE"));
}

TEST(Cli, ValidateAcceptsTheExample) {
  const auto result = Cli("validate " + testing::SourcePath("experiments/examples/pendulum.yaml"));
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("valid (plant pendulum, estimator none, controller hold_posture)"));
}

TEST(Cli, ValidateNamesFileLineColumnAndKeyOfAMisspelledKey) {
  const auto dir = testing::FreshDir("cli");
  std::string text = testing::PendulumYaml();
  text.replace(text.find("control_rate"), 12, "control_rat");
  testing::WriteText(dir / "typo.yaml", text);
  const auto result = Cli("validate " + (dir / "typo.yaml").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, ContainsRegex(R"(typo\.yaml:3:1: unknown key 'control_rat')"));
}

TEST(Cli, ValidateReportsSetOverrideErrors) {
  const auto result = Cli("validate " + testing::SourcePath("experiments/examples/pendulum.yaml") +
                          " --set estimator.type=static_wrenc");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr("--set estimator.type=static_wrenc: estimator.type: expected one of:"));
}

TEST(Cli, MissingConfigFile) {
  const auto result = Cli("run /nonexistent/experiment.yaml");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr("/nonexistent/experiment.yaml: no such file"));
}

TEST(Cli, PluginsListsTheBuiltInsWithTheirKeys) {
  const auto result = Cli("plugins");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_THAT(result.output, HasSubstr("pendulum - "));
  EXPECT_THAT(result.output, HasSubstr("none - "));
  EXPECT_THAT(result.output, HasSubstr("hold_posture - "));
  EXPECT_THAT(result.output, ContainsRegex(R"(plant\.pendulum\.kp \(number\) = 3000\.0)"));
}

TEST(Cli, PluginsFromTheEnvironmentAreListed) {
  const auto result = testing::RunCommand(std::string("COUNTERPOISE_PLUGIN_PATH=") +
                                          COUNTERPOISE_TEST_PLUGIN_DIR "/../good_only " +
                                          COUNTERPOISE_CLI + " plugins");
  // The folder does not exist: a clear error, exit 2.
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr("COUNTERPOISE_PLUGIN_PATH"));
  const auto dir = testing::FreshDir("env");
  std::filesystem::copy_file(std::string(COUNTERPOISE_TEST_PLUGIN_DIR) + "/good_plugin.so", dir / "good_plugin.so");
  const auto listed = testing::RunCommand("COUNTERPOISE_PLUGIN_PATH=" + dir.string() + " " +
                                          COUNTERPOISE_CLI + " plugins");
  EXPECT_EQ(listed.exit_code, 0) << listed.output;
  EXPECT_THAT(listed.output, HasSubstr("test_constant - test plugin: a constant mass"));
  EXPECT_THAT(listed.output, HasSubstr("estimator.test_constant.mass (number) = 1.5"));
}

TEST(Cli, LoadingANonPluginSharedLibraryExitsTwoWithTheReason) {
  const auto dir = testing::FreshDir("cli");
  testing::WriteText(dir / "exp.yaml", std::string("plugins: [") + COUNTERPOISE_TEST_PLUGIN_DIR +
                                           "/not_a_plugin.so]\n" + testing::PendulumYaml());
  const auto result = Cli("run " + (dir / "exp.yaml").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, ContainsRegex(R"(exp\.yaml:1:11: plugins\[0\]: plugin .*not_a_plugin\.so refused: it is not a Counterpoise plugin)"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

TEST(Cli, RunWritesTheResultFolderAndIsReproducible) {
  const auto dir = testing::FreshDir("cli");
  testing::WriteText(dir / "exp.yaml", testing::PendulumYaml(0.3));
  const auto a = Cli("run " + (dir / "exp.yaml").string() + " --out " + (dir / "a").string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const auto b = Cli("run " + (dir / "exp.yaml").string() + " --out " + (dir / "b").string());
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(testing::ReadText(dir / "a/trace.csv"), testing::ReadText(dir / "b/trace.csv"));
  EXPECT_EQ(testing::ReadText(dir / "a/metrics.json"), testing::ReadText(dir / "b/metrics.json"));
  EXPECT_THAT(testing::ReadText(dir / "a/manifest.json"), HasSubstr("\"status\": \"complete\""));
  // A second run into a used folder is refused and leaves it alone.
  const auto again = Cli("run " + (dir / "exp.yaml").string() + " --out " + (dir / "a").string());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.output, HasSubstr("pass --force"));
  const auto forced = Cli("run " + (dir / "exp.yaml").string() + " --out " + (dir / "a").string() + " --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
}

}  // namespace
}  // namespace counterpoise

namespace counterpoise {
namespace {

// docs/config.md's key reference is generated; this keeps it from going stale.
TEST(Docs, ConfigReferenceMatchesTheRegisteredKeys) {
  const auto generated = testing::RunCommand(std::string(COUNTERPOISE_CLI) + " plugins --markdown");
  ASSERT_EQ(generated.exit_code, 0) << generated.output;
  const std::string doc = testing::ReadText(testing::SourcePath("docs/config.md"));
  const std::string marker = "<!-- Everything below is the output of `counterpoise plugins --markdown`";
  const auto at = doc.find(marker);
  ASSERT_NE(at, std::string::npos) << "docs/config.md lost its generated-section marker";
  const auto body = doc.substr(doc.find('\n', at) + 2);
  EXPECT_EQ(body, generated.output) << "docs/config.md is stale: run scripts/update-docs";
}

}  // namespace
}  // namespace counterpoise
