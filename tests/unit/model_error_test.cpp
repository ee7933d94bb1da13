// The experiment's model_error: the robot's belief (the model the estimators, the controller and
// the host's sensing see) is the plant's model with an error drawn from the seed; the plant keeps
// the true model.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include "core/experiment/runner.h"
#include "core/model/kinematics.h"
#include "test_util.h"

namespace counterpoise {
namespace {

const char* kStanding = "experiments/ablation/standing.yaml";
const std::vector<std::string> kError = {"model_error.link_mass=0.1", "model_error.link_com=0.01",
                                         "model_error.tool_mass=0.1"};

ExperimentConfig Load(std::vector<std::string> overrides) {
  return LoadExperiment(testing::SourcePath(kStanding), overrides);
}

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(ModelError, ThePlantKeepsTheTrueModelAndTheBeliefHasTheDrawnError) {
  const Components c = BuildComponents(Load(kError));
  const RobotModel truth = LoadRobotModel("mahru");
  ASSERT_NE(c.belief_model, nullptr);
  const RobotDescription& plant = c.plant->robot_model()->robot;
  const RobotDescription& belief = c.robot_model()->robot;
  ASSERT_EQ(plant.links.size(), truth.robot.links.size());
  const ModelPerturbation& p = c.model_perturbation;
  int changed = 0;
  for (std::size_t i = 0; i < plant.links.size(); ++i) {
    const auto& t = truth.robot.links[i].inertial;
    const auto& pl = plant.links[i].inertial;
    const auto& b = belief.links[i].inertial;
    ASSERT_EQ(t.has_value(), pl.has_value());
    if (!t) continue;
    EXPECT_EQ(pl->mass, t->mass) << "the plant's " << plant.links[i].name << " changed";
    EXPECT_EQ(pl->com, t->com) << "the plant's " << plant.links[i].name << " changed";
    EXPECT_EQ(b->mass, t->mass * p.link_mass_factor[i]) << belief.links[i].name;
    EXPECT_EQ(b->com, t->com + p.link_com_offset[i]) << belief.links[i].name;
    changed += p.link_mass_factor[i] != 1.0 && p.link_com_offset[i].norm() > 0;
  }
  EXPECT_GT(changed, 10) << "links with a drawn error";
  ASSERT_EQ(p.tool_mass_factor.size(), c.plant->info().wrist_tool_mass.size());
  for (std::size_t w = 0; w < p.tool_mass_factor.size(); ++w) {
    EXPECT_NE(p.tool_mass_factor[w], 1.0);
    EXPECT_EQ(c.robot_info().wrist_tool_mass[w], c.plant->info().wrist_tool_mass[w] * p.tool_mass_factor[w]);
  }

  // The belief's CoM, summed here link by link from the true model's poses and the draws.
  const Eigen::VectorXd q = c.plant->info().initial_q;
  const std::vector<Pose> poses = CalcLinkPoses(plant, q);
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < plant.links.size(); ++i) {
    if (!plant.links[i].inertial) continue;
    const double m = plant.links[i].inertial->mass * p.link_mass_factor[i];
    moment += m * (poses[i] * (plant.links[i].inertial->com + p.link_com_offset[i]));
    mass += m;
  }
  const Eigen::Vector3d expected = moment / mass;
  const Eigen::Vector3d found = CalcCenterOfMass(belief, q);
  EXPECT_LT((found - expected).norm(), 1e-12) << "belief CoM " << found.transpose() << ", summed "
                                               << expected.transpose();
  EXPECT_GT((found - CalcCenterOfMass(plant, q)).norm(), 1e-4) << "the error moves the model CoM";
}

TEST(ModelError, TheSameSeedDrawsTheSamePerturbationAndAnotherSeedAnother) {
  const Components a = BuildComponents(Load(kError));
  const Components b = BuildComponents(Load(kError));
  const Components other = BuildComponents(Load(With(kError, {"seed=2"})));
  EXPECT_EQ(a.model_perturbation.link_mass_factor, b.model_perturbation.link_mass_factor);
  EXPECT_EQ(a.model_perturbation.link_com_offset, b.model_perturbation.link_com_offset);
  EXPECT_EQ(a.model_perturbation.tool_mass_factor, b.model_perturbation.tool_mass_factor);
  EXPECT_NE(a.model_perturbation.link_mass_factor, other.model_perturbation.link_mass_factor);
  // Each error has its own stream: the CoM offsets do not depend on the mass error.
  const Components com_only = BuildComponents(Load({"model_error.link_com=0.01"}));
  EXPECT_EQ(a.model_perturbation.link_com_offset, com_only.model_perturbation.link_com_offset);
}

// The controller's model CoM at the first tick moves by what the belief predicts at the same
// encoder readings (the base estimate needs no masses, so it is the same in both runs); the
// manifest records the draw.
TEST(ModelError, TheControllerSeesTheBeliefAndTheManifestRecordsTheDraw) {
  const std::vector<std::string> shortly = {"duration=0.05", "log.every=1"};
  const auto dir = testing::FreshDir("model_error");
  const ExperimentConfig with = Load(With(kError, shortly));
  ASSERT_EQ(RunExperiment(with, {dir / "with", false, "", false}).outcome, Outcome::kCompleted);
  ASSERT_EQ(RunExperiment(Load(shortly), {dir / "without", false, "", false}).outcome, Outcome::kCompleted);
  const testing::CsvTable a = testing::ReadCsv(dir / "with/trace.csv");
  const testing::CsvTable b = testing::ReadCsv(dir / "without/trace.csv");
  Eigen::Vector3d shift;
  int k = 0;
  for (const char* axis : {"ctrl_com_x", "ctrl_com_y", "ctrl_com_z"}) {
    shift[k++] = a.rows[0][a.Column(axis)] - b.rows[0][b.Column(axis)];
  }
  const Components c = BuildComponents(with);
  Eigen::VectorXd q(c.plant->info().joint_names.size());
  for (int j = 0; j < q.size(); ++j) q[j] = a.rows[0][a.Column("q_" + c.plant->info().joint_names[j])];
  const double predicted =
      (CalcCenterOfMass(c.robot_model()->robot, q) - CalcCenterOfMass(c.plant->robot_model()->robot, q)).norm();
  EXPECT_NEAR(shift.norm(), predicted, 1e-9) << "the controller's model CoM moved by " << shift.norm()
                                             << " m, the belief predicts " << predicted << " m";

  const auto manifest = nlohmann::json::parse(testing::ReadText(dir / "with/manifest.json"));
  const ModelPerturbation& p = c.model_perturbation;
  for (std::size_t i = 0; i < p.links.size(); ++i) {
    EXPECT_EQ(manifest["model_error"]["link_mass_factor"][p.links[i]].get<double>(), p.link_mass_factor[i]);
    EXPECT_EQ(manifest["model_error"]["link_com_offset_m"][p.links[i]][2].get<double>(), p.link_com_offset[i].z());
  }
  EXPECT_EQ(manifest["model_error"]["tool_mass_factor"]["wrist_right"].get<double>(), p.tool_mass_factor[0]);
  EXPECT_FALSE(nlohmann::json::parse(testing::ReadText(dir / "without/manifest.json")).contains("model_error"));
}

TEST(ModelError, AZeroModelErrorIsBitIdenticalToNone) {
  const std::vector<std::string> shortly = {"duration=0.3"};
  const auto dir = testing::FreshDir("model_error_zero");
  const ExperimentConfig zero =
      Load(With(shortly, {"model_error.link_mass=0", "model_error.link_com=0", "model_error.tool_mass=0"}));
  EXPECT_EQ(BuildComponents(zero).belief_model, nullptr);
  ASSERT_EQ(RunExperiment(zero, {dir / "zero", false, "", false}).outcome, Outcome::kCompleted);
  ASSERT_EQ(RunExperiment(Load(shortly), {dir / "none", false, "", false}).outcome, Outcome::kCompleted);
  for (const char* file : {"trace.csv", "metrics.json", "config.resolved.yaml", "wrist_right.csv"}) {
    EXPECT_EQ(testing::ReadText(dir / "zero" / file), testing::ReadText(dir / "none" / file)) << file;
  }
}

TEST(ModelError, APlantWithoutARobotModelIsRefused) {
  const auto dir = testing::FreshDir("model_error_pendulum");
  testing::WriteText(dir / "exp.yaml", testing::PendulumYaml(0.1));
  try {
    BuildComponents(LoadExperiment((dir / "exp.yaml").string(), {"model_error.link_mass=0.1"}));
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model_error: expected a plant with a robot model"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace counterpoise
