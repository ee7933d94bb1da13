// The resolvers checked directly (controllers/body_resolver.h, docs/mecom.md): at random
// configurations away from singularities, with the damping 0, the joint velocities and the pelvis
// twist a resolver gives are applied to the robot model's forward kinematics (core/model, not the
// resolver's Jacobians), and central differences of the poses it computes must show the model CoM
// moving at the commanded velocity (J_G,M q̇_1 = ṗ_G, eq. 4), the pelvis turning at the commanded
// angular velocity, and both feet (and any hand held in Cartesian space) still, to 1e-8.
#include "controllers/body_resolver.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <iostream>
#include <random>
#include <sstream>

#include "core/model/kinematics.h"
#include "core/model/model_description.h"
#include "test_util.h"

namespace counterpoise {
namespace {

const std::string kJvrc1 = std::string(COUNTERPOISE_SOURCE_DIR) + "/../shared/models/jvrc1/jvrc1.urdf";

// Central differences of poses that are smooth in the step h: truncation ~h²·(rate)³, rounding
// ~1e-16/h, both well below the tolerance at h = 1e-5 for rates of order 1/s and a body of order 1 m.
constexpr double kStep = 1e-5;
constexpr double kTolerance = 1e-8;

// The model CoM from the link poses alone: Σ m_l·X_l·c_l plus the held point masses, over the
// total mass.
Eigen::Vector3d CenterOfMass(const KinematicModel& model, const KinematicData& d, const std::vector<PointMass>& extra) {
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (int l = 0; l < model.num_links(); ++l) {
    moment += model.link(l).mass * (d.pose[l] * model.link(l).com);
    mass += model.link(l).mass;
  }
  for (const PointMass& p : extra) {
    moment += p.mass * (d.pose[p.link] * p.position);
    mass += p.mass;
  }
  return moment / mass;
}

// The rotation vector of R_b·R_aᵀ: the angle turned from a to b, about world axes.
Eigen::Vector3d RotationBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::AngleAxisd turn(b * a.transpose());
  return turn.angle() * turn.axis();
}

struct Case {
  std::string model;  // name or URDF path
  std::string method;
  bool virtual_link = false;
  std::vector<std::string> cartesian_arms;
};

std::string Describe(const Case& c) {
  std::ostringstream out;
  out << c.model << ", " << c.method << (c.virtual_link ? ", with a virtual link" : ", no virtual link");
  for (const auto& arm : c.cartesian_arms) out << ", " << arm << " Cartesian";
  return out.str();
}

// The smallest singular value of the 6 × 6 point Jacobian of a leg (its own columns), from the
// model's point Jacobian: near zero, the leg is stretched or folded (a singular configuration).
double LegConditioning(const KinematicModel& model, const KinematicData& d, const SectionDescription& leg) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model.num_joints());
  CalcPointJacobian(model, d, model.robot().FindLink(leg.end_link), Eigen::Vector3d::Zero(), &J);
  Eigen::MatrixXd Jleg(6, 6);
  for (int k = 0; k < 6; ++k) Jleg.col(k) = J.col(model.robot().FindActuated(leg.joints[k]));
  const Eigen::VectorXd sigma = Eigen::JacobiSVD<Eigen::MatrixXd>(Jleg).singularValues();
  return sigma.minCoeff();
}

void CheckResolver(const Case& c) {
  SCOPED_TRACE(Describe(c));
  const RobotModel robot = LoadRobotModel(c.model);
  const KinematicModel model(robot.robot);
  BuildContext context;
  context.robot_model = &robot;
  context.key = "controller.com_zmp";
  BodyResolverOptions options;
  options.method = c.method;
  options.support_leg = "right_leg";
  options.cartesian_arms = c.cartesian_arms;
  options.damping = 0.0;
  const BodyResolver resolver(robot, model, options, context);
  auto work = resolver.AllocateWork();

  std::vector<PointMass> extra;
  if (c.virtual_link) {
    const HandDescription& hand = robot.description.payload_hands.at(0);
    extra.push_back({robot.robot.FindLink(hand.link), 2.0, hand.basket});
  }
  std::vector<int> still = {resolver.support_foot_link(), resolver.other_foot_link()};
  for (const auto& arm : c.cartesian_arms) {
    for (const auto& s : robot.description.sections) {
      if (s.name == arm) still.push_back(robot.robot.FindLink(s.end_link));
    }
  }
  const SectionDescription* legs[2] = {nullptr, nullptr};
  for (const auto& s : robot.description.sections) {
    if (s.kind == "leg") (legs[0] == nullptr ? legs[0] : legs[1]) = &s;
  }
  ASSERT_NE(legs[1], nullptr);

  std::mt19937_64 rng(20071207);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::VectorXd standing = InitialPosture(robot);
  const int n = model.num_joints();
  KinematicData d(model), plus(model), minus(model);
  int checked = 0, rejected = 0;
  double worst_com = 0.0, worst_still = 0.0;  // the largest differences seen, printed at the end
  while (checked < 5) {
    // Every joint up to 0.3 rad from the standing posture, inside its limits; the base anywhere,
    // tilted up to 0.2 rad.
    Eigen::VectorXd q(n);
    for (int j = 0; j < n; ++j) {
      const JointDescription& joint = robot.robot.joints[robot.robot.actuated[j]];
      q[j] = std::clamp(standing[j] + 0.3 * unit(rng), joint.lower, joint.upper);
    }
    const Pose base = Pose::FromXyzRpy(Eigen::Vector3d(unit(rng), unit(rng), 0.8 + 0.1 * unit(rng)),
                                       Eigen::Vector3d(0.2 * unit(rng), 0.2 * unit(rng), unit(rng)));
    UpdateKinematics(model, q, base, &d);
    UpdateCenterOfMass(model, extra, &d);
    // Away from singularities: neither leg stretched or folded.
    if (std::min(LegConditioning(model, d, *legs[0]), LegConditioning(model, d, *legs[1])) < 0.05) {
      ASSERT_LT(++rejected, 100) << "no configuration away from singularities in 100 draws";
      continue;
    }
    const Eigen::Vector3d com_velocity(0.05 * unit(rng), 0.05 * unit(rng), 0.02 * unit(rng));
    const Eigen::Vector3d omega(0.1 * unit(rng), 0.1 * unit(rng), 0.1 * unit(rng));
    // A posture away from q, so that the null-space posture task of a 7-joint arm (MECoM) or of
    // every joint (whole body) is active too.
    Eigen::VectorXd q_posture = q;
    for (int j = 0; j < n; ++j) q_posture[j] += 0.1 * unit(rng);
    const BodyResolution& r = resolver.Resolve(d, com_velocity, omega, q_posture, q, work.get());
    ASSERT_TRUE(r.joint_velocity.allFinite());

    // The model moved by ±h along (ẋ_o, q̇): root position p_o ± h·v_o, orientation exp(±h·ω_o)·R_o.
    const Eigen::Vector3d v_o = r.base_twist.head<3>(), w_o = r.base_twist.tail<3>();
    auto moved = [&](double h, KinematicData* out) {
      Pose b = base;
      b.translation += h * v_o;
      if (w_o.norm() > 0) {
        b.rotation = Eigen::AngleAxisd(h * w_o.norm(), w_o.normalized()).toRotationMatrix() * base.rotation;
      }
      UpdateKinematics(model, q + h * r.joint_velocity, b, out);
    };
    moved(kStep, &plus);
    moved(-kStep, &minus);
    const Eigen::Vector3d com_rate = (CenterOfMass(model, plus, extra) - CenterOfMass(model, minus, extra)) / (2 * kStep);
    worst_com = std::max(worst_com, (com_rate - com_velocity).norm());
    EXPECT_LT((com_rate - com_velocity).norm(), kTolerance)
        << "CoM velocity " << com_rate.transpose() << " for " << com_velocity.transpose() << ", difference "
        << (com_rate - com_velocity).transpose() << " (configuration " << checked << ")";
    const int root = resolver.root_link();
    const Eigen::Vector3d pelvis_rate = RotationBetween(minus.pose[root].rotation, plus.pose[root].rotation) / (2 * kStep);
    EXPECT_LT((pelvis_rate - omega).norm(), kTolerance)
        << "pelvis angular velocity " << pelvis_rate.transpose() << " for " << omega.transpose();
    for (int link : still) {
      const Eigen::Vector3d v = (plus.pose[link].translation - minus.pose[link].translation) / (2 * kStep);
      const Eigen::Vector3d w = RotationBetween(minus.pose[link].rotation, plus.pose[link].rotation) / (2 * kStep);
      worst_still = std::max({worst_still, v.norm(), w.norm()});
      EXPECT_LT(v.norm(), kTolerance) << robot.robot.links[link].name << " moves at " << v.transpose() << " m/s";
      EXPECT_LT(w.norm(), kTolerance) << robot.robot.links[link].name << " turns at " << w.transpose() << " rad/s";
    }
    ++checked;
  }
  std::cout << Describe(c) << ": CoM velocity off by up to " << worst_com << " m/s, feet (and hands) moving up to "
            << worst_still << " m/s or rad/s; " << rejected << " near-singular draws\n";
}

std::vector<std::string> Models() {
  std::vector<std::string> models = {"mahru"};
  if (std::filesystem::exists(kJvrc1)) models.push_back(kJvrc1);
  return models;
}

TEST(Mecom, ResolvedVelocitiesGiveTheCommandedCoMVelocityWithTheFeetStill) {
  if (!std::filesystem::exists(kJvrc1)) std::cout << "JVRC-1 not found (" << kJvrc1 << "): Mahru only\n";
  for (const auto& m : Models()) {
    for (bool virtual_link : {false, true}) {
      CheckResolver({m, "mecom", virtual_link, {}});
    }
  }
}

// An arm held in Cartesian space (a 7-joint arm on JVRC-1: its posture task in the null space)
// keeps its hand still too.
TEST(Mecom, ACartesianArmKeepsItsHandStill) {
  for (const auto& m : Models()) CheckResolver({m, "mecom", true, {"left_arm"}});
}

TEST(WholeBodyResolver, ResolvedVelocitiesGiveTheCommandedCoMVelocityWithTheFeetStill) {
  for (const auto& m : Models()) {
    for (bool virtual_link : {false, true}) CheckResolver({m, "whole_body", virtual_link, {}});
  }
}

}  // namespace
}  // namespace counterpoise
