// The kinematics of a wrist F/T sensor frame from what a robot measures: joint positions and
// velocities (encoders) and the pelvis IMU, through the robot description's forward kinematics.
// Never from ground truth. The result fills a WristSample's gravity, accel, omega and alpha.
#pragma once

#include <Eigen/Core>

#include "core/model/payload_math.h"
#include "core/model/robot_description.h"
#include "core/framework/types.h"
#include "core/model/kinematics.h"

namespace counterpoise {

/// Which sensor, on which link, and where the IMU sits: fixed for a robot, shared by runs.
struct WristKinematicsModel {
  const KinematicModel* model = nullptr;
  int sensor_link = -1;  ///< the link just beyond the sensor
  Pose sensor_in_link;   ///< sensor frame in that link's frame
  int imu_link = -1;     ///< the IMU's link (its frame is the IMU frame)
  double gravity = 9.81;
  /// Cut-off of an optional first-order low-pass on the differentiated velocities; 0: none [Hz].
  double derivative_cutoff_hz = 0.0;
};

/// Per-run state: the sensor frame's kinematics, tick by tick.
///
/// ω_S = ω_R + ω_rel with ω_R, the root's angular velocity, from the gyro; the sensor origin's
/// acceleration p̈_S = p̈_I + d/dt(v_S − v_I), with p̈_I = R_WI·(specific force) + g_W from the
/// accelerometer at the IMU origin and v_S − v_I = ω_R × (p_S − p_I) + v_S,rel − v_I,rel from the
/// encoders, where (v_rel; ω_rel) = J·q̇ is a point's twist with the base held (CalcPointJacobian). α_S and d/dt(v_S − v_I) are second-order backward differences of the measured
/// velocities, (3·v_k − 4·v_k−1 + v_k−2) / (2·dt): a plain backward difference lags by half a tick,
/// which at 250 Hz and 2.5 Hz shaking is a 3 % error in the inertial terms, while this one has no
/// lag and is exact to (ω·dt)²/3 on a sinusoid. The first two ticks use fewer points. Encoder
/// velocity noise is amplified by about 2.5/dt: with noisy encoders set derivative_cutoff_hz (a
/// first-order low-pass, which lags).
class WristKinematics {
 public:
  explicit WristKinematics(const WristKinematicsModel& model)
      : model_(model), jacobian_(6, model.model->num_joints()) {}

  /// The wrist sample of tick t from its measurements, has_motion set: `data` holds the robot
  /// model's kinematics at the measured joint positions and the floating-base estimate
  /// (UpdateKinematics), `qd` the measured joint velocities. Allocates nothing.
  WristSample Update(double t, const Wrench& wrench, const KinematicData& data, const Eigen::VectorXd& qd,
                     const ImuSample& imu);

 private:
  struct Tick {
    double t = 0.0;
    Wrench wrench;
    Eigen::Matrix3d R_WS = Eigen::Matrix3d::Identity();
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();   // world axes
    Eigen::Vector3d relvel = Eigen::Vector3d::Zero();  // v_S − v_I, world axes
    Eigen::Vector3d accel_imu = Eigen::Vector3d::Zero();
  };

  WristKinematicsModel model_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian_;
  int ticks_ = 0;
  Tick previous_, before_previous_;
  Eigen::Vector3d alpha_ = Eigen::Vector3d::Zero();   // filtered, world axes
  Eigen::Vector3d relacc_ = Eigen::Vector3d::Zero();  // filtered, world axes
};

}  // namespace counterpoise
