// The controller's robot model checked two independent ways: finite differences, and the
// Simbody plant's own quantities for the same configuration.
#include "core/kinematics.h"

#include <gtest/gtest.h>

#include <random>

#include "core/model_description.h"
#include "core/runner.h"
#include "test_util.h"

namespace counterpoise {
namespace {

const std::string kJvrc1 = std::string(COUNTERPOISE_SOURCE_DIR) + "/../shared/models/jvrc1/jvrc1.urdf";

std::vector<std::string> Models() {
  std::vector<std::string> models = {"mahru"};
  if (std::filesystem::exists(kJvrc1)) models.push_back(kJvrc1);
  return models;
}

// A random configuration inside the joint limits (clipped to ±1 rad for continuous joints).
Eigen::VectorXd RandomPosture(const RobotDescription& robot, std::mt19937_64* rng) {
  Eigen::VectorXd q(robot.actuated.size());
  for (std::size_t i = 0; i < robot.actuated.size(); ++i) {
    const auto& j = robot.joints[robot.actuated[i]];
    const double lo = std::max(j.lower, -1.0), hi = std::min(j.upper, 1.0);
    q[i] = std::uniform_real_distribution<double>(lo, hi)(*rng);
  }
  return q;
}

Pose RandomBase(std::mt19937_64* rng) {
  std::normal_distribution<double> n(0, 1);
  return Pose::FromXyzRpy(Eigen::Vector3d(n(*rng), n(*rng), n(*rng)), Eigen::Vector3d(n(*rng), n(*rng), n(*rng)));
}

TEST(Kinematics, ForwardKinematicsAgreesWithTheDescription) {
  for (const auto& name : Models()) {
    const RobotModel model = LoadRobotModel(name);
    const KinematicModel km(model.robot);
    KinematicData data(km);
    std::mt19937_64 rng(1);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = RandomPosture(model.robot, &rng);
      const Pose base = RandomBase(&rng);
      UpdateKinematics(km, q, base, &data);
      UpdateCenterOfMass(km, {}, &data);
      const auto poses = CalcLinkPoses(model.robot, q, base);
      for (std::size_t l = 0; l < poses.size(); ++l) {
        ASSERT_LT((poses[l].translation - data.pose[l].translation).norm(), 1e-12) << name << " link " << l;
        ASSERT_LT((poses[l].rotation - data.pose[l].rotation).norm(), 1e-12) << name << " link " << l;
      }
      EXPECT_LT((CalcCenterOfMass(model.robot, poses) - data.com).norm(), 1e-12) << name;
      EXPECT_NEAR(data.mass, model.robot.TotalMass(), 1e-12);
    }
  }
}

TEST(Kinematics, ComJacobianMatchesFiniteDifferences) {
  for (const auto& name : Models()) {
    const RobotModel model = LoadRobotModel(name);
    const KinematicModel km(model.robot);
    KinematicData data(km), probe(km);
    std::mt19937_64 rng(2);
    const int hand = model.robot.FindLink(model.description.payload_hand.link);
    const std::vector<PointMass> payload = {{hand, 2.5, Eigen::Vector3d(0.01, -0.02, -0.05)}};
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd q = RandomPosture(model.robot, &rng);
      const Pose base = RandomBase(&rng);
      for (const auto* extra : {&payload, static_cast<const std::vector<PointMass>*>(nullptr)}) {
        const std::vector<PointMass> masses = extra ? *extra : std::vector<PointMass>{};
        UpdateKinematics(km, q, base, &data);
        UpdateCenterOfMass(km, masses, &data);
        double worst = 0;
        const double h = 1e-6;
        for (int j = 0; j < km.num_joints(); ++j) {
          Eigen::VectorXd qp = q, qm = q;
          qp[j] += h;
          qm[j] -= h;
          UpdateKinematics(km, qp, base, &probe);
          UpdateCenterOfMass(km, masses, &probe);
          const Eigen::Vector3d cp = probe.com;
          UpdateKinematics(km, qm, base, &probe);
          UpdateCenterOfMass(km, masses, &probe);
          const Eigen::Vector3d fd = (cp - probe.com) / (2 * h);
          worst = std::max(worst, (fd - data.com_jacobian.col(j)).cwiseAbs().maxCoeff());
        }
        EXPECT_LT(worst, 1e-6) << name << (extra ? " with a payload" : "") << ": largest difference " << worst;
      }
    }
  }
}

TEST(Kinematics, PointJacobianMatchesFiniteDifferences) {
  const RobotModel model = LoadRobotModel("mahru");
  const KinematicModel km(model.robot);
  KinematicData data(km), probe(km);
  std::mt19937_64 rng(3);
  const Eigen::VectorXd q = RandomPosture(model.robot, &rng);
  const Pose base = RandomBase(&rng);
  const int foot = model.robot.FindLink(model.description.feet[0].link);
  const Eigen::Vector3d point(0.05, 0.02, -0.08);
  UpdateKinematics(km, q, base, &data);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  CalcPointJacobian(km, data, foot, point, &J);
  const double h = 1e-6;
  double worst = 0;
  for (int j = 0; j < km.num_joints(); ++j) {
    Eigen::VectorXd qp = q;
    qp[j] += h;
    UpdateKinematics(km, qp, base, &probe);
    const Eigen::Vector3d dp = (probe.pose[foot] * point - data.pose[foot] * point) / h;
    const Eigen::AngleAxisd dR(probe.pose[foot].rotation * data.pose[foot].rotation.transpose());
    const Eigen::Vector3d w = dR.angle() * dR.axis() / h;
    worst = std::max({worst, (dp - J.col(j).head<3>()).norm(), (w - J.col(j).tail<3>()).norm()});
    EXPECT_EQ(JointMovesLink(km, j, foot), J.col(j).norm() > 0) << "joint " << j;
  }
  EXPECT_LT(worst, 1e-5) << "largest difference " << worst;
}

// The model CoM, with the base taken from the plant's pelvis pose and the encoders, equals the
// Simbody plant's true whole-body CoM at the same instant.
TEST(Kinematics, ComMatchesTheSimbodyPlant) {
  for (const auto& name : Models()) {
    const auto dir = testing::FreshDir("plant");
    testing::WriteText(dir / "exp.yaml",
                       "duration: 1\nplant: {type: simbody_humanoid, simbody_humanoid: {model: " + name +
                           "}}\ncontroller: {type: hold_posture, hold_posture: {sinusoids: [{joint: " +
                           LoadRobotModel(name).robot.ActuatedNames()[0] + ", amplitude: 0.2, frequency: 1}]}}\n");
    const ExperimentConfig config = LoadExperiment((dir / "exp.yaml").string(), {});
    Components c = BuildComponents(config);
    const RobotModel& model = *c.plant->robot_model();
    const KinematicModel km(model.robot);
    KinematicData data(km), rooted(km);
    auto sim = c.plant->Start(RandomStreams(1));
    auto controller_state = c.controller->AllocateState(sim->Sense());
    for (double t = 0.001; t < 0.3; t += 0.001) {
      ASSERT_TRUE(sim->AdvanceTo(t).ok());
      const SensorSnapshot s = sim->Sense();
      sim->Command(c.controller->Update({s, PayloadEstimate{}, nullptr}, *controller_state));
    }
    const SensorSnapshot s = sim->Sense();
    const GroundTruth truth = sim->Truth();
    // Base pose from the IMU (orientation) and the true pelvis position.
    const int imu = model.robot.FindLink(model.description.imu_link.empty() ? model.description.pelvis_link
                                                                             : model.description.imu_link);
    const int pelvis = model.robot.FindLink(model.description.pelvis_link);
    UpdateKinematics(km, s.joints.q, Pose(), &rooted);
    Pose base;
    base.rotation = s.imu.orientation.toRotationMatrix() * rooted.pose[imu].rotation.transpose();
    base.translation = truth.base_position - base.rotation * rooted.pose[pelvis].translation;
    UpdateKinematics(km, s.joints.q, base, &data);
    UpdateCenterOfMass(km, {}, &data);
    EXPECT_LT((data.com - truth.com).norm(), 1e-9)
        << name << ": model " << data.com.transpose() << " vs Simbody " << truth.com.transpose();
  }
}

}  // namespace
}  // namespace counterpoise
