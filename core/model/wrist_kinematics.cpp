#include "core/model/wrist_kinematics.h"

#include <cmath>
#include <cstdlib>

#include "core/framework/errors.h"

namespace counterpoise {

WristSample WristKinematics::Update(double t, const Wrench& wrench, const KinematicData& data,
                                   const Eigen::VectorXd& qd, const ImuSample& imu) {
  const KinematicModel& model = *model_.model;
  const Pose& imu_pose = data.pose[model_.imu_link];
  const Eigen::Matrix3d R_WI = imu.orientation.toRotationMatrix();
  const Pose sensor = data.pose[model_.sensor_link] * model_.sensor_in_link;

  Eigen::Matrix<double, 6, 1> v_s, v_i;
  CalcPointJacobian(model, data, model_.sensor_link, model_.sensor_in_link.translation, &jacobian_);
  v_s.noalias() = jacobian_ * qd;
  CalcPointJacobian(model, data, model_.imu_link, Eigen::Vector3d::Zero(), &jacobian_);
  v_i.noalias() = jacobian_ * qd;
  // The gyro measures the IMU link's angular velocity; take out the joints between it and the root.
  const Eigen::Vector3d omega_root = R_WI * imu.angular_velocity - v_i.tail<3>();
  const Eigen::Vector3d g_world(0, 0, -model_.gravity);

  Tick now;
  now.t = t;
  now.wrench = wrench;
  now.R_WS = sensor.rotation;
  now.omega = omega_root + v_s.tail<3>();
  now.relvel = omega_root.cross(sensor.translation - imu_pose.translation) + v_s.head<3>() - v_i.head<3>();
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
