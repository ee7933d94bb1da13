// Experiment files: component sections, overrides, and the resolved config.
#include "core/experiment/experiment.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

std::string LoadError(const std::string& text, const std::vector<std::string>& overrides = {}) {
  const auto dir = testing::FreshDir("cfg");
  testing::WriteText(dir / "exp.yaml", text);
  try {
    LoadExperiment((dir / "exp.yaml").string(), overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Experiment, TheExampleLoadsAndResolvesEveryDefault) {
  const ExperimentConfig c =
      LoadExperiment(testing::SourcePath("experiments/examples/pendulum.yaml"), {});
  EXPECT_EQ(c.plant.type, "pendulum");
  EXPECT_EQ(c.controller.type, "hold_posture");
  EXPECT_EQ(c.seed, 1u);
  // Defaults the file does not state are in the resolved config.
  EXPECT_TRUE(c.resolved["plant"]["pendulum"]["contact"]["stiffness"].IsDefined());
  EXPECT_EQ(c.resolved["estimator"]["type"].as<std::string>(), "none");
  EXPECT_EQ(c.resolved["log"]["every"].as<int>(), 10);
  // The resolved config reads back to the same resolved config.
  const auto dir = testing::FreshDir("resolved");
  testing::WriteText(dir / "r.yaml", EmitYaml(c.resolved));
  const ExperimentConfig again = LoadExperiment((dir / "r.yaml").string(), {});
  EXPECT_EQ(EmitYaml(again.resolved), EmitYaml(c.resolved));
}

TEST(Experiment, MisspelledKeyInATypeSection) {
  const std::string text = testing::PendulumYaml() + "log: {every: 1}\n";
  std::string bad = text;
  bad.replace(bad.find("load_cell_noise"), 15, "load_cel_noise");
  EXPECT_THAT(LoadError(bad), ContainsRegex(R"(exp\.yaml:6:14: unknown key 'plant\.pendulum\.load_cel_noise')"));
}

TEST(Experiment, UnknownSubsectionNamesTheRegisteredTypes) {
  EXPECT_THAT(LoadError(testing::PendulumYaml() + "estimator: {type: none, statc_wrench: {}}\n"),
              ContainsRegex(R"(unknown key 'estimator\.statc_wrench': expected 'type' or the section of a registered estimator type \(.*none)"));
}

TEST(Experiment, UnknownTypeAndMissingSections) {
  std::string bad = testing::PendulumYaml();
  bad.replace(bad.find("type: hold_posture"), 18, "type: hold_postur");
  EXPECT_THAT(LoadError(bad), ContainsRegex(R"(exp\.yaml:8:9: controller\.type: expected one of: .*hold_posture.*, found 'hold_postur')"));
  EXPECT_THAT(LoadError("duration: 1\nplant: {type: pendulum}\n"),
              HasSubstr("missing required key 'controller'"));
  EXPECT_THAT(LoadError("duration: 1\nplant: {}\ncontroller: {type: hold_posture}\n"),
              HasSubstr("missing required key 'plant.type'"));
}

TEST(Experiment, TopLevelTypesAndRanges) {
  EXPECT_THAT(LoadError(testing::PendulumYaml() + "durations: 3\n"),
              ContainsRegex(R"(exp\.yaml:9:1: unknown key 'durations')"));
  std::string bad = testing::PendulumYaml();
  bad.replace(bad.find("control_rate: 500"), 17, "control_rate: -5");
  EXPECT_THAT(LoadError(bad), ContainsRegex(R"(exp\.yaml:3:15: control_rate: expected a number > 0\.0.*found '-5')"));
  bad = testing::PendulumYaml();
  bad.replace(bad.find("seed: 7"), 7, "seed: -1");
  EXPECT_THAT(LoadError(bad), HasSubstr("seed: expected a non-negative integer, found '-1'"));
}

// `--set` addresses list items as a sweep does: one key path syntax, one implementation.
TEST(Experiment, OverridesReachIntoListItemsAsInASweep) {
  const auto dir = testing::FreshDir("cfg");
  testing::WriteText(dir / "exp.yaml", R"(plant:
  type: simbody_humanoid
  simbody_humanoid:
    payloads: [{time: 1.0, name: object, mass: 2.0, action: load, duration: 0}]
controller: {type: hold_posture}
)");
  const ExperimentConfig c =
      LoadExperiment((dir / "exp.yaml").string(), {"plant.simbody_humanoid.payloads[0].mass=0.7"});
  const YAML::Node payload = c.resolved["plant"]["simbody_humanoid"]["payloads"][0];
  EXPECT_DOUBLE_EQ(payload["mass"].as<double>(), 0.7);
  EXPECT_EQ(payload["name"].as<std::string>(), "object");
  try {
    LoadExperiment((dir / "exp.yaml").string(), {"plant.simbody_humanoid.payloads[3].mass=0.7"});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--set plant.simbody_humanoid.payloads[3].mass=0.7: "
                                    "'plant.simbody_humanoid.payloads' has 1 items, so no item [3]"));
  }
  EXPECT_THAT(LoadError("plant: {type: pendulum}\ncontroller: {type: hold_posture}\n", {"plant.pendulum[x].kp=1"}),
              HasSubstr("--set plant.pendulum[x].kp=1: expected a dotted key path such as estimator.type or "
                        "plant.simbody_humanoid.payloads[0].mass, found 'pendulum[x]' in it"));
}

TEST(Experiment, OverridesSwitchTypesAndAreLocated) {
  const auto dir = testing::FreshDir("ovr");
  testing::WriteText(dir / "exp.yaml", testing::PendulumYaml());
  const ExperimentConfig c = LoadExperiment((dir / "exp.yaml").string(),
                                            {"plant.pendulum.kp=1234", "seed=99", "log.every=5"});
  EXPECT_EQ(c.seed, 99u);
  EXPECT_EQ(c.resolved["plant"]["pendulum"]["kp"].as<double>(), 1234.0);
  EXPECT_THAT(LoadError(testing::PendulumYaml(), {"plant.pendulum.kp=stiff"}),
              HasSubstr("--set plant.pendulum.kp=stiff: plant.pendulum.kp: expected a number, found 'stiff'"));
  EXPECT_THAT(LoadError(testing::PendulumYaml(), {"estimator.type=nonexistent"}),
              HasSubstr("--set estimator.type=nonexistent: estimator.type: expected one of:"));
}

TEST(Experiment, PluginsAreLoadedFromTheConfigRelativeToIt) {
  const auto dir = testing::FreshDir("plugins");
  std::filesystem::copy_file(std::string(COUNTERPOISE_TEST_PLUGIN_DIR) + "/not_a_plugin.so",
                             dir / "not_a_plugin.so");
  const std::string text = "plugins: [not_a_plugin.so]\n" + testing::PendulumYaml();
  testing::WriteText(dir / "exp.yaml", text);
  try {
    LoadExperiment((dir / "exp.yaml").string(), {});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ContainsRegex(R"(exp\.yaml:1:11: plugins\[0\]: plugin .*not_a_plugin\.so refused: it is not a Counterpoise plugin)"));
  }
}

}  // namespace
}  // namespace counterpoise
