// The Simbody humanoid plant against physics computed independently from the robot description:
// weights, ZMP, wrist wrenches, the paper's Fig. 4 shift, stiction, tipping.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/model/model_description.h"
#include "core/experiment/runner.h"
#include "core/sensing/host_sensing.h"
#include "core/model/kinematics.h"
#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::HasSubstr;

const std::string kJvrc1 = std::string(COUNTERPOISE_SOURCE_DIR) + "/../shared/models/jvrc1/jvrc1.urdf";

#define SKIP_WITHOUT_JVRC1()                                                                   \
  if (!std::filesystem::exists(kJvrc1)) GTEST_SKIP() << "JVRC-1 not found: looked for " << kJvrc1

std::string HumanoidYaml(const std::string& model, double duration, const std::string& plant_keys = "",
                         const std::string& controller = "type: hold_posture") {
  return "seed: 3\nduration: " + std::to_string(duration) +
         "\ncontrol_rate: 1000\n"
         "plant:\n  type: simbody_humanoid\n  simbody_humanoid:\n    model: " + model + "\n" + plant_keys +
         "controller: {" + controller + "}\nlog: {every: 10}\n";
}

struct RunResult {
  RunSummary summary;
  testing::CsvTable trace;
  nlohmann::json metrics;
};

RunResult RunYaml(const std::string& text) {
  const auto dir = testing::FreshDir("humanoid");
  testing::WriteText(dir / "exp.yaml", text);
  const ExperimentConfig config = LoadExperiment((dir / "exp.yaml").string(), {});
  RunResult run;
  run.summary = RunExperiment(config, {dir / "out", false, "", false});
  EXPECT_EQ(run.summary.status, "complete") << run.summary.message;
  run.trace = testing::ReadCsv(dir / "out/trace.csv");
  run.metrics = nlohmann::json::parse(testing::ReadText(dir / "out/metrics.json"));
  return run;
}

double FeetMass(const RobotModel& model) {
  double m = 0;
  for (const auto& foot : model.description.feet) m += CalcSubtreeMass(model.robot, model.robot.FindLink(foot.link));
  return m;
}

// Standing still holding m: the ankle sensors carry the weight above them, and the measured,
// foot-compensated ZMP lies under the true CoM.
void CheckStandingWeightAndZmp(const std::string& model_name, const std::string& model_path) {
  const RobotModel model = LoadRobotModel(model_path);
  const double m = 2.0;
  const RunResult run = RunYaml(HumanoidYaml(
      model_path, 3.0, "    payloads: [{time: 0.5, name: box, mass: 2.0, action: load, duration: 0.3}]\n"));
  ASSERT_EQ(run.summary.outcome, Outcome::kCompleted) << model_name << ": " << run.summary.message;
  const double g = 9.81;
  const double expected = (model.robot.TotalMass() - FeetMass(model) + m) * g;
  const double measured = run.trace.Mean("ankle_fz_sum", 2.5, 3.0);
  EXPECT_NEAR(measured, expected, 0.005 * expected)
      << model_name << ": ankle sensors sum to " << measured << " N, weight above them " << expected
      << " N, difference " << measured - expected;
  for (const char* axis : {"x", "y"}) {
    const double zmp = run.trace.Mean(std::string("zmp_") + axis, 2.5, 3.0);
    const double com = run.trace.Mean(std::string("true_com_") + axis, 2.5, 3.0);
    EXPECT_NEAR(zmp, com, 0.002) << model_name << ": measured ZMP " << axis << " " << zmp
                                 << " vs true CoM " << com << ", difference " << zmp - com;
  }
  EXPECT_NEAR(run.trace.Last("true_payload_mass"), m, 1e-12);
}

TEST(HumanoidPlant, StandingWeightAndZmpOnMahru) { CheckStandingWeightAndZmp("mahru", "mahru"); }

TEST(HumanoidPlant, StandingWeightAndZmpOnJvrc1) {
  SKIP_WITHOUT_JVRC1();
  CheckStandingWeightAndZmp("jvrc1", kJvrc1);
}

// The host's ZMP — the ankle F/T readings through the robot model at the measured joint angles and
// the floating-base estimate, no simulator pose in it — against the simulator's own, from the
// contact forces: with the noise off they agree to 0.1 mm in steady state, standing and holding a
// load. The base estimate itself lies where the simulator has the pelvis, horizontally to the same
// 0.1 mm, vertically but for the soles' sinking into the floor.
void CheckHostZmpAgainstTruth(const std::string& model_name, const std::string& model_path) {
  const std::string load = "    payloads: [{time: 0.5, name: box, mass: 2.0, action: load, duration: 0.3}]\n";
  for (const std::string& payloads : {std::string(), load}) {
    const std::string what = model_name + (payloads.empty() ? ", standing" : ", holding 2 kg");
    const RunResult run = RunYaml(HumanoidYaml(model_path, 3.0, payloads));
    ASSERT_EQ(run.summary.outcome, Outcome::kCompleted) << what << ": " << run.summary.message;
    double zmp_error = 0, base_error = 0, sink = 0, worst_t = 0;
    std::size_t rows = 0;
    for (std::size_t r = 0; r < run.trace.rows.size(); ++r) {
      const double t = run.trace.At(r, "t");
      if (t < 2.0) continue;  // settled: the load is in the basket since 0.8 s
      ++rows;
      const double e = std::hypot(run.trace.At(r, "zmp_x") - run.trace.At(r, "true_zmp_x"),
                                  run.trace.At(r, "zmp_y") - run.trace.At(r, "true_zmp_y"));
      if (e > zmp_error) {
        zmp_error = e;
        worst_t = t;
      }
      for (const char* axis : {"x", "y"}) {
        base_error = std::max(base_error, std::abs(run.trace.At(r, std::string("base_") + axis) -
                                                   run.trace.At(r, std::string("true_pelvis_") + axis)));
      }
      sink = std::max(sink, run.trace.At(r, "base_z") - run.trace.At(r, "true_pelvis_z"));
    }
    ASSERT_GT(rows, 50u) << what;
    EXPECT_LT(zmp_error, 1e-4) << what << ": host ZMP differs from the true ZMP by " << zmp_error * 1000
                               << " mm at t = " << worst_t << " s";
    EXPECT_LT(base_error, 1e-4) << what << ": base estimate differs horizontally from the true pelvis by "
                                << base_error * 1000 << " mm";
    // The host puts the soles on z = 0; the simulator's soles sink into the hard floor by the
    // contact's compression, well under a millimetre (HardFloor).
    EXPECT_GE(sink, 0.0) << what;
    EXPECT_LT(sink, 1e-3) << what << ": base estimate " << sink * 1000 << " mm above the true pelvis";
  }
}

TEST(HumanoidPlant, HostZmpMatchesTheTrueZmpOnMahru) { CheckHostZmpAgainstTruth("mahru", "mahru"); }

TEST(HumanoidPlant, HostZmpMatchesTheTrueZmpOnJvrc1) {
  SKIP_WITHOUT_JVRC1();
  CheckHostZmpAgainstTruth("jvrc1", kJvrc1);
}

// The floating-base estimate hands over to the other foot when the floor stops carrying the support
// foot (its ankle sensor then reads the hanging foot's own weight), anchored where the estimate
// puts that foot: the base does not move; loaded again, the old foot does not take over back.
TEST(HostSensing, ReanchorsWhenTheSupportFootChanges) {
  const auto dir = testing::FreshDir("support");
  testing::WriteText(dir / "exp.yaml", HumanoidYaml("mahru", 1.0));
  Components c = BuildComponents(LoadExperiment((dir / "exp.yaml").string(), {}));
  const RandomStreams random(1);
  auto sim = c.plant->AllocateState(RunContext{&random});
  ASSERT_TRUE(sim->AdvanceTo(0.5).ok());
  const SensorSnapshot raw = sim->Sense();
  HostSensing host(c.plant->info(), c.plant->robot_model());
  SensorSnapshot s = raw;
  host.Update(&s);
  const int first = s.base.support_foot;
  ASSERT_GE(first, 0);
  const BaseEstimate before = s.base;
  const RobotModel& model = *c.plant->robot_model();
  const int other = 1 - first;
  // Which F/T sensor each foot has, by its link.
  auto foot_sensor = [&](int foot) {
    const std::string& link = model.description.feet[foot].link;
    for (const auto& d : model.description.sensors) {
      if (d.link == link) {
        const auto& names = c.plant->info().force_torque_sensors;
        return static_cast<int>(std::find(names.begin(), names.end(), d.name) - names.begin());
      }
    }
    return -1;
  };
  const int lifted = foot_sensor(first), carrying = foot_sensor(other);
  ASSERT_GE(lifted, 0);
  ASSERT_GE(carrying, 0);
  // The lifted foot hangs from its sensor: m_f·g, in the sensor's axes (from the estimate's pose).
  const int foot_link = model.robot.FindLink(model.description.feet[first].link);
  const double m_f = CalcSubtreeMass(model.robot, foot_link);
  Pose base;
  base.rotation = before.rotation;
  base.translation = before.position;
  Eigen::Matrix3d R_WS = CalcLinkPoses(model.robot, raw.joints.q, base)[foot_link].rotation;
  for (const auto& d : model.description.sensors) {
    if (d.link == model.description.feet[first].link) R_WS = R_WS * Pose::FromXyzRpy(d.position, d.rpy).rotation;
  }
  SensorSnapshot step = raw;
  step.t += 0.001;
  step.force_torque[lifted].wrench.force = R_WS.transpose() * Eigen::Vector3d(0, 0, -m_f * 9.81);
  step.force_torque[lifted].wrench.torque.setZero();
  TakeRawReadings(SensorSnapshot(step), &s);
  host.Update(&s);
  EXPECT_EQ(s.base.support_foot, other);
  EXPECT_LT((s.base.position - before.position).norm(), 1e-12) << "the base moved at the hand-over";
  EXPECT_LT(host.foot_normal_forces()[first], 1.0) << "the lifted foot carries nothing";
  // Both feet loaded again: the new support foot stays.
  SensorSnapshot back = raw;
  back.t = step.t + 0.001;
  TakeRawReadings(std::move(back), &s);
  host.Update(&s);
  EXPECT_EQ(s.base.support_foot, other);
  EXPECT_LT((s.base.position - before.position).norm(), 1e-12);
}

// A static payload's wrist reading is m·g and r × m·g in the sensor frame, plus the known mass
// beyond the sensor (hand and basket), computed here from the robot description alone.
TEST(HumanoidPlant, WristReadingMatchesTheAnalyticWrench) {
  const RobotModel model = LoadRobotModel("mahru");
  const auto dir = testing::FreshDir("wrist");
  testing::WriteText(dir / "exp.yaml",
                     HumanoidYaml("mahru", 1.0,
                                  "    payloads: [{time: 0.2, name: box, mass: 1.5, action: load, "
                                  "duration: 0.5, position: [0.02, -0.01, 0.0]}]\n"));
  const ExperimentConfig config = LoadExperiment((dir / "exp.yaml").string(), {});
  Components c = BuildComponents(config);
  const RandomStreams random_streams(1);
  auto sim = c.plant->AllocateState(RunContext{&random_streams});
  ASSERT_TRUE(sim->AdvanceTo(3.0).ok());
  SensorSnapshot s = sim->Sense();
  HostSensing host(c.plant->info(), c.plant->robot_model());
  host.Update(&s);
  const GroundTruth truth = sim->Truth();
  ASSERT_EQ(s.wrists.size(), 1u);
  const WristSample& wrist = s.wrists.front();

  // The tool: every link beyond the wrist sensor, in sensor coordinates, from kinematics.
  const auto& robot = model.robot;
  const auto& sensor_desc = *std::find_if(model.description.sensors.begin(), model.description.sensors.end(),
                                          [&](const auto& d) { return d.name == model.description.payload_hands.front().sensor; });
  const int sensor_link = robot.FindLink(sensor_desc.link);
  const std::vector<Pose> poses = CalcLinkPoses(robot, s.joints.q);
  const Pose sensor = poses[sensor_link] * Pose::FromXyzRpy(sensor_desc.position, sensor_desc.rpy);
  double tool_mass = 0;
  Eigen::Vector3d tool_moment = Eigen::Vector3d::Zero();
  for (std::size_t l = 0; l < robot.links.size(); ++l) {
    if (!IsInSubtree(robot, sensor_link, static_cast<int>(l)) || !robot.links[l].inertial) continue;
    const auto& in = *robot.links[l].inertial;
    tool_mass += in.mass;
    tool_moment += in.mass * (sensor.Inverse() * (poses[l] * in.com));
  }
  const double m = 1.5;
  const Eigen::Vector3d g = wrist.gravity;
  const Eigen::Vector3d f_expected = (tool_mass + m) * g;
  const Eigen::Vector3d n_expected = (tool_moment + m * truth.hands.front().payload_com).cross(g);
  const Eigen::Vector3d f = wrist.wrench.force, n = wrist.wrench.torque;
  EXPECT_LT((f - f_expected).norm(), 0.005 * f_expected.norm())
      << "force " << f.transpose() << " expected " << f_expected.transpose();
  EXPECT_LT((n - n_expected).norm(), 0.005 * n_expected.norm())
      << "torque " << n.transpose() << " expected " << n_expected.transpose();
  EXPECT_NEAR(g.norm(), 9.81, 1e-9);
}

// The paper's Fig. 4 (no control): the CoM and ZMP drift toward the load by the static
// prediction m·d/(M+m) computed from the model's kinematics; the pelvis stays put.
TEST(HumanoidPlant, Fig4NoControlMatchesTheStaticPrediction) {
  const ExperimentConfig config =
      LoadExperiment(testing::SourcePath("experiments/paper/fig4_no_control.yaml"), {});
  const auto dir = testing::FreshDir("fig4");
  const RunSummary summary = RunExperiment(config, {dir / "out", false, "", false});
  ASSERT_EQ(summary.outcome, Outcome::kCompleted) << summary.message;
  const auto metrics = nlohmann::json::parse(testing::ReadText(dir / "out/metrics.json"));

  // The prediction, from the robot description alone: every object at its place in the basket.
  const RobotModel model = LoadRobotModel("mahru");
  const Eigen::VectorXd q = InitialPosture(model);
  const std::vector<Pose> poses = CalcLinkPoses(model.robot, q, CalcStandingRootPose(model, q));
  const Eigen::Vector3d com = CalcCenterOfMass(model.robot, q, CalcStandingRootPose(model, q));
  const Pose basket = poses[model.robot.FindLink(model.description.payload_hands.front().link)];
  const Eigen::Vector2d u(metrics["load_direction"][0].get<double>(), metrics["load_direction"][1].get<double>());
  const YAML::Node payloads = config.resolved["plant"]["simbody_humanoid"]["payloads"];
  double m = 0, moment = 0;
  for (const auto& e : payloads) {
    if (e["action"].as<std::string>() != "load") continue;
    const Eigen::Vector3d offset(e["position"][0].as<double>(), e["position"][1].as<double>(),
                                 e["position"][2].as<double>());
    const Eigen::Vector3d p = basket * (model.description.payload_hands.front().basket + offset);
    m += e["mass"].as<double>();
    moment += e["mass"].as<double>() * (p - com).head<2>().dot(u);
  }
  const double predicted = moment / (model.robot.TotalMass() + m);
  ASSERT_NEAR(m, 3.5, 1e-12);
  for (const char* name : {"com_shift_toward_load_plateau_m", "zmp_shift_toward_load_plateau_m"}) {
    const double shift = metrics[name].get<double>();
    EXPECT_GE(shift, 0.010) << name;
    EXPECT_LE(shift, 0.020) << name;
    EXPECT_NEAR(shift, predicted, 0.05 * predicted)
        << name << " " << shift << " vs static prediction " << predicted << ", difference " << shift - predicted;
  }
  EXPECT_LT(std::abs(metrics["pelvis_shift_toward_load_plateau_m"].get<double>()), 0.002);
  EXPECT_LT(metrics["zmp_return_error_m"].get<double>(), 0.001);
}

// Standing still, the soles settle within 0.5 s and then slide less than 1 mm in 30 s.
TEST(HumanoidPlant, FeetStickWhileStanding) {
  const RunResult run = RunYaml(HumanoidYaml("mahru", 30.5));
  ASSERT_EQ(run.summary.outcome, Outcome::kCompleted) << run.summary.message;
  std::size_t settled = 0;
  while (run.trace.At(settled, "t") < 0.5) ++settled;
  double slide = 0;
  for (const char* foot : {"left", "right"}) {
    const std::string x = std::string("true_foot_") + foot + "_x", y = std::string("true_foot_") + foot + "_y";
    for (std::size_t r = settled; r < run.trace.rows.size(); ++r) {
      slide = std::max(slide, std::hypot(run.trace.At(r, x) - run.trace.At(settled, x),
                                         run.trace.At(r, y) - run.trace.At(settled, y)));
    }
  }
  EXPECT_LT(slide, 0.001) << "the feet slid " << slide * 1000 << " mm between 0.5 s and 30.5 s";
}

TEST(HumanoidPlant, Jvrc1StandsForTenSeconds) {
  SKIP_WITHOUT_JVRC1();
  const RobotModel model = LoadRobotModel(kJvrc1);
  EXPECT_NEAR(model.robot.TotalMass(), 62.4, 0.1);
  const RunResult run = RunYaml(HumanoidYaml(kJvrc1, 10.0));
  EXPECT_EQ(run.summary.outcome, Outcome::kCompleted) << run.summary.message;
  EXPECT_EQ(run.metrics["outcome"], "completed");
}

// A sustained sideways push on the pelvis: the static tipping force is F* = M·g·e/h (e: the CoM's
// ground projection to the support edge, h: the CoM height), from the model's kinematics.
TEST(HumanoidPlant, TipsOverAboveTheStaticTippingForceOnly) {
  const RobotModel model = LoadRobotModel("mahru");
  const Eigen::VectorXd q = InitialPosture(model);
  const std::vector<Pose> poses = CalcLinkPoses(model.robot, q, CalcStandingRootPose(model, q));
  const Eigen::Vector3d com = CalcCenterOfMass(model.robot, q, CalcStandingRootPose(model, q));
  double edge = -1e9;  // the left-most sole point: the robot is pushed toward +y
  for (const auto& foot : model.description.feet) {
    const Pose& pose = poses[model.robot.FindLink(foot.link)];
    for (const auto& p : foot.sole_points) edge = std::max(edge, (pose * p).y());
  }
  const double e = edge - com.y(), h = com.z();
  const double f_star = model.robot.TotalMass() * 9.81 * e / h;
  auto push = [&](double factor) {
    return RunYaml(HumanoidYaml("mahru", 5.0,
                                "    push: {start: 0.5, duration: 10, ramp: 1.0, force: [0, " +
                                    std::to_string(factor * f_star) + ", 0]}\n"));
  };
  const RunResult weak = push(0.8);
  EXPECT_EQ(weak.summary.outcome, Outcome::kCompleted) << "0.8·F* = " << 0.8 * f_star << " N: " << weak.summary.message;
  const RunResult strong = push(1.2);
  EXPECT_EQ(strong.summary.outcome, Outcome::kFell) << "1.2·F* = " << 1.2 * f_star << " N";
  EXPECT_EQ(strong.metrics["outcome"], "fell");
}

TEST(HumanoidPlant, BadPayloadScheduleIsRefusedWithItsLocation) {
  const auto dir = testing::FreshDir("schedule");
  testing::WriteText(dir / "exp.yaml",
                     HumanoidYaml("mahru", 1.0, "    payloads: [{time: 0.5, name: box, action: unload}]\n"));
  try {
    LoadExperiment((dir / "exp.yaml").string(), {});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plant.simbody_humanoid.payloads: expected an unload of an object that is held"));
    EXPECT_THAT(e.what(), HasSubstr("exp.yaml:8:15"));
  }
}

TEST(HumanoidPlant, MissingModelIsBadInput) {
  const auto dir = testing::FreshDir("model");
  testing::WriteText(dir / "exp.yaml", HumanoidYaml("no_such_robot.urdf", 1.0));
  const ExperimentConfig config = LoadExperiment((dir / "exp.yaml").string(), {});
  EXPECT_THROW(BuildComponents(config), InputError);
}

// The hands in use and the hand a payload event names are checked when the plant is built, and
// the error names the key, the file, the line and the column as the config reader's do (or the
// --set that gave the value).
TEST(HumanoidPlant, PayloadHandsAreCheckedWhereTheyAreWritten) {
  const auto dir = testing::FreshDir("hands");
  auto error_of = [&](const std::string& plant_keys, const std::vector<std::string>& overrides = {}) {
    testing::WriteText(dir / "exp.yaml", HumanoidYaml("mahru", 0.1, plant_keys));
    try {
      BuildComponents(LoadExperiment((dir / "exp.yaml").string(), overrides));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("    hands: [wrist_right, wrist_left]\n"), "no error");
  EXPECT_THAT(error_of("    hands: [wrist_right, wrist_lft]\n"),
              ::testing::ContainsRegex("exp\\.yaml:8:26: plant\\.simbody_humanoid\\.hands\\[1\\]: expected a payload hand "
                                       "of the model \\(wrist_right, wrist_left\\), found 'wrist_lft'"));
  EXPECT_THAT(error_of("    payloads: [{time: 1, name: cup, action: load, hand: wrist_left}]\n"),
              ::testing::ContainsRegex("exp\\.yaml:8:[0-9]+: plant\\.simbody_humanoid\\.payloads\\[0\\]\\.hand: expected one of "
                                       "the hands in use \\(wrist_right\\), found 'wrist_left'"));
  EXPECT_THAT(error_of("    hands: [wrist_right, wrist_left]\n"
                       "    payloads: [{time: 1, name: cup, action: load, hand: wrist_left},\n"
                       "               {time: 2, name: cup, action: unload, hand: wrist_right}]\n"),
              HasSubstr("plant.simbody_humanoid.payloads[1].hand: expected 'wrist_left', the hand that holds 'cup', "
                        "found 'wrist_right'"));
  EXPECT_THAT(error_of("", {"plant.simbody_humanoid.hands=[wrist_lft]"}),
              HasSubstr("--set plant.simbody_humanoid.hands=[wrist_lft]: plant.simbody_humanoid.hands[0]: expected"));
}

// One hand, the default: the plant senses one wrist, and a second hand adds its own sample, tool
// and truth, in the order of `hands`.
TEST(HumanoidPlant, EachHandInUseHasItsWristSampleToolAndTruth) {
  const auto dir = testing::FreshDir("two_hands_plant");
  testing::WriteText(dir / "exp.yaml",
                     HumanoidYaml("mahru", 0.1, "    hands: [wrist_right, wrist_left]\n"
                                               "    payloads: [{time: 0, duration: 0, name: cup, mass: 0.8, "
                                               "action: load, hand: wrist_left}]\n"));
  Components c = BuildComponents(LoadExperiment((dir / "exp.yaml").string(), {}));
  const PlantInfo& info = c.plant->info();
  ASSERT_EQ(info.wrist_sensors, (std::vector<std::string>{"wrist_right", "wrist_left"}));
  ASSERT_EQ(info.wrist_tool_mass.size(), 2u);
  EXPECT_NEAR(info.wrist_tool_mass[0], 1.0, 1e-12) << "hand and basket";
  EXPECT_NEAR(info.wrist_tool_mass[1], 0.5, 1e-12) << "the left hand alone";
  ASSERT_EQ(info.payload_events.size(), 1u);
  EXPECT_EQ(info.payload_events[0].hand, 1);
  const RandomStreams random(1);
  auto sim = c.plant->AllocateState(RunContext{&random});
  ASSERT_TRUE(sim->AdvanceTo(0.05).ok());
  SensorSnapshot s = sim->Sense();
  EXPECT_TRUE(s.wrists.empty()) << "a plant reports raw readings; the wrist samples are the host's";
  HostSensing host(info, c.plant->robot_model());
  host.Update(&s);
  EXPECT_EQ(s.wrists.size(), 2u);
  const GroundTruth truth = sim->Truth();
  ASSERT_EQ(truth.hands.size(), 2u);
  EXPECT_EQ(truth.hands[0].payload_mass, 0.0);
  EXPECT_NEAR(truth.hands[1].payload_mass, 0.8, 1e-12);
  // The cup sits at the left hand's basket point, below the sensor.
  EXPECT_NEAR(truth.hands[1].payload_com.z(), -0.12, 1e-9) << truth.hands[1].payload_com.transpose();
}

}  // namespace
}  // namespace counterpoise

namespace counterpoise {
namespace {

// Two plants of the same run, one with `plant_keys` added: same seed, so they move alike.
struct PlantPair {
  Components plain, changed;
  std::unique_ptr<PlantSimulation> a, b;
  RandomStreams random{3};
};

std::unique_ptr<PlantPair> MakePlantPair(const std::string& plant_keys) {
  auto pair = std::make_unique<PlantPair>();
  const auto dir = testing::FreshDir("plant_pair");
  testing::WriteText(dir / "plain.yaml", HumanoidYaml("mahru", 1.0));
  testing::WriteText(dir / "changed.yaml", HumanoidYaml("mahru", 1.0, plant_keys));
  pair->plain = BuildComponents(LoadExperiment((dir / "plain.yaml").string(), {}));
  pair->changed = BuildComponents(LoadExperiment((dir / "changed.yaml").string(), {}));
  pair->a = pair->plain.plant->AllocateState(RunContext{&pair->random});
  pair->b = pair->changed.plant->AllocateState(RunContext{&pair->random});
  return pair;
}

// imu_tilt's bias rotates the IMU's orientation about the world's x and then y axis by exactly the
// bias; its white noise has the configured standard deviation about each axis.
TEST(HumanoidSensors, ImuTiltBiasAndNoise) {
  const double bias = 0.004;
  auto biased = MakePlantPair("    noise: {imu_tilt: {bias: 0.004}}\n");
  ASSERT_TRUE(biased->a->AdvanceTo(0.01).ok());
  ASSERT_TRUE(biased->b->AdvanceTo(0.01).ok());
  const Eigen::Quaterniond truth = biased->a->Sense().imu.orientation;
  const Eigen::Quaterniond tilted = biased->b->Sense().imu.orientation;
  const Eigen::Quaterniond expected = Eigen::AngleAxisd(bias, Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(bias, Eigen::Vector3d::UnitY()) * truth;
  EXPECT_LT(expected.angularDistance(tilted), 1e-12) << "tilt off by " << expected.angularDistance(tilted) << " rad";

  const double white = 0.002;
  auto noisy = MakePlantPair("    noise: {imu_tilt: {white: 0.002}}\n");
  const int n = 400;
  double sum_x = 0.0, sum_xx = 0.0;
  for (int k = 1; k <= n; ++k) {
    ASSERT_TRUE(noisy->a->AdvanceTo(k * 1e-3).ok());
    ASSERT_TRUE(noisy->b->AdvanceTo(k * 1e-3).ok());
    const Eigen::Matrix3d error =
        noisy->b->Sense().imu.orientation.toRotationMatrix() * noisy->a->Sense().imu.orientation.toRotationMatrix().transpose();
    const double about_x = std::atan2(error(2, 1), error(2, 2));  // Rx·Ry: the x angle from row 2
    sum_x += about_x;
    sum_xx += about_x * about_x;
  }
  const double mean = sum_x / n, sd = std::sqrt(sum_xx / n - mean * mean);
  // 400 samples: the standard deviation's own relative spread is about 1/√(2n) = 3.5 %.
  EXPECT_NEAR(sd, white, 0.15 * white) << "tilt noise about x: sd " << sd << " rad for " << white;
  EXPECT_NEAR(mean, 0.0, 5 * white / std::sqrt(n)) << "tilt noise about x: mean " << mean << " rad";
}

// With latency_ticks = 3 the host gets, at each read, what was measured three reads before (the
// first reading until there are three), at the time of the read; F/T stamps keep the time of
// measurement.
TEST(HumanoidSensors, LatencyDeliversTheReadingOfTicksAgo) {
  auto pair = MakePlantPair("    latency_ticks: 3\n");
  std::vector<SensorSnapshot> undelayed;
  for (int k = 0; k <= 20; ++k) {
    ASSERT_TRUE(pair->a->AdvanceTo(k * 1e-3).ok());
    ASSERT_TRUE(pair->b->AdvanceTo(k * 1e-3).ok());
    undelayed.push_back(pair->a->Sense());
    const SensorSnapshot late = pair->b->Sense();
    const SensorSnapshot& measured = undelayed[std::max(0, k - 3)];
    EXPECT_EQ(late.t, undelayed.back().t) << "read " << k;
    EXPECT_EQ(late.joints.q, measured.joints.q) << "read " << k;
    EXPECT_EQ(late.imu.specific_force, measured.imu.specific_force) << "read " << k;
    ASSERT_EQ(late.force_torque.size(), measured.force_torque.size());
    EXPECT_EQ(late.force_torque[0].wrench.force, measured.force_torque[0].wrench.force) << "read " << k;
    EXPECT_EQ(late.force_torque[0].stamp, measured.force_torque[0].stamp) << "read " << k;
  }
  EXPECT_NE(undelayed[20].joints.q, undelayed[17].joints.q) << "the joints moved: the test can tell readings apart";
}

}  // namespace
}  // namespace counterpoise
