#include "core/model/wrist_kinematics.h"

#include <cmath>
#include <cstdlib>

#include "core/framework/errors.h"

namespace counterpoise {

RelativeVelocity CalcRelativeVelocity(const RobotDescription& robot, const std::vector<Pose>& poses, int link,
                                      const Eigen::Vector3d& point, const Eigen::VectorXd& qd) {
  RelativeVelocity v;
  for (int l = link; l >= 0 && robot.links[l].parent_joint >= 0;) {
    const int j = robot.links[l].parent_joint;
    const JointDescription& joint = robot.joints[j];
    if (joint.moves()) {
      const int index = robot.FindActuated(joint.name);
      CP_CHECK(index >= 0 && index < qd.size(), "a moving joint without a velocity: " + joint.name);
      // The joint frame is the child frame at q = 0 and the motion keeps the axis, so the axis in
      // root axes is the child's rotation times the axis, through the child's origin.
      const Pose& child = poses[joint.child_link];
      const Eigen::Vector3d z = child.rotation * joint.axis;
      if (joint.type == JointType::kPrismatic) {
        v.linear += z * qd[index];
      } else {
        v.angular += z * qd[index];
        v.linear += z.cross(point - child.translation) * qd[index];
      }
    }
    l = joint.parent_link;
  }
  return v;
}

RigidBodyInertia CalcDistalInertia(const RobotDescription& robot, int link, const Pose& sensor_in_link,
                                   const Eigen::VectorXd& q) {
  const std::vector<Pose> poses = CalcLinkPoses(robot, q);
  const Pose world_to_sensor = (poses[link] * sensor_in_link).Inverse();
  RigidBodyInertia total;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (std::size_t l = 0; l < robot.links.size(); ++l) {
    if (!IsInSubtree(robot, link, static_cast<int>(l)) || !robot.links[l].inertial) continue;
    const LinkInertial& in = *robot.links[l].inertial;
    total.mass += in.mass;
    moment += in.mass * (world_to_sensor * (poses[l] * in.com));
  }
  if (total.mass <= 0) return total;
  total.com = moment / total.mass;
  for (std::size_t l = 0; l < robot.links.size(); ++l) {
    if (!IsInSubtree(robot, link, static_cast<int>(l)) || !robot.links[l].inertial) continue;
    const LinkInertial& in = *robot.links[l].inertial;
    const Eigen::Matrix3d R = world_to_sensor.rotation * poses[l].rotation;
    const Eigen::Vector3d d = world_to_sensor * (poses[l] * in.com) - total.com;
    total.inertia += R * in.inertia * R.transpose() +
                     in.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return total;
}

WristSample WristKinematics::Update(double t, const Wrench& wrench, const JointState& joints, const ImuSample& imu) {
  const RobotDescription& robot = *model_.robot;
  const std::vector<Pose> poses = CalcLinkPoses(robot, joints.q);  // root at the origin
  const Pose& imu_pose = poses[model_.imu_link];
  const Eigen::Matrix3d R_WI = imu.orientation.toRotationMatrix();
  const Eigen::Matrix3d R_WR = R_WI * imu_pose.rotation.transpose();
  const Pose sensor = poses[model_.sensor_link] * model_.sensor_in_link;

  const RelativeVelocity v_s = CalcRelativeVelocity(robot, poses, model_.sensor_link, sensor.translation, joints.qd);
  const RelativeVelocity v_i = CalcRelativeVelocity(robot, poses, model_.imu_link, imu_pose.translation, joints.qd);
  // The gyro measures the IMU link's angular velocity; take out the joints between it and the root.
  const Eigen::Vector3d omega_root = R_WI * imu.angular_velocity - R_WR * v_i.angular;
  const Eigen::Vector3d g_world(0, 0, -model_.gravity);

  Tick now;
  now.t = t;
  now.wrench = wrench;
  now.R_WS = R_WR * sensor.rotation;
  now.omega = omega_root + R_WR * v_s.angular;
  now.relvel = omega_root.cross(R_WR * (sensor.translation - imu_pose.translation)) + R_WR * (v_s.linear - v_i.linear);
  now.accel_imu = R_WI * imu.specific_force + g_world;

  // Derivatives at this tick from it and the two before (fewer at the start).
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero(), relacc = Eigen::Vector3d::Zero();
  const double h1 = now.t - previous_.t, h2 = previous_.t - before_previous_.t;
  if (ticks_ >= 2 && h1 > 0 && h2 > 0) {
    // The derivative at t of the parabola through the three points (uneven steps allowed).
    const double c0 = (2 * h1 + h2) / (h1 * (h1 + h2)), c1 = -(h1 + h2) / (h1 * h2), c2 = h1 / (h2 * (h1 + h2));
    alpha = c0 * now.omega + c1 * previous_.omega + c2 * before_previous_.omega;
    relacc = c0 * now.relvel + c1 * previous_.relvel + c2 * before_previous_.relvel;
  } else if (ticks_ >= 1 && h1 > 0) {
    alpha = (now.omega - previous_.omega) / h1;
    relacc = (now.relvel - previous_.relvel) / h1;
  }
  if (model_.derivative_cutoff_hz > 0 && ticks_ >= 1 && h1 > 0) {
    const double tau = 1.0 / (2.0 * M_PI * model_.derivative_cutoff_hz);
    const double k = h1 / (tau + h1);
    alpha_ += k * (alpha - alpha_);
    relacc_ += k * (relacc - relacc_);
    alpha = alpha_;
    relacc = relacc_;
  } else {
    alpha_ = alpha;
    relacc_ = relacc;
  }
  const Tick& out = now;

  WristSample sample;
  sample.t = out.t;
  sample.wrench = out.wrench;
  sample.gravity = out.R_WS.transpose() * g_world;
  sample.omega = out.R_WS.transpose() * out.omega;
  sample.alpha = out.R_WS.transpose() * alpha;
  sample.accel = out.R_WS.transpose() * (out.accel_imu + relacc);
  sample.has_motion = true;

  if (ticks_ > 0) before_previous_ = previous_;
  previous_ = now;
  ++ticks_;
  return sample;
}

}  // namespace counterpoise
