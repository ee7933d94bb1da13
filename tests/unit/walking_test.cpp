// Walking on the Simbody plant: the straight-walking experiment takes its ten steps, lands each
// foot within 1 cm of where the pattern planned it and keeps its ZMP 1 cm inside the support
// polygon (the metrics, tests/unit/metrics_test.cpp).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "core/experiment/runner.h"
#include "test_util.h"

namespace counterpoise {
namespace {

TEST(Walking, MahruWalksTenStepsOfFifteenCentimetresWhereThePatternPutsThem) {
  const ExperimentConfig config = LoadExperiment(testing::SourcePath("experiments/walking/straight.yaml"), {});
  const auto dir = testing::FreshDir("walking_straight");
  const RunSummary summary = RunExperiment(config, {dir / "out", false, "", false});
  ASSERT_EQ(summary.outcome, Outcome::kCompleted) << summary.message;
  const testing::CsvTable trace = testing::ReadCsv(dir / "out/trace.csv");
  EXPECT_EQ(trace.Last("ctrl_step"), 10);
  const nlohmann::json metrics = nlohmann::json::parse(testing::ReadText(dir / "out/metrics.json"));
  EXPECT_EQ(metrics.at("steps_completed").get<int>(), 10);
  EXPECT_LT(metrics.at("footstep_error_max_m").get<double>(), 0.01);

  // The record the plots draw: the same steps and the same margin as the metrics.
  const testing::CsvTable steps = testing::ReadCsv(dir / "out/footsteps.csv");
  ASSERT_EQ(steps.rows.size(), 10u);
  double error = 0.0;
  for (std::size_t i = 0; i < steps.rows.size(); ++i) {
    EXPECT_EQ(steps.At(i, "completed"), 1) << "step " << i + 1;
    error = std::max(error, std::hypot(steps.At(i, "landed_x") - steps.At(i, "planned_x"),
                                       steps.At(i, "landed_y") - steps.At(i, "planned_y")));
  }
  EXPECT_NEAR(error, metrics.at("footstep_error_max_m").get<double>(), 1e-6);
  const testing::CsvTable walk = testing::ReadCsv(dir / "out/walking.csv");
  double margin = INFINITY;
  for (std::size_t i = 0; i < walk.rows.size(); ++i) {
    if (walk.At(i, "t") >= 1.0 && std::isfinite(walk.At(i, "zmp_margin"))) margin = std::min(margin, walk.At(i, "zmp_margin"));
  }
  EXPECT_NEAR(margin, metrics.at("zmp_margin_min_m").get<double>(), 1e-6);
  EXPECT_GE(margin, 0.01);  // the acceptance's margin

  const auto plot = testing::RunCommand(std::string(COUNTERPOISE_CLI) + " plot " + (dir / "out").string() + " --dpi 50");
  if (plot.exit_code == 0) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out/plot_walking.png")) << plot.output;
  } else {
    EXPECT_NE(plot.output.find("matplotlib"), std::string::npos) << plot.output;  // only without it
  }
}

// JVRC-1, whose URDF is not shipped (plants/models/jvrc1.yaml), takes the same ten steps with the
// same controller (docs/walking.md), its feet within the 1 cm of the acceptance and its ZMP 1 cm
// inside the support polygon throughout.
TEST(Walking, Jvrc1WalksTenStepsOfFifteenCentimetresWhereThePatternPutsThem) {
  const std::string jvrc1 = std::string(COUNTERPOISE_SOURCE_DIR) + "/../shared/models/jvrc1/jvrc1.urdf";
  if (!std::filesystem::exists(jvrc1)) GTEST_SKIP() << "JVRC-1 not found: looked for " << jvrc1;
  const ExperimentConfig config =
      LoadExperiment(testing::SourcePath("experiments/walking/straight.yaml"),
                     {"plant.simbody_humanoid.model=" + jvrc1});
  const auto dir = testing::FreshDir("walking_jvrc1");
  const RunSummary summary = RunExperiment(config, {dir / "out", false, "", false});
  ASSERT_EQ(summary.outcome, Outcome::kCompleted) << summary.message;
  const nlohmann::json metrics = nlohmann::json::parse(testing::ReadText(dir / "out/metrics.json"));
  EXPECT_EQ(metrics.at("steps_completed").get<int>(), 10);
  EXPECT_LT(metrics.at("footstep_error_max_m").get<double>(), 0.01);
  EXPECT_GE(metrics.at("zmp_margin_min_m").get<double>(), 0.01) << "the acceptance's margin";
}

}  // namespace
}  // namespace counterpoise
