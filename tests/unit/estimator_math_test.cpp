// The wrench relations of core/model/payload_math.h and the wrist kinematics of core/model/wrist_kinematics.h,
// each checked a second, independent way, with explicit tolerances and printed differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/model/model_description.h"
#include "core/model/payload_math.h"
#include "core/model/wrist_kinematics.h"

namespace counterpoise {
namespace {

::testing::AssertionResult Near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return ::testing::AssertionFailure() << "sizes differ";
  for (int r = 0; r < a.rows(); ++r) {
    for (int c = 0; c < a.cols(); ++c) {
      const double d = std::abs(a(r, c) - b(r, c));
      if (!(d <= tol)) {
        return ::testing::AssertionFailure() << "at (" << r << ", " << c << "): " << a(r, c) << " vs " << b(r, c)
                                             << ", difference " << d << " > tolerance " << tol;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

WristSample RandomSample(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  auto v = [&](double s) { return Eigen::Vector3d(s * u(rng), s * u(rng), s * u(rng)); };
  WristSample s;
  s.gravity = v(1).normalized() * 9.81;
  s.accel = v(4);
  s.omega = v(2);
  s.alpha = v(10);
  s.has_motion = true;
  return s;
}

RigidBodyInertia RandomBody(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  RigidBodyInertia b;
  b.mass = 0.5 + 4.5 * std::abs(u(rng));
  b.com = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), -0.2 + 0.05 * u(rng));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(u(rng) * 3, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
  b.inertia = R * Eigen::Vector3d(0.01, 0.02, 0.015).asDiagonal() * R.transpose();
  return b;
}

TEST(PayloadMath, StaticMassAndComRecoverAHangingBody) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 20; ++i) {
    const RigidBodyInertia b = RandomBody(rng);
    const Eigen::Vector3d g = RandomSample(rng).gravity;
    const Wrench w = CalcStaticBodyWrench(b, g);
    EXPECT_NEAR(CalcStaticMass(w.force, g), b.mass, 1e-12);
    EXPECT_NEAR(CalcSignedStaticMass(w.force, g), b.mass, 1e-12);
    // Eq. 7 is the CoM's part perpendicular to gravity.
    const Eigen::Vector3d down = g.normalized();
    const Eigen::Vector3d perpendicular = b.com - down * down.dot(b.com);
    EXPECT_TRUE(Near(CalcStaticCom(w), perpendicular, 1e-12));
  }
  EXPECT_EQ(CalcStaticMass(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero()), 0.0);
  EXPECT_EQ(CalcSignedStaticMass(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::Zero()), 0.0);
  EXPECT_TRUE(Near(CalcStaticCom(Wrench{}), Eigen::Vector3d::Zero(), 0.0));
}

// On an empty hand, eq. 6 as the paper has it reads the noise's magnitude: over 10 000 samples of
// σ = 0.1 N noise its mean is 0.1·E|χ₃|/9.81 ≈ 16 g, always positive; the signed form's mean is
// zero within its standard error, 0.1/9.81/√10 000 ≈ 0.1 g (bound: 5 of them).
TEST(PayloadMath, SignedEq6IsZeroMeanOnAnEmptyHand) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 0.1);
  const Eigen::Vector3d g(0.3, -0.2, -9.8);
  double unsigned_sum = 0, signed_sum = 0;
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d f(noise(rng), noise(rng), noise(rng));
    unsigned_sum += CalcStaticMass(f, g);
    signed_sum += CalcSignedStaticMass(f, g);
  }
  EXPECT_GT(unsigned_sum / n, 0.012) << "unsigned mean " << unsigned_sum / n << " kg";
  EXPECT_LE(std::abs(signed_sum / n), 5 * 0.1 / g.norm() / std::sqrt(n)) << "signed mean " << signed_sum / n << " kg";
}

TEST(PayloadMath, NewtonEulerModelMatchesTheBodyWrenchAndItsJacobianFiniteDifferences) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 20; ++i) {
    const RigidBodyInertia b = RandomBody(rng);
    const WristSample s = RandomSample(rng);
    NewtonEulerParameters p;
    p.mass = b.mass;
    p.com = b.com;
    p.inertia << b.inertia(0, 0), b.inertia(1, 1), b.inertia(2, 2), b.inertia(0, 1), b.inertia(0, 2), b.inertia(1, 2);
    EXPECT_TRUE(Near(InertiaFromVector(p.inertia), b.inertia, 1e-15));
    Eigen::Matrix<double, 6, 4> d_mc;
    Eigen::Matrix<double, 6, 6> d_inertia;
    const Eigen::Matrix<double, 6, 1> model = CalcNewtonEulerWrench(p, s, &d_mc, &d_inertia);
    EXPECT_TRUE(Near(model, ToVector(CalcBodyWrench(b, s)), 1e-12));

    const double h = 1e-6;
    Eigen::Matrix<double, 6, 4> fd_mc;
    for (int k = 0; k < 4; ++k) {
      NewtonEulerParameters plus = p, minus = p;
      (k == 0 ? plus.mass : plus.com[k - 1]) += h;
      (k == 0 ? minus.mass : minus.com[k - 1]) -= h;
      fd_mc.col(k) = (CalcNewtonEulerWrench(plus, s) - CalcNewtonEulerWrench(minus, s)) / (2 * h);
    }
    EXPECT_TRUE(Near(d_mc, fd_mc, 1e-6));
    Eigen::Matrix<double, 6, 6> fd_inertia;
    for (int k = 0; k < 6; ++k) {
      NewtonEulerParameters plus = p, minus = p;
      plus.inertia[k] += h;
      minus.inertia[k] -= h;
      fd_inertia.col(k) = (CalcNewtonEulerWrench(plus, s) - CalcNewtonEulerWrench(minus, s)) / (2 * h);
    }
    EXPECT_TRUE(Near(d_inertia, fd_inertia, 1e-6));
  }
}

TEST(PayloadMath, ToolCompensationLeavesTheObjectsWrench) {
  std::mt19937_64 rng(3);
  const RigidBodyInertia tool = RandomBody(rng), object = RandomBody(rng);
  WristSample s = RandomSample(rng);
  Wrench bias;
  bias.force = Eigen::Vector3d(0.3, -0.2, 0.1);
  bias.torque = Eigen::Vector3d(0.01, 0.02, -0.03);
  const Wrench t = CalcBodyWrench(tool, s), o = CalcBodyWrench(object, s);
  s.wrench.force = t.force + o.force + bias.force;
  s.wrench.torque = t.torque + o.torque + bias.torque;
  const Wrench w = CompensateTool(s, tool, bias);
  EXPECT_TRUE(Near(ToVector(w), ToVector(o), 1e-12));
  // The sum of the two is one rigid body (eq. 8–9 and the parallel-axis theorem).
  const RigidBodyInertia both = CombineMasses(tool, object.mass, object.com);
  RigidBodyInertia point = object;
  point.inertia.setZero();
  RigidBodyInertia tool_and_point = tool;
  const Wrench expected_w = CalcBodyWrench(tool_and_point, s);
  const Wrench point_w = CalcBodyWrench(point, s);
  EXPECT_TRUE(Near(ToVector(CalcBodyWrench(both, s)),
                   ToVector(Wrench{expected_w.force + point_w.force, expected_w.torque + point_w.torque}), 1e-10));
  EXPECT_NEAR(both.mass, tool.mass + object.mass, 1e-12);
  EXPECT_TRUE(Near(both.com, (tool.mass * tool.com + object.mass * object.com) / both.mass, 1e-12));
}

TEST(PayloadMath, TareMeasuresTheMeanOverItsDuration) {
  TareState tare;
  Wrench w;
  for (int k = 0; k < 10; ++k) {
    w.force = Eigen::Vector3d(1 + (k % 2 ? 0.1 : -0.1), 2, 3);
    EXPECT_TRUE(tare.Feed(0.01 * k, w, 0.1)) << k;
  }
  EXPECT_FALSE(tare.Feed(0.1, w, 0.1));
  EXPECT_TRUE(tare.done);
  EXPECT_TRUE(Near(tare.bias.force, Eigen::Vector3d(1, 2, 3), 1e-12));
}

// The sensor frame's kinematics from joint motion, against finite differences of its pose.
TEST(WristKinematics, MatchesFiniteDifferencesOfTheSensorPose) {
  const RobotModel model = LoadRobotModel("mahru");
  const RobotDescription& robot = model.robot;
  const KinematicModel km(robot);
  KinematicData rooted(km), data(km);
  WristKinematicsModel wk;
  wk.model = &km;
  wk.sensor_link = robot.FindLink("r_hand");
  wk.imu_link = robot.FindLink(model.description.pelvis_link);
  const Eigen::VectorXd q0 = InitialPosture(model);
  const int n = static_cast<int>(q0.size());
  Eigen::VectorXd amp = Eigen::VectorXd::Zero(n), freq = Eigen::VectorXd::Zero(n);
  for (const char* j : {"r_shoulder_pitch", "r_elbow", "r_wrist_yaw", "r_wrist_pitch"}) {
    const int i = robot.FindActuated(j);
    ASSERT_GE(i, 0) << j;
    amp[i] = 0.2;
    freq[i] = 1.0 + 0.3 * i / n;
  }
  auto q_at = [&](double t) { return Eigen::VectorXd(q0 + amp.cwiseProduct((2 * M_PI * freq * t).array().sin().matrix())); };
  auto qd_at = [&](double t) {
    return Eigen::VectorXd(amp.cwiseProduct(2 * M_PI * freq).cwiseProduct((2 * M_PI * freq * t).array().cos().matrix()));
  };
  // The pelvis turns at a constant rate about a tilted axis and stands still: gyro and
  // accelerometer report that motion.
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.1, 1).normalized();
  const double rate = 0.3;
  auto R_world_pelvis = [&](double t) { return Eigen::Matrix3d(Eigen::AngleAxisd(rate * t, axis)); };
  auto pose_at = [&](double t) {
    const std::vector<Pose> poses = CalcLinkPoses(robot, q_at(t));
    Pose root;
    root.rotation = R_world_pelvis(t) * poses[wk.imu_link].rotation.transpose();
    return root * poses[wk.sensor_link];
  };
  WristKinematics kinematics(wk);
  const double dt = 0.001;
  WristSample s;
  const double t_check = 0.4567;
  for (double t = t_check - 5 * dt; t <= t_check + 1e-12; t += dt) {
    JointState joints{q_at(t), qd_at(t)};
    ImuSample imu;
    imu.orientation = Eigen::Quaterniond(R_world_pelvis(t));
    imu.angular_velocity = R_world_pelvis(t).transpose() * (rate * axis);
    imu.specific_force = R_world_pelvis(t).transpose() * Eigen::Vector3d(0, 0, 9.81);
    // The base as the host estimates it: oriented by the IMU (its position does not matter here).
    UpdateKinematics(km, joints.q, Pose(), &rooted);
    Pose base;
    base.rotation = R_world_pelvis(t) * rooted.pose[wk.imu_link].rotation.transpose();
    UpdateKinematics(km, joints.q, base, &data);
    s = kinematics.Update(t, Wrench{}, data, joints.qd, imu);
  }
  const double h = 1e-4;
  const Pose p0 = pose_at(t_check), pp = pose_at(t_check + h), pm = pose_at(t_check - h);
  const Eigen::Matrix3d R = p0.rotation;
  const Eigen::Vector3d accel_world = (pp.translation - 2 * p0.translation + pm.translation) / (h * h);
  auto omega_world_at = [&](double t) {
    const Eigen::Matrix3d dR = (pose_at(t + h).rotation - pose_at(t - h).rotation) / (2 * h);
    const Eigen::Matrix3d W = dR * pose_at(t).rotation.transpose();
    return Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0));
  };
  const Eigen::Vector3d omega_world = omega_world_at(t_check);
  const Eigen::Vector3d alpha_world = (omega_world_at(t_check + 10 * h) - omega_world_at(t_check - 10 * h)) / (20 * h);
  EXPECT_TRUE(Near(s.gravity, R.transpose() * Eigen::Vector3d(0, 0, -9.81), 1e-9));
  EXPECT_TRUE(Near(s.omega, R.transpose() * omega_world, 1e-5));
  // Three-point differences at 1 kHz against the exact derivative: (ω·dt)² ≈ 1e-4 relative.
  EXPECT_TRUE(Near(s.alpha, R.transpose() * alpha_world, 2e-3 * std::max(1.0, alpha_world.norm())));
  EXPECT_TRUE(Near(s.accel, R.transpose() * accel_world, 2e-3 * std::max(1.0, accel_world.norm())));
  EXPECT_TRUE(s.has_motion);
}

TEST(WristKinematics, DistalInertiaIsTheSubtreesMass) {
  const RobotModel model = LoadRobotModel("mahru");
  const int hand = model.robot.FindLink("r_hand");
  const RigidBodyInertia tool = CalcDistalInertia(model.robot, hand, Pose(), InitialPosture(model));
  EXPECT_NEAR(tool.mass, CalcSubtreeMass(model.robot, hand), 1e-12);
  EXPECT_LT(tool.com.z(), 0.0) << "hand and basket hang below the wrist";
  EXPECT_GT(tool.inertia.trace(), 0.0);
}

}  // namespace
}  // namespace counterpoise
