// Model descriptions: the built-in models load and have the figures docs/model.md states (mass,
// height, the static CoM shift of a 3.5 kg payload), and every cross-check against the URDF fails
// with the description file, the key path and the bad name.
#include "core/model/model_description.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "core/framework/errors.h"
#include "core/model/kinematics.h"
#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

namespace fs = std::filesystem;

const char kJvrc1Urdf[] = COUNTERPOISE_SOURCE_DIR "/../shared/models/jvrc1/jvrc1.urdf";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string MahruYaml() { return testing::ReadText(testing::SourcePath("plants/models/mahru.yaml")); }
std::string MahruUrdf() { return testing::ReadText(testing::SourcePath("plants/models/mahru.urdf")); }

// Loads a modified copy of mahru.yaml (beside a copy of mahru.urdf) and returns the error.
std::string ErrorOfMahru(const std::string& yaml, const std::string& urdf = MahruUrdf()) {
  const fs::path dir = testing::FreshDir("model");
  testing::WriteText(dir / "mahru.yaml", yaml);
  testing::WriteText(dir / "mahru.urdf", urdf);
  try {
    LoadRobotModel((dir / "mahru.yaml").string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// The signed distance of `p` inside the convex hull of `points` (negative outside) [m].
double DistanceInsideHull(std::vector<Eigen::Vector2d> points, const Eigen::Vector2d& p) {
  std::sort(points.begin(), points.end(),
            [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);  // counter-clockwise
  double inside = 1e9;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d a = hull[i], b = hull[(i + 1) % hull.size()];
    inside = std::min(inside, cross(a, b, p) / (b - a).norm());
  }
  return inside;
}

// A standing model in its initial posture: link poses with the soles on the floor.
struct Standing {
  Eigen::VectorXd q;
  std::vector<Pose> poses;
  Eigen::Vector3d com;
  std::vector<Eigen::Vector2d> sole_points;  // world xy
  double lowest_sole_z = 1e9;
};

Standing Stand(const RobotModel& model) {
  Standing s;
  s.q = InitialPosture(model);
  s.poses = CalcLinkPoses(model.robot, s.q, CalcStandingRootPose(model, s.q));
  s.com = CalcCenterOfMass(model.robot, s.q, CalcStandingRootPose(model, s.q));
  for (const auto& foot : model.description.feet) {
    const Pose& pose = s.poses[model.robot.FindLink(foot.link)];
    for (const auto& p : foot.sole_points) {
      const Eigen::Vector3d w = pose * p;
      s.sole_points.emplace_back(w.x(), w.y());
      s.lowest_sole_z = std::min(s.lowest_sole_z, w.z());
    }
  }
  return s;
}

// The whole-body CoM with a point payload added at the basket, computed through the tree: the
// payload becomes a link welded to the payload link.
Eigen::Vector3d ComWithPayload(const RobotModel& model, const Eigen::VectorXd& q, const Pose& root, double mass) {
  RobotDescription augmented = model.robot;
  const int holder = augmented.FindLink(model.description.payload_hands.front().link);
  LinkDescription payload;
  payload.name = "payload";
  payload.inertial = LinkInertial{mass, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 1e-6};
  payload.parent_joint = static_cast<int>(augmented.joints.size());
  JointDescription weld;
  weld.name = "payload_weld";
  weld.parent_link = holder;
  weld.child_link = static_cast<int>(augmented.links.size());
  weld.origin.translation = model.description.payload_hands.front().basket;
  augmented.links.push_back(payload);
  augmented.links[holder].child_joints.push_back(payload.parent_joint);
  augmented.joints.push_back(weld);
  return CalcCenterOfMass(augmented, q, root);
}

TEST(ModelDescription, GlobMatchesStarsAndQuestionMarks) {
  EXPECT_TRUE(MatchesGlob("*_knee", "l_knee"));
  EXPECT_TRUE(MatchesGlob("?_HIP_*", "R_HIP_P"));
  EXPECT_TRUE(MatchesGlob("*", ""));
  EXPECT_TRUE(MatchesGlob("a*b*c", "aXXbYbZc"));
  EXPECT_TRUE(MatchesGlob("waist_yaw", "waist_yaw"));
  EXPECT_FALSE(MatchesGlob("?_HIP_*", "RR_HIP_P"));
  EXPECT_FALSE(MatchesGlob("*_knee", "l_knee_motor"));
  EXPECT_FALSE(MatchesGlob("a*b*c", "aXXbYbZ"));
  EXPECT_FALSE(MatchesGlob("", "x"));
}

TEST(ModelDescription, MahruLoadsByNameWithItsFigures) {
  const RobotModel model = LoadRobotModel("mahru");
  const RobotDescription& robot = model.robot;
  EXPECT_EQ(fs::path(model.description_file), fs::path(BuiltinModelDir()) / "mahru.yaml");
  EXPECT_EQ(robot.name, "mahru");
  EXPECT_EQ(robot.links[robot.root_link].name, "pelvis");
  EXPECT_EQ(robot.actuated.size(), 27u) << "6 per leg, 1 waist, 2 neck, 6 per arm";
  const double mass = robot.TotalMass();
  EXPECT_GE(mass, 60.0);
  EXPECT_LE(mass, 67.0);

  // Height: the crown above the soles, standing straight.
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.actuated.size()));
  const std::vector<Pose> straight = CalcLinkPoses(robot, zero, CalcStandingRootPose(model, zero));
  const double height = straight[robot.FindLink("head_top")].translation.z();
  EXPECT_NEAR(height, 1.5, 0.05);

  const Standing s = Stand(model);
  EXPECT_NEAR(s.lowest_sole_z, 0.0, 1e-12);
  // Pelvis upright (it is the root) and soles flat in the bent-knee posture.
  for (const char* foot : {"l_foot", "r_foot"}) {
    EXPECT_TRUE(s.poses[robot.FindLink(foot)].rotation.isApprox(Eigen::Matrix3d::Identity(), 1e-12)) << foot;
  }
  const double feet_apart =
      s.poses[robot.FindLink("l_foot")].translation.y() - s.poses[robot.FindLink("r_foot")].translation.y();
  EXPECT_GE(feet_apart, 0.18);
  EXPECT_LE(feet_apart, 0.22);
  EXPECT_GT(DistanceInsideHull(s.sole_points, s.com.head<2>()), 0.05);

  std::cout << "mahru: total mass " << mass << " kg, height " << height << " m, initial pelvis height "
            << s.poses[robot.root_link].translation.z() << " m, CoM in the initial posture ("
            << s.com.transpose() << ") m (root above x = y = 0, soles at z = 0), feet " << feet_apart
            << " m apart\n";
}

TEST(ModelDescription, MahruBasketShiftsTheCoMAsInThePaper) {
  // Fig. 4 of the paper: 3.5 kg in the basket moves the CoM about 1.5 cm, without control.
  const RobotModel model = LoadRobotModel("mahru");
  const Standing s = Stand(model);
  const int basket = model.robot.FindLink(model.description.payload_hands.front().link);
  const Eigen::Vector3d payload = s.poses[basket] * model.description.payload_hands.front().basket;
  const double m = 3.5, mass = model.robot.TotalMass();

  // Two ways: the lever rule, and the CoM of the tree with the payload welded into it.
  const Eigen::Vector3d lever_rule = m * (payload - s.com) / (mass + m);
  const Eigen::Vector3d through_tree =
      ComWithPayload(model, s.q, s.poses[model.robot.root_link], m) - s.com;
  EXPECT_TRUE(lever_rule.isApprox(through_tree, 1e-9)) << lever_rule.transpose() << " vs " << through_tree.transpose();

  const double shift = lever_rule.head<2>().norm();
  EXPECT_GE(shift, 0.013);
  EXPECT_LE(shift, 0.017);
  EXPECT_LT(lever_rule.y(), -0.9 * shift) << "the basket is on the right (-y): the shift is mostly sideways";
  const Eigen::Vector3d com_loaded = s.com + lever_rule;
  EXPECT_GT(DistanceInsideHull(s.sole_points, com_loaded.head<2>()), 0.05) << "well inside the support polygon";

  std::cout << "mahru: payload point (" << payload.transpose() << ") m, horizontal distance to the CoM "
            << (payload - s.com).head<2>().norm() << " m; 3.5 kg shifts the CoM by (" << 100 * lever_rule.x()
            << ", " << 100 * lever_rule.y() << ") cm, " << 100 * shift << " cm horizontally\n";
}

TEST(ModelDescription, MahruSensorsSectionsAndServos) {
  const RobotModel model = LoadRobotModel("mahru");
  const RobotDescription& robot = model.robot;
  const ModelDescription& d = model.description;
  ASSERT_EQ(d.sensors.size(), 4u);
  const auto sensor_link = [&](const std::string& name) {
    for (const auto& s : d.sensors) {
      if (s.name == name) return robot.FindLink(s.link);
    }
    return -1;
  };
  EXPECT_EQ(sensor_link("ankle_left"), robot.FindLink("l_foot"));
  EXPECT_EQ(sensor_link("ankle_right"), robot.FindLink("r_foot"));
  EXPECT_EQ(sensor_link("wrist_left"), robot.FindLink("l_hand"));
  const int wrist_right = sensor_link("wrist_right");
  EXPECT_EQ(wrist_right, robot.FindLink("r_hand"));
  // The wrist sensor feels the hand and the basket, and nothing else.
  EXPECT_TRUE(IsInSubtree(robot, wrist_right, robot.FindLink("basket")));
  EXPECT_NEAR(CalcSubtreeMass(robot, wrist_right), 1.0, 1e-12) << "hand 0.5 kg + basket 0.5 kg";
  EXPECT_EQ(robot.joints[robot.links[robot.FindLink("basket")].parent_joint].type, JointType::kFixed);
  EXPECT_EQ(d.payload_hands.front().sensor, "wrist_right");

  ASSERT_EQ(d.sections.size(), 6u);
  for (const auto& section : d.sections) {
    const bool upper = section.kind == "arm" || section.kind == "head";
    EXPECT_EQ(section.carrier, upper ? "waist" : "") << section.name;
  }
  for (const auto& foot : d.feet) EXPECT_GE(foot.sole_points.size(), 4u);
  for (int j : robot.actuated) {
    const ServoGains* gains = FindServoGains(d, robot.joints[j].name);
    ASSERT_NE(gains, nullptr) << robot.joints[j].name;
    if (robot.joints[j].name.find("knee") != std::string::npos) {
      EXPECT_GE(gains->kp, 2000.0);
      EXPECT_LE(gains->torque_limit, robot.joints[j].effort);
    }
  }
  // Axes follow the names: pitch about y, roll about x, yaw about z.
  for (int j : robot.actuated) {
    const JointDescription& joint = robot.joints[j];
    Eigen::Vector3d expected = Eigen::Vector3d::UnitY();
    if (joint.name.find("roll") != std::string::npos) expected = Eigen::Vector3d::UnitX();
    if (joint.name.find("yaw") != std::string::npos) expected = Eigen::Vector3d::UnitZ();
    EXPECT_TRUE(joint.axis.isApprox(expected, 1e-12)) << joint.name;
  }
}

TEST(ModelDescription, Jvrc1LoadsFromItsUrdfPath) {
  if (!fs::exists(kJvrc1Urdf)) GTEST_SKIP() << "JVRC-1 URDF not found at " << kJvrc1Urdf;
  const RobotModel model = LoadRobotModel(kJvrc1Urdf);
  EXPECT_EQ(fs::path(model.description_file), fs::path(BuiltinModelDir()) / "jvrc1.yaml");
  EXPECT_EQ(model.description.urdf, kJvrc1Urdf);
  EXPECT_NEAR(model.robot.TotalMass(), 62.4, 0.1);
  EXPECT_EQ(model.robot.actuated.size(), 44u);
  for (const auto& section : model.description.sections) {
    if (section.kind == "arm") {
      EXPECT_EQ(section.joints.size(), 7u) << section.name;
    }
  }
  const Standing s = Stand(model);
  for (const auto& foot : model.description.feet) {
    EXPECT_TRUE(s.poses[model.robot.FindLink(foot.link)].rotation.isApprox(Eigen::Matrix3d::Identity(), 1e-9));
  }
  EXPECT_GT(DistanceInsideHull(s.sole_points, s.com.head<2>()), 0.03);
  std::cout << "jvrc1: total mass " << model.robot.TotalMass() << " kg, initial pelvis height "
            << s.poses[model.robot.FindLink("PELVIS_S")].translation.z() << " m, CoM (" << s.com.transpose()
            << ") m\n";
}

TEST(ModelDescription, Jvrc1ByNameExplainsThatItsUrdfIsNotShipped) {
  try {
    LoadRobotModel("jvrc1");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ContainsRegex("jvrc1\\.yaml.*missing required key 'urdf': .*not shipped"));
  }
}

TEST(ModelDescription, FindsTheDescriptionOfAUrdfBesideItOrBuiltIn) {
  const fs::path dir = testing::FreshDir("urdf");
  testing::WriteText(dir / "mahru.urdf", MahruUrdf());
  RobotModel model = LoadRobotModel((dir / "mahru.urdf").string());
  EXPECT_EQ(fs::path(model.description_file), fs::path(BuiltinModelDir()) / "mahru.yaml");
  EXPECT_EQ(model.robot.source, (dir / "mahru.urdf").string());

  testing::WriteText(dir / "mahru.yaml", Replace(MahruYaml(), "r_elbow: -0.2", "r_elbow: -0.5"));
  model = LoadRobotModel((dir / "mahru.urdf").string());
  EXPECT_EQ(model.description_file, (dir / "mahru.yaml").string());
  EXPECT_DOUBLE_EQ(model.description.initial_posture.at("r_elbow"), -0.5);

  testing::WriteText(dir / "other.urdf", MahruUrdf());
  try {
    LoadRobotModel((dir / "other.urdf").string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ContainsRegex("other\\.urdf: no model description for this URDF: expected .*other\\.yaml "
                                        "or the built-in .*other\\.yaml"));
  }
}

TEST(ModelDescription, InitialHeightPlacesThePelvis) {
  const fs::path dir = testing::FreshDir("model");
  testing::WriteText(dir / "mahru.urdf", MahruUrdf());
  testing::WriteText(dir / "mahru.yaml", MahruYaml() + "initial_height: 0.9\n");
  const RobotModel model = LoadRobotModel((dir / "mahru.yaml").string());
  const Eigen::VectorXd q = InitialPosture(model);
  ASSERT_EQ(q.size(), 27);
  EXPECT_DOUBLE_EQ(q[model.robot.FindActuated("r_knee")], 0.6);
  EXPECT_DOUBLE_EQ(q[model.robot.FindActuated("waist_yaw")], 0.0);
  const std::vector<Pose> poses = CalcLinkPoses(model.robot, q, CalcStandingRootPose(model, q));
  EXPECT_NEAR(poses[model.robot.FindLink("pelvis")].translation.z(), 0.9, 1e-12);
}

TEST(ModelDescription, ModelDirectoryCanBeMovedByEnvironment) {
  const fs::path dir = testing::FreshDir("models");
  testing::WriteText(dir / "mahru.urdf", MahruUrdf());
  testing::WriteText(dir / "mahru.yaml", MahruYaml());
  const char* previous = std::getenv("COUNTERPOISE_MODEL_DIR");
  const std::optional<std::string> saved = previous ? std::optional<std::string>(previous) : std::nullopt;
  setenv("COUNTERPOISE_MODEL_DIR", dir.c_str(), 1);
  const std::string builtin = BuiltinModelDir();
  std::string loaded;
  try {
    loaded = LoadRobotModel("mahru").description_file;
  } catch (...) {
  }
  if (saved) setenv("COUNTERPOISE_MODEL_DIR", saved->c_str(), 1);
  else unsetenv("COUNTERPOISE_MODEL_DIR");
  EXPECT_EQ(builtin, dir.string());
  EXPECT_EQ(loaded, (dir / "mahru.yaml").string());
}

TEST(ModelDescription, RejectsUnknownNamesAndPaths) {
  try {
    LoadRobotModel("nosuchbot");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ContainsRegex("model 'nosuchbot': expected a built-in model \\(.*mahru.*\\)"));
  }
  try {
    LoadRobotModel("some/where/robot.sdf");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected a built-in model name"));
  }
  try {
    LoadRobotModel("/no/such/robot.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ContainsRegex("robot\\.yaml: no such file"));
  }
}

TEST(ModelDescription, RejectsNamesMissingFromTheUrdf) {
  const std::string yaml = MahruYaml();
  EXPECT_EQ(ErrorOfMahru(yaml), "no error");
  const std::string bad_foot = Replace(yaml, "link: l_foot", "link: l_fot");
  EXPECT_THAT(ErrorOfMahru(bad_foot),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: feet\\[0\\]\\.link: expected a link of mahru\\.urdf, found 'l_fot'"));
  // The location is that of the bad value itself.
  const auto at = bad_foot.find("l_fot");
  const auto line_start = bad_foot.rfind('\n', at) + 1;
  const std::string place = std::to_string(std::count(bad_foot.begin(), bad_foot.begin() + at, '\n') + 1) + ":" +
                            std::to_string(at - line_start + 1);
  EXPECT_THAT(ErrorOfMahru(bad_foot), HasSubstr("mahru.yaml:" + place + ": feet[0].link"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "name: ankle_right, link: r_foot", "name: ankle_right, link: r_fut")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: sensors\\[1\\]\\.link: expected a link of mahru\\.urdf, found 'r_fut'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "l_hip_roll, l_hip_pitch", "l_hip_rol, l_hip_pitch")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: sections\\[0\\]\\.joints\\[1\\]: expected a joint of mahru\\.urdf, found 'l_hip_rol'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "end_link: torso", "end_link: chest")),
              ContainsRegex("sections\\[2\\]\\.end_link: expected a link of mahru\\.urdf, found 'chest'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "carrier: waist", "carrier: wiast")),
              ContainsRegex("sections\\[3\\]\\.carrier: expected the name of another section .*found 'wiast'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "[l_hip_yaw, l_hip_roll,", "[l_hip_roll, l_hip_yaw,")),
              ContainsRegex("sections\\[0\\]\\.joints\\[1\\]: expected a joint beyond 'l_hip_roll' .*found 'l_hip_yaw'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "pelvis_link: pelvis", "pelvis_link: pelvix")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: pelvis_link: expected a link of mahru\\.urdf, found 'pelvix'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "pelvis_link: pelvis", "pelvis_link: torso")),
              ContainsRegex("pelvis_link: expected the root link 'pelvis' or a link welded to it by fixed joints, "
                            "found 'torso', which moves on joint 'waist_yaw'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "imu_link: pelvis", "imu_link: imu")),
              ContainsRegex("imu_link: expected a link of mahru\\.urdf, found 'imu'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "sensor: wrist_right", "sensor: wrist_rite")),
              ContainsRegex("payload_hands\\[0\\]\\.sensor: expected the name of one of the sensors, found 'wrist_rite'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "link: basket", "link: l_hand")),
              ContainsRegex("payload_hands\\[0\\]\\.link: expected a link at or beyond sensor 'wrist_right''s link 'r_hand', found 'l_hand'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "sensor: wrist_left, link: l_hand", "sensor: wrist_right, link: basket")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: payload_hands\\[1\\]\\.sensor: expected a sensor that no other payload "
                            "hand has, found 'wrist_right' again"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "name: ankle_right", "name: ankle_left")),
              ContainsRegex("sensors\\[1\\]\\.name: expected a sensor name used once, found 'ankle_left' again"));
}

// The single payload_hand map of a description reads as its first payload hand, before any of
// payload_hands; Mahru's description lists two.
TEST(ModelDescription, ReadsOnePayloadHandOrMany) {
  const std::vector<HandDescription> hands = LoadRobotModel("mahru").description.payload_hands;
  ASSERT_EQ(hands.size(), 2u);
  EXPECT_EQ(hands[0].sensor, "wrist_right");
  EXPECT_EQ(hands[0].link, "basket");
  EXPECT_EQ(hands[1].sensor, "wrist_left");
  EXPECT_EQ(hands[1].link, "l_hand");

  const std::string yaml = MahruYaml();
  const auto from = yaml.find("payload_hands:");
  const auto to = yaml.find("\nsections:");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  const std::string single = yaml.substr(0, from) +
                             "payload_hand:\n  sensor: wrist_right\n  link: basket\n  basket: [0, 0, -0.03]\n"
                             "payload_hands:\n  - {sensor: wrist_left, link: l_hand, basket: [0, 0, -0.12]}\n" +
                             yaml.substr(to);
  const fs::path dir = testing::FreshDir("single_hand");
  testing::WriteText(dir / "mahru.yaml", single);
  testing::WriteText(dir / "mahru.urdf", MahruUrdf());
  const ModelDescription d = LoadRobotModel((dir / "mahru.yaml").string()).description;
  ASSERT_EQ(d.payload_hands.size(), 2u);
  EXPECT_EQ(d.payload_hands[0].sensor, "wrist_right");
  EXPECT_EQ(d.payload_hands[0].basket, Eigen::Vector3d(0, 0, -0.03));
  EXPECT_EQ(d.payload_hands[1].sensor, "wrist_left");
  EXPECT_TRUE(d.payload_hand.sensor.empty()) << "the map is payload_hands[0] once loaded";
}

TEST(ModelDescription, RejectsServoPatternsThatMissJoints) {
  const std::string yaml = MahruYaml();
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "  - {pattern: \"*_elbow\", kp: 300, kd: 5, torque_limit: 50}\n", "")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: servos: expected a servo pattern for every moving joint of "
                            "mahru\\.urdf, found none matching joint 'l_elbow'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "\"*_elbow\"", "\"*_elbw\"")),
              ContainsRegex("servos\\[10\\]\\.pattern: expected a pattern matching a moving joint of mahru\\.urdf, "
                            "found '\\*_elbw'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "kp: 2000", "kp: stiff")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: servos\\[0\\]\\.kp: expected a number, found 'stiff'"));
}

TEST(ModelDescription, RejectsInitialPosturesOutsideTheUrdf) {
  const std::string yaml = MahruYaml();
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "l_knee: 0.6", "l_kne: 0.6")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: initial_posture\\.l_kne: expected a joint of mahru\\.urdf, found 'l_kne'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "r_knee: 0.6", "r_knee: -0.6")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: initial_posture\\.r_knee: expected an angle within the "
                            "joint's limits \\[0\\.0, 2\\.4\\], found -0\\.6"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "  l_elbow: -0.4\n", "  basket_joint: 0.1\n")),
              ContainsRegex("initial_posture\\.basket_joint: expected a moving joint, found fixed joint 'basket_joint'"));
  // A joint left out starts at 0, which its limits must allow.
  std::string urdf = MahruUrdf();
  urdf = Replace(urdf, "lower=\"-2.4\" upper=\"0.0\"", "lower=\"-2.4\" upper=\"-0.1\"");  // l_elbow
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "  l_elbow: -0.4\n", ""), urdf),
              ContainsRegex("initial_posture: expected an angle for joint 'l_elbow', whose limits \\[-2\\.4, -0\\.1\\] "
                            "exclude the default 0"));
}

TEST(ModelDescription, RejectsBadFilesAndKeys) {
  const std::string yaml = MahruYaml();
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "urdf: mahru.urdf", "urdf: gone.urdf")),
              ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: urdf: expected the path of an existing URDF file, found '.*gone\\.urdf'"));
  EXPECT_THAT(ErrorOfMahru(yaml + "colour: red\n"), ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: unknown key 'colour'"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "feet:\n", "feet: [\n")), ContainsRegex("mahru\\.yaml:[0-9]+:[0-9]+: not valid YAML"));
  EXPECT_THAT(ErrorOfMahru(Replace(yaml, "kind: waist", "kind: torso")),
              ContainsRegex("sections\\[2\\]\\.kind: expected one of: leg, arm, waist, head, found 'torso'"));
  // A broken URDF is reported by the URDF reader, naming the URDF.
  EXPECT_THAT(ErrorOfMahru(yaml, Replace(MahruUrdf(), "<child link=\"l_shank\"/>", "<child link=\"l_shin\"/>")),
              ContainsRegex("mahru\\.urdf:[0-9]+:[0-9]+: joint 'l_knee': child link 'l_shin' is not defined"));
}

}  // namespace
}  // namespace counterpoise
