// The controller's robot model checked two independent ways: finite differences, and the
// Simbody plant's own quantities for the same configuration.
#include "core/model/kinematics.h"

#include <Simbody.h>
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "core/model/model_description.h"
#include "core/experiment/runner.h"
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

// The URDF's own rule, X_child = X_parent · origin · motion(q), link by link in the joint order,
// and the CoM as Σ m_i·(R_i·c_i + p_i) / Σ m_i: written here independently of the model.
std::vector<Pose> UrdfLinkPoses(const RobotDescription& robot, const Eigen::VectorXd& q, const Pose& base) {
  std::vector<Pose> poses(robot.links.size());
  std::vector<bool> done(robot.links.size(), false);
  poses[robot.root_link] = base;
  done[robot.root_link] = true;
  for (bool progress = true; progress;) {
    progress = false;
    for (const JointDescription& joint : robot.joints) {
      if (done[joint.child_link] || !done[joint.parent_link]) continue;
      Pose motion;
      const int a = robot.FindActuated(joint.name);
      if (joint.type == JointType::kPrismatic) motion.translation = q[a] * joint.axis.normalized();
      if (joint.type == JointType::kRevolute || joint.type == JointType::kContinuous) {
        motion.rotation = Eigen::AngleAxisd(q[a], joint.axis.normalized()).toRotationMatrix();
      }
      poses[joint.child_link] = poses[joint.parent_link] * joint.origin * motion;
      done[joint.child_link] = progress = true;
    }
  }
  return poses;
}

Eigen::Vector3d UrdfCenterOfMass(const RobotDescription& robot, const std::vector<Pose>& poses) {
  double mass = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (std::size_t l = 0; l < robot.links.size(); ++l) {
    if (!robot.links[l].inertial) continue;
    mass += robot.links[l].inertial->mass;
    moment += robot.links[l].inertial->mass * (poses[l] * robot.links[l].inertial->com);
  }
  return moment / mass;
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
      const auto poses = UrdfLinkPoses(model.robot, q, base);
      for (std::size_t l = 0; l < poses.size(); ++l) {
        ASSERT_LT((poses[l].translation - data.pose[l].translation).norm(), 1e-12) << name << " link " << l;
        ASSERT_LT((poses[l].rotation - data.pose[l].rotation).norm(), 1e-12) << name << " link " << l;
      }
      EXPECT_LT((UrdfCenterOfMass(model.robot, poses) - data.com).norm(), 1e-12) << name;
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
    const int hand = model.robot.FindLink(model.description.payload_hands.front().link);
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

SimTK::Vec3 ToSimTK(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }

SimTK::Transform ToSimTK(const Pose& pose) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = pose.rotation(r, c);
  return SimTK::Transform(SimTK::Rotation(m, true), ToSimTK(pose.translation));
}

// The robot description as a Simbody tree, mobilized the way the plant mobilizes it (a Free root;
// revolute and continuous joints as Pins with the URDF axis rotated onto Z, prismatic as Sliders
// along X, fixed as Welds), and each point mass as a body welded to its link: the virtual link of
// eq. 8–9 as Simbody sees a held object. Built here rather than taken from the plant, which
// exposes no Simbody system; the plant's own CoM is compared in ComMatchesTheSimbodyPlant.
class SimbodyTree {
 public:
  SimbodyTree(const RobotDescription& robot, const std::vector<PointMass>& extra) : matter_(system_) {
    link_body_.resize(robot.links.size());
    link_body_[robot.root_link] = SimTK::MobilizedBody::Free(matter_.Ground(), SimTK::Transform(),
                                                             MakeBody(robot, robot.root_link), SimTK::Transform());
    std::vector<SimTK::MobilizedBody> joint_body(robot.joints.size());
    std::vector<int> stack = {robot.root_link};
    while (!stack.empty()) {
      const int link = stack.back();
      stack.pop_back();
      for (int j : robot.links[link].child_joints) {
        const JointDescription& joint = robot.joints[j];
        SimTK::MobilizedBody& parent = link_body_[joint.parent_link];
        const SimTK::Transform X_PJ = ToSimTK(joint.origin);
        const SimTK::Body::Rigid body = MakeBody(robot, joint.child_link);
        const SimTK::UnitVec3 axis(ToSimTK(joint.axis));
        switch (joint.type) {
          case JointType::kRevolute:
          case JointType::kContinuous: {
            const SimTK::Transform X_axis(SimTK::Rotation(axis, SimTK::ZAxis));
            joint_body[j] = SimTK::MobilizedBody::Pin(parent, X_PJ * X_axis, body, X_axis);
            break;
          }
          case JointType::kPrismatic: {
            const SimTK::Transform X_axis(SimTK::Rotation(axis, SimTK::XAxis));
            joint_body[j] = SimTK::MobilizedBody::Slider(parent, X_PJ * X_axis, body, X_axis);
            break;
          }
          case JointType::kFixed:
            joint_body[j] = SimTK::MobilizedBody::Weld(parent, X_PJ, body, SimTK::Transform());
            break;
        }
        link_body_[joint.child_link] = joint_body[j];
        stack.push_back(joint.child_link);
      }
    }
    for (int j : robot.actuated) actuated_.push_back(joint_body[j]);
    for (const PointMass& p : extra) {
      SimTK::MobilizedBody::Weld(link_body_[p.link], SimTK::Transform(ToSimTK(p.position)),
                                 SimTK::Body::Rigid(SimTK::MassProperties(p.mass, SimTK::Vec3(0), SimTK::Inertia(0))),
                                 SimTK::Transform());
    }
    system_.realizeTopology();
    state_ = system_.getDefaultState();
  }

  /// Sets the root pose and the joint angles and realizes positions.
  void SetConfiguration(const Pose& base, const Eigen::VectorXd& q, int root_link) {
    link_body_[root_link].setQToFitTransform(state_, ToSimTK(base));
    for (std::size_t i = 0; i < actuated_.size(); ++i) actuated_[i].setOneQ(state_, 0, q[static_cast<int>(i)]);
    system_.realize(state_, SimTK::Stage::Position);
  }

  Eigen::Vector3d Com() const {
    const SimTK::Vec3 c = matter_.calcSystemMassCenterLocationInGround(state_);
    return Eigen::Vector3d(c[0], c[1], c[2]);
  }

  /// The 3 × nu CoM Jacobian in Simbody's generalized speeds: row k is the generalized force of
  /// the forces (m_b / M)·e_k at every body's mass centre (three O(n) transpose sweeps; NOTES.md).
  Eigen::MatrixXd ComJacobian() const {
    const double total = matter_.calcSystemMass(state_);
    const int bodies = matter_.getNumBodies();
    Eigen::MatrixXd J(3, state_.getNU());
    for (int k = 0; k < 3; ++k) {
      SimTK::Vector_<SimTK::SpatialVec> forces(bodies, SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
      for (SimTK::MobilizedBodyIndex b(1); b < bodies; ++b) {
        const SimTK::MobilizedBody& body = matter_.getMobilizedBody(b);
        SimTK::Vec3 f(0);
        f[k] = body.getBodyMass(state_) / total;
        // The force at the mass centre, as a spatial force at the body origin (Ground axes).
        const SimTK::Vec3 r = body.getBodyRotation(state_) * body.getBodyMassCenterStation(state_);
        forces[b] = SimTK::SpatialVec(r % f, f);
      }
      SimTK::Vector generalized;
      matter_.multiplyBySystemJacobianTranspose(state_, forces, generalized);
      for (int u = 0; u < generalized.size(); ++u) J(k, u) = generalized[u];
    }
    return J;
  }

  const SimTK::MobilizedBody& body(int link) const { return link_body_[link]; }
  const SimTK::MobilizedBody& actuated(int i) const { return actuated_[i]; }
  const SimTK::State& state() const { return state_; }

 private:
  static SimTK::Body::Rigid MakeBody(const RobotDescription& robot, int link) {
    const auto& inertial = robot.links[link].inertial;
    if (!inertial || inertial->mass <= 0) {
      return SimTK::Body::Rigid(SimTK::MassProperties(0, SimTK::Vec3(0), SimTK::Inertia(0)));
    }
    SimTK::Mat33 I;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) I(r, c) = inertial->inertia(r, c);
    const SimTK::Vec3 com = ToSimTK(inertial->com);
    return SimTK::Body::Rigid(
        SimTK::MassProperties(inertial->mass, com, SimTK::Inertia(I).shiftFromMassCenter(com, inertial->mass)));
  }

  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  std::vector<SimTK::MobilizedBody> link_body_;
  std::vector<SimTK::MobilizedBody> actuated_;
  SimTK::State state_;
};

// The model's CoM, its joint columns and its base block (eq. 3) against Simbody's CoM Jacobian
// for the same configuration: seeded random postures and base poses, both models, without and
// with the held object as the virtual link of eq. 8–9 (on the wrist sensor's link, at the sensor
// frame's point, as com_zmp adds it). Simbody's Free mobilizer has u = (ω, v): the angular
// velocity first, then the origin's linear velocity, both in Ground (its parent) — the reverse of
// our [v_o; ω_o].
TEST(Kinematics, ComJacobianMatchesSimbody) {
  for (const auto& name : Models()) {
    const RobotModel model = LoadRobotModel(name);
    const RobotDescription& robot = model.robot;
    const KinematicModel km(robot);
    KinematicData data(km);
    const ModelDescription& desc = model.description;
    std::vector<PointMass> payload;
    for (const auto& s : desc.sensors) {
      if (s.name != desc.payload_hands.front().sensor) continue;
      const Pose sensor_in_link = Pose::FromXyzRpy(s.position, s.rpy);
      payload.push_back({robot.FindLink(s.link), 2.5, sensor_in_link * Eigen::Vector3d(0.01, -0.02, -0.12)});
    }
    ASSERT_EQ(payload.size(), 1u) << name << ": no payload hand sensor";
    for (const auto* extra : {static_cast<const std::vector<PointMass>*>(nullptr), static_cast<const std::vector<PointMass>*>(&payload)}) {
      const std::vector<PointMass> masses = extra ? *extra : std::vector<PointMass>{};
      const std::string what = name + (extra ? " with a payload" : "");
      SimbodyTree tree(robot, masses);
      const int n = km.num_joints();
      ASSERT_EQ(tree.state().getNU(), 6 + n) << what << ": one speed per joint and six for the root";
      const int base_u = tree.body(robot.root_link).getFirstUIndex(tree.state());
      std::mt19937_64 rng(11);
      for (int trial = 0; trial < 5; ++trial) {
        const Eigen::VectorXd q = RandomPosture(robot, &rng);
        const Pose base = RandomBase(&rng);
        tree.SetConfiguration(base, q, robot.root_link);
        UpdateKinematics(km, q, base, &data);
        UpdateCenterOfMass(km, masses, &data);
        const Eigen::MatrixXd simbody = tree.ComJacobian();

        EXPECT_LT((data.com - tree.Com()).cwiseAbs().maxCoeff(), 1e-9)
            << what << ", trial " << trial << ": model CoM " << data.com.transpose() << " vs Simbody "
            << tree.Com().transpose();
        double worst = 0;
        std::string where = "nowhere";
        auto compare = [&](const Eigen::Vector3d& ours, const Eigen::Vector3d& theirs, const std::string& column) {
          const double diff = (ours - theirs).cwiseAbs().maxCoeff();
          if (diff > worst) {
            worst = diff;
            std::ostringstream text;
            text << column << ": model " << ours.transpose() << " vs Simbody " << theirs.transpose();
            where = text.str();
          }
        };
        for (int j = 0; j < n; ++j) {
          compare(data.com_jacobian.col(j), simbody.col(tree.actuated(j).getFirstUIndex(tree.state())),
                  "joint " + robot.joints[robot.actuated[j]].name);
        }
        static const char* kBase[6] = {"base v_x", "base v_y", "base v_z", "base w_x", "base w_y", "base w_z"};
        for (int k = 0; k < 3; ++k) {
          compare(data.com_base_jacobian.col(k), simbody.col(base_u + 3 + k), kBase[k]);      // v
          compare(data.com_base_jacobian.col(3 + k), simbody.col(base_u + k), kBase[3 + k]);  // ω
        }
        EXPECT_LT(worst, 1e-9) << what << ", trial " << trial << ": largest difference " << worst << " at " << where;
      }
    }
  }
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
    const RandomStreams random_streams(1);
    auto sim = c.plant->AllocateState(RunContext{&random_streams});
    const SensorSnapshot first = sim->Sense();
    auto controller_state = c.controller->AllocateState(RunContext{&random_streams, &first});
    const std::vector<PayloadEstimate> nothing_held(c.plant->info().wrist_sensors.size());
    const Eigen::Index n = static_cast<Eigen::Index>(c.plant->info().joint_names.size());
    JointCommand command{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
    for (double t = 0.001; t < 0.3; t += 0.001) {
      ASSERT_TRUE(sim->AdvanceTo(t).ok());
      const SensorSnapshot s = sim->Sense();
      c.controller->Update({s, nothing_held, nullptr}, *controller_state, &command);
      sim->Command(command);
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
