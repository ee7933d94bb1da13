// The command line as a user meets it: exit codes and messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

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

// --- counterpoise model URDF ------------------------------------------------------------------------

const std::string kJvrc1 = std::string(COUNTERPOISE_SOURCE_DIR) + "/../shared/models/jvrc1/jvrc1.urdf";

nlohmann::json ModelJson(const std::string& args) {
  const auto result = Cli("model " + args + " --json");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  const auto brace = result.output.find('{');
  if (result.exit_code != 0 || brace == std::string::npos) return nlohmann::json::object();
  return nlohmann::json::parse(result.output.substr(brace));
}

void ExpectSameModel(const nlohmann::json& a, const nlohmann::json& b) {
  EXPECT_EQ(a["joints"], b["joints"]);
  EXPECT_NEAR(a["total_mass"].get<double>(), b["total_mass"].get<double>(), 1e-12);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(a["com"][r].get<double>(), b["com"][r].get<double>(), 1e-12) << "com[" << r << "]";
    const auto& ja = a["com_jacobian"][r];
    const auto& jb = b["com_jacobian"][r];
    ASSERT_EQ(ja.size(), jb.size());
    for (std::size_t j = 0; j < ja.size(); ++j) {
      EXPECT_NEAR(ja[j].get<double>(), jb[j].get<double>(), 1e-12) << "com_jacobian[" << r << "][" << j << "]";
    }
  }
}

// A URDF is read alone: the repo's Mahru URDF, and a copy of it that has no description beside it
// and none built in under its name, answer as the named model does.
TEST(ModelCommand, AUrdfAloneAnswersAsTheNamedModel) {
  const std::string q = " --q r_elbow=-0.5 --q l_knee=0.6 --q r_shoulder_pitch=0.3";
  const nlohmann::json named = ModelJson("mahru" + q);
  ASSERT_TRUE(named.contains("com_jacobian"));
  ExpectSameModel(ModelJson(testing::SourcePath("plants/models/mahru.urdf") + q), named);
  const auto dir = testing::FreshDir("model");
  std::filesystem::copy_file(testing::SourcePath("plants/models/mahru.urdf"), dir / "bare_robot.urdf");
  ExpectSameModel(ModelJson((dir / "bare_robot.urdf").string() + q), named);
}

// JVRC-1, read where it is: the mass is the URDF's links' masses summed, and the CoM Jacobian is
// the derivative of the CoM the command itself reports (central differences).
TEST(ModelCommand, AnyUrdfGivesMassComAndComJacobian) {
  if (!std::filesystem::exists(kJvrc1)) GTEST_SKIP() << "JVRC-1 not found: looked for " << kJvrc1;
  // A bent posture, each angle inside its joint's limits with room for the differences below.
  const std::map<std::string, double> posture = {
      {"R_HIP_P", -0.3}, {"WAIST_Y", 0.2}, {"L_SHOULDER_P", 0.4}, {"R_ELBOW_P", -0.5}, {"R_KNEE", 0.6}};
  auto args = [&](const std::string& moved, double delta) {
    std::ostringstream s;
    s.precision(17);
    s << kJvrc1;
    for (const auto& [joint, angle] : posture) s << " --q " << joint << "=" << angle + (joint == moved ? delta : 0.0);
    return s.str();
  };
  const nlohmann::json model = ModelJson(args("", 0.0));
  ASSERT_TRUE(model.contains("com_jacobian"));
  const std::string urdf = testing::ReadText(kJvrc1);
  const std::regex mass_element(R"re(<mass\s+value\s*=\s*"([^"]+)")re");
  double sum = 0;
  for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), mass_element); it != std::sregex_iterator(); ++it) {
    sum += std::stod((*it)[1].str());
  }
  EXPECT_NEAR(model["total_mass"].get<double>(), sum, 1e-9 * sum);
  const std::vector<std::string> joints = model["joints"].get<std::vector<std::string>>();
  // Truncation h²/6·|d³CoM/dq³| and rounding eps·|CoM|/h are both below 1e-10 m/rad at h = 1e-5.
  const double h = 1e-5;
  for (const auto& [joint, angle] : posture) {
    const auto at = std::find(joints.begin(), joints.end(), joint);
    ASSERT_NE(at, joints.end()) << joint;
    const auto j = static_cast<std::size_t>(at - joints.begin());
    const auto plus = ModelJson(args(joint, h));
    const auto minus = ModelJson(args(joint, -h));
    for (int r = 0; r < 3; ++r) {
      const double fd = (plus["com"][r].get<double>() - minus["com"][r].get<double>()) / (2 * h);
      EXPECT_NEAR(model["com_jacobian"][r][j].get<double>(), fd, 1e-9) << joint << " at " << angle << ", row " << r;
    }
  }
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
