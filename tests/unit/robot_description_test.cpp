// Reading URDF into a RobotDescription: document order, frames and inertias, every rejected
// input with its message, and forward kinematics / CoM against hand computations.
#include "core/model/robot_description.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "core/framework/errors.h"
#include "core/model/kinematics.h"
#include "test_util.h"

namespace counterpoise {
namespace {

using ::testing::ContainsRegex;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

std::string Inertial(double mass, const std::string& extra = "") {
  return "<inertial>" + extra + "<mass value=\"" + std::to_string(mass) +
         "\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>";
}

std::string Link(const std::string& name, double mass = 1.0) {
  return "<link name=\"" + name + "\">" + Inertial(mass) + "</link>\n";
}

std::string Joint(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& body = "") {
  std::string limit = type == "revolute" || type == "prismatic"
                          ? "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"2\"/>"
                          : "";
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/>" + (body.empty() ? limit : body) + "</joint>\n";
}

std::string Robot(const std::string& body) { return "<robot name=\"test\">\n" + body + "</robot>\n"; }

std::string ErrorOf(const std::string& xml) {
  try {
    ParseUrdf(xml, "test.urdf");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// Three links in an order that is not alphabetical, joints listed child-first.
std::string ShuffledRobot() {
  return Robot(Link("zeta") + Link("alpha") + Link("mid") +
               Joint("j_tip", "revolute", "mid", "alpha", "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>") +
               Joint("j_base", "continuous", "zeta", "mid", "<axis xyz=\"0 0 1\"/>"));
}

TEST(RobotDescription, KeepsDocumentOrder) {
  const RobotDescription robot = ParseUrdf(ShuffledRobot(), "test.urdf");
  ASSERT_EQ(robot.links.size(), 3u);
  EXPECT_EQ(robot.links[0].name, "zeta");
  EXPECT_EQ(robot.links[1].name, "alpha");
  EXPECT_EQ(robot.links[2].name, "mid");
  ASSERT_EQ(robot.joints.size(), 2u);
  EXPECT_EQ(robot.joints[0].name, "j_tip");
  EXPECT_EQ(robot.joints[1].name, "j_base");
  EXPECT_THAT(robot.ActuatedNames(), ElementsAre("j_tip", "j_base"));
  EXPECT_EQ(robot.root_link, 0);
  EXPECT_EQ(robot.links[2].parent_joint, 1);
  EXPECT_THAT(robot.links[2].child_joints, ElementsAre(0));
  EXPECT_EQ(robot.FindLink("mid"), 2);
  EXPECT_EQ(robot.FindJoint("j_base"), 1);
  EXPECT_EQ(robot.FindActuated("j_base"), 1);
  EXPECT_EQ(robot.FindLink("nope"), -1);
  EXPECT_EQ(robot.FindActuated("nope"), -1);
  EXPECT_EQ(robot.name, "test");
  EXPECT_EQ(robot.source, "test.urdf");
  EXPECT_DOUBLE_EQ(robot.TotalMass(), 3.0);
  // Continuous joints have no limits even if the file gives some.
  EXPECT_LT(robot.joints[1].lower, -1e299);
  EXPECT_EQ(robot.joints[1].type, JointType::kContinuous);
  EXPECT_DOUBLE_EQ(robot.joints[0].lower, -1.0);
  EXPECT_DOUBLE_EQ(robot.joints[0].effort, 1.0);
}

TEST(RobotDescription, DocumentOrderIgnoresCommentsAndNestedElements) {
  const RobotDescription robot = ParseUrdf(
      Robot("<!-- <link name=\"ghost\"/> -->\n" + Link("b") + Link("a") +
            Joint("j", "revolute", "b", "a", "<axis xyz=\"1 0 0\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/>") +
            "<transmission name=\"t\"><joint name=\"j\"/><actuator name=\"m\"/></transmission>\n"),
      "test.urdf");
  ASSERT_EQ(robot.links.size(), 2u);
  EXPECT_EQ(robot.links[0].name, "b");
  EXPECT_EQ(robot.joints.size(), 1u);
}

TEST(RobotDescription, PoseFromXyzRpyFollowsUrdfConvention) {
  // R = Rz(yaw) Ry(pitch) Rx(roll): roll pi/2 takes y to z; yaw pi/2 takes x to y.
  const Pose roll = Pose::FromXyzRpy(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(kPi / 2, 0, 0));
  EXPECT_TRUE((roll.rotation * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE((roll * Eigen::Vector3d::Zero()).isApprox(Eigen::Vector3d(1, 2, 3), 1e-12));
  const Pose both = Pose::FromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(kPi / 2, 0, kPi / 2));
  // Roll first (x stays x), then yaw: x -> y.
  EXPECT_TRUE((both.rotation * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // y -> z (roll), z stays z under yaw.
  EXPECT_TRUE((both.rotation * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  const Pose a = Pose::FromXyzRpy(Eigen::Vector3d(0.3, -0.2, 0.1), Eigen::Vector3d(0.4, -0.7, 1.1));
  const Pose identity = a * a.Inverse();
  EXPECT_TRUE(identity.rotation.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_LT(identity.translation.norm(), 1e-12);
}

TEST(RobotDescription, ReadsOriginsAndReexpressesRotatedInertias) {
  const std::string xml = Robot(
      "<link name=\"base\"><inertial><origin xyz=\"0.1 0.2 0.3\" rpy=\"0 0 1.5707963267948966\"/>"
      "<mass value=\"2\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"2\" iyz=\"0\" izz=\"2.5\"/></inertial></link>\n"
      "<link name=\"tip\"><inertial><origin xyz=\"0 0 -0.1\" rpy=\"0.3 -0.4 0.5\"/>"
      "<mass value=\"1\"/><inertia ixx=\"0.02\" ixy=\"0.001\" ixz=\"-0.002\" iyy=\"0.03\" iyz=\"0.003\" izz=\"0.04\"/></inertial></link>\n" +
      Joint("j", "prismatic", "base", "tip",
            "<origin xyz=\"1 0 0\" rpy=\"0 0.5 0\"/><axis xyz=\"0 0 2\"/><limit lower=\"-0.1\" upper=\"0.2\" effort=\"5\" velocity=\"1\"/>"));
  const RobotDescription robot = ParseUrdf(xml, "test.urdf");
  const LinkInertial& base = *robot.links[0].inertial;
  EXPECT_DOUBLE_EQ(base.mass, 2.0);
  EXPECT_TRUE(base.com.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3), 1e-12));
  // Yaw by 90 degrees swaps the x and y moments.
  const Eigen::Matrix3d expected = Eigen::Vector3d(2, 1, 2.5).asDiagonal();
  EXPECT_TRUE(base.inertia.isApprox(expected, 1e-9)) << base.inertia;

  Eigen::Matrix3d tip_in_origin;
  tip_in_origin << 0.02, 0.001, -0.002, 0.001, 0.03, 0.003, -0.002, 0.003, 0.04;
  const Eigen::Matrix3d r = Pose::FromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, -0.4, 0.5)).rotation;
  EXPECT_TRUE(robot.links[1].inertial->inertia.isApprox(r * tip_in_origin * r.transpose(), 1e-12));

  const JointDescription& j = robot.joints[0];
  EXPECT_EQ(j.type, JointType::kPrismatic);
  EXPECT_TRUE(j.axis.isApprox(Eigen::Vector3d::UnitZ(), 1e-12)) << "the axis is normalised";
  EXPECT_TRUE(j.origin.translation.isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
  EXPECT_TRUE(j.origin.rotation.isApprox(
      Pose::FromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0.5, 0)).rotation, 1e-12));
  EXPECT_DOUBLE_EQ(j.lower, -0.1);
  EXPECT_DOUBLE_EQ(j.upper, 0.2);
  EXPECT_DOUBLE_EQ(j.velocity, 1.0);
}

TEST(RobotDescription, AllowsMasslessLinksThatCarryMassOrAreWelded) {
  // A massless root, a massless frame welded to a moving link, meshes whose files do not exist.
  const std::string xml = Robot(
      "<link name=\"base\"/>\n" + Link("body") +
      "<link name=\"sensor_frame\"><visual><geometry><mesh filename=\"package://absent/meshes/x.dae\"/></geometry></visual>"
      "<collision><geometry><mesh filename=\"/no/such/file.stl\"/></geometry></collision></link>\n" +
      Joint("weld", "fixed", "base", "body") + Joint("frame", "fixed", "body", "sensor_frame"));
  const RobotDescription robot = ParseUrdf(xml, "test.urdf");
  EXPECT_FALSE(robot.links[0].inertial.has_value());
  EXPECT_FALSE(robot.links[2].inertial.has_value());
  EXPECT_TRUE(robot.actuated.empty());
}

TEST(RobotDescription, RejectsMissingAndUnreadableFiles) {
  const auto dir = testing::FreshDir("urdf");
  try {
    LoadUrdf((dir / "absent.urdf").string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ContainsRegex("absent\\.urdf: no such file"));
  }
  try {
    LoadUrdf(dir.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected a URDF file, found a directory"));
  }
  testing::WriteText(dir / "good.urdf", ShuffledRobot());
  EXPECT_EQ(LoadUrdf((dir / "good.urdf").string()).source, (dir / "good.urdf").string());
}

TEST(RobotDescription, RejectsXmlErrorsWithLineAndColumn) {
  EXPECT_THAT(ErrorOf("<robot name=\"a\">\n  <link name=\"a\">\n</robot>"),
              ContainsRegex("^test\\.urdf:[0-9]+:[0-9]+: not valid XML"));
  EXPECT_THAT(ErrorOf("<model name=\"a\"/>"), ContainsRegex("test\\.urdf: not a URDF: expected a <robot> root element, found <model>"));
  EXPECT_THAT(ErrorOf(Robot("")), HasSubstr("has no <link>"));
}

TEST(RobotDescription, RejectsJointsNamingMissingLinks) {
  EXPECT_THAT(ErrorOf(Robot(Link("thigh") + Joint("knee", "revolute", "thigh", "shank", "<axis xyz=\"0 1 0\"/>"))),
              ContainsRegex("^test\\.urdf:3:[0-9]+: joint 'knee': child link 'shank' is not defined"));
  EXPECT_THAT(ErrorOf(Robot(Link("shank") + Joint("knee", "revolute", "thigh", "shank"))),
              ContainsRegex("joint 'knee': parent link 'thigh' is not defined"));
  EXPECT_THAT(ErrorOf(Robot(Link("a") + "<joint name=\"j\" type=\"fixed\"><child link=\"a\"/></joint>")),
              ContainsRegex("joint 'j': expected a <parent link=.*found none"));
}

TEST(RobotDescription, RejectsNonTrees) {
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Link("b") + Link("c") + Joint("j1", "fixed", "a", "c") +
                            Joint("j2", "fixed", "b", "c"))),
              ContainsRegex("joint 'j2': link 'c' already has a parent joint 'j1'"));
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Link("b") + Joint("j1", "fixed", "a", "b") + Joint("j2", "fixed", "b", "a"))),
              HasSubstr("the joints form a cycle"));
  EXPECT_THAT(ErrorOf(Robot(Link("root") + Link("a") + Link("b") + Joint("j1", "fixed", "a", "b") +
                            Joint("j2", "fixed", "b", "a"))),
              ContainsRegex("link '(a|b)': lies on a cycle"));
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Link("b"))),
              ContainsRegex("link 'b': not connected to the tree of 'a'"));
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Link("a"))), ContainsRegex("test\\.urdf:3:[0-9]+: link 'a': defined twice"));
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Joint("j", "fixed", "a", "a"))), HasSubstr("parent and child are the same link"));
}

TEST(RobotDescription, RejectsMasslessMovingLeaves) {
  EXPECT_THAT(ErrorOf(Robot(Link("arm") + Link("r_hand", 0.0) +
                            Joint("wrist", "revolute", "arm", "r_hand", "<axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"))),
              ContainsRegex("^test\\.urdf:3:[0-9]+: link 'r_hand': a link moved by a joint \\('wrist'\\) "
                            "with nothing beyond it needs a mass > 0, found 0"));
  EXPECT_THAT(ErrorOf(Robot(Link("arm") + "<link name=\"r_hand\"/>\n" +
                            Joint("wrist", "continuous", "arm", "r_hand"))),
              ContainsRegex("link 'r_hand': .*needs a mass > 0, found no <inertial>"));
  EXPECT_THAT(ErrorOf(Robot(Link("arm") + Link("r_hand", -1.0) + Joint("wrist", "fixed", "arm", "r_hand"))),
              ContainsRegex("link 'r_hand': expected a mass >= 0, found -1"));
}

TEST(RobotDescription, RejectsUnphysicalInertias) {
  const auto with_inertia = [](const std::string& values) {
    return Robot("<link name=\"body\"><inertial><mass value=\"1\"/><inertia " + values + "/></inertial></link>\n");
  };
  EXPECT_THAT(ErrorOf(with_inertia("ixx=\"-0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"")),
              ContainsRegex("^test\\.urdf:2:[0-9]+: link 'body': the inertia is not positive definite"));
  EXPECT_THAT(ErrorOf(with_inertia("ixx=\"0.1\" ixy=\"0.2\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"")),
              ContainsRegex("link 'body': the inertia is not positive definite: smallest principal moment -0\\.1"));
  EXPECT_THAT(ErrorOf(with_inertia("ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.3\"")),
              ContainsRegex("link 'body': the inertia violates the triangle inequality: principal moment 0\\.3 "
                            "exceeds the sum of the other two, 0\\.2"));
  // A thin rod sits exactly on the bound and is allowed.
  EXPECT_EQ(ErrorOf(with_inertia("ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.2\"")), "no error");
}

TEST(RobotDescription, RejectsBadAxesLimitsAndJointTypes) {
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Link("b") +
                            Joint("knee", "revolute", "a", "b", "<axis xyz=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"))),
              ContainsRegex("^test\\.urdf:4:[0-9]+: joint 'knee': expected a non-zero axis, found \\(0, 0, 0\\)"));
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Link("b") +
                            Joint("knee", "revolute", "a", "b", "<axis xyz=\"0 1 0\"/><limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>"))),
              ContainsRegex("joint 'knee': expected lower <= upper limit, found lower 1 > upper -1"));
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Link("b") + Joint("free", "floating", "a", "b"))),
              ContainsRegex("joint 'free': expected type revolute, continuous, prismatic or fixed"));
  // urdfdom's own checks come through with its reason.
  EXPECT_THAT(ErrorOf(Robot(Link("a") + Link("b") + Joint("knee", "revolute", "a", "b", "<axis xyz=\"0 1 0\"/>"))),
              ContainsRegex("^test\\.urdf: not a valid URDF: .*knee"));
  // Some of them urdfdom only logs, returning a model with the value zeroed: still an error.
  EXPECT_THAT(ErrorOf(Robot("<link name=\"a\"><inertial><mass value=\"heavy\"/>"
                            "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n")),
              ContainsRegex("^test\\.urdf: not a valid URDF: .*mass \\[heavy\\]"));
}

// A hand-checkable chain: a yaw joint 1 m up, a slider 1 m along its x, a tool 0.5 m further.
std::string ArmRobot() {
  return Robot(
      "<link name=\"base\"/>\n"
      "<link name=\"l1\"><inertial><origin xyz=\"0.5 0 0\"/><mass value=\"2\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
      "<link name=\"l2\"><inertial><origin xyz=\"0 0 -0.2\"/><mass value=\"1\"/>"
      "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
      "<link name=\"tool\"/>\n" +
      Joint("tool_joint", "fixed", "l2", "tool", "<origin xyz=\"0.5 0 0\"/>") +
      Joint("slide", "prismatic", "l1", "l2",
            "<origin xyz=\"1 0 0\"/><axis xyz=\"1 0 0\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/>") +
      Joint("yaw", "revolute", "base", "l1",
            "<origin xyz=\"0 0 1\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>"));
}

TEST(RobotDescription, ForwardKinematicsMatchesHandComputation) {
  const RobotDescription robot = ParseUrdf(ArmRobot(), "arm.urdf");
  ASSERT_THAT(robot.ActuatedNames(), ElementsAre("slide", "yaw"));
  Eigen::VectorXd q(2);
  q << 0.3, kPi / 2;  // order of `actuated`: slide, yaw
  Pose root;
  root.translation = Eigen::Vector3d(1, 2, 0);
  const std::vector<Pose> poses = CalcLinkPoses(robot, q, root);
  // Yaw 90 degrees turns l1's x onto world y: the slider sits at (1, 2+1, 1), moves 0.3 along +y,
  // and the tool is 0.5 further along +y.
  const auto at = [&](const char* name) { return poses[robot.FindLink(name)].translation; };
  EXPECT_TRUE(at("l1").isApprox(Eigen::Vector3d(1, 2, 1), 1e-12)) << at("l1").transpose();
  EXPECT_TRUE(at("l2").isApprox(Eigen::Vector3d(1, 3.3, 1), 1e-12)) << at("l2").transpose();
  EXPECT_TRUE(at("tool").isApprox(Eigen::Vector3d(1, 3.8, 1), 1e-12)) << at("tool").transpose();
  EXPECT_TRUE((poses[robot.FindLink("tool")].rotation * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));

  // CoM: 2 kg at l1's (0.5, 0, 0) -> (1, 2.5, 1); 1 kg at l2's (0, 0, -0.2) -> (1, 3.3, 0.8).
  const Eigen::Vector3d com = CalcCenterOfMass(robot, q, root);
  const Eigen::Vector3d expected = (2.0 * Eigen::Vector3d(1, 2.5, 1) + 1.0 * Eigen::Vector3d(1, 3.3, 0.8)) / 3.0;
  EXPECT_TRUE(com.isApprox(expected, 1e-12)) << com.transpose() << " vs " << expected.transpose();
  EXPECT_DOUBLE_EQ(robot.TotalMass(), 3.0);
  EXPECT_DOUBLE_EQ(CalcSubtreeMass(robot, robot.FindLink("l2")), 1.0);
  EXPECT_DOUBLE_EQ(CalcSubtreeMass(robot, robot.root_link), 3.0);
  EXPECT_TRUE(IsInSubtree(robot, robot.FindLink("l1"), robot.FindLink("tool")));
  EXPECT_FALSE(IsInSubtree(robot, robot.FindLink("l2"), robot.FindLink("l1")));
}

TEST(RobotDescription, ForwardKinematicsAgreesWithFiniteRotationComposition) {
  // The same chain a second way: compose the joint transforms by hand with FromXyzRpy.
  const RobotDescription robot = ParseUrdf(ArmRobot(), "arm.urdf");
  Eigen::VectorXd q(2);
  q << 0.7, -0.4;
  const Pose root = Pose::FromXyzRpy(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(0.2, 0.1, -0.3));
  const std::vector<Pose> poses = CalcLinkPoses(robot, q, root);
  const Pose l1 = root * Pose::FromXyzRpy(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero()) *
                  Pose::FromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -0.4));
  const Pose l2 = l1 * Pose::FromXyzRpy(Eigen::Vector3d(1 + 0.7, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_TRUE(poses[robot.FindLink("l2")].translation.isApprox(l2.translation, 1e-12));
  EXPECT_TRUE(poses[robot.FindLink("l2")].rotation.isApprox(l2.rotation, 1e-12));
}

TEST(RobotDescription, LoadsJvrc1) {
  const std::string path = COUNTERPOISE_SOURCE_DIR "/../shared/models/jvrc1/jvrc1.urdf";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "JVRC-1 URDF not found at " << path;
  const RobotDescription robot = LoadUrdf(path);
  EXPECT_EQ(robot.name, "jvrc1");
  EXPECT_NEAR(robot.TotalMass(), 62.4, 0.1);
  EXPECT_EQ(robot.actuated.size(), 44u);
  EXPECT_EQ(robot.links[robot.root_link].name, "base_link");
  EXPECT_EQ(robot.links[0].name, "base_link");
  EXPECT_EQ(robot.joints[0].name, "waist");
  EXPECT_EQ(robot.joints[robot.actuated[0]].name, "R_HIP_P");
  EXPECT_EQ(robot.joints.size(), 59u);
}

}  // namespace
}  // namespace counterpoise
