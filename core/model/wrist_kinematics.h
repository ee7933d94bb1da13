// The kinematics of a wrist F/T sensor frame from what a robot measures: joint positions and
// velocities (encoders) and the pelvis IMU, through the robot description's forward kinematics.
// Never from ground truth. The result fills a WristSample's gravity, accel, omega and alpha.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/model/payload_math.h"
#include "core/model/robot_description.h"
#include "core/framework/types.h"

namespace counterpoise {

/// Which sensor, on which link, and where the IMU sits: fixed for a robot, shared by runs.
struct WristKinematicsModel {
  const RobotDescription* robot = nullptr;
  int sensor_link = -1;  ///< the link just beyond the sensor
  Pose sensor_in_link;   ///< sensor frame in that link's frame
  int imu_link = -1;     ///< the IMU's link (its frame is the IMU frame)
  double gravity = 9.81;
  /// Cut-off of an optional first-order low-pass on the differentiated velocities; 0: none [Hz].
  double derivative_cutoff_hz = 0.0;
};

/// Pose and velocity of a link point relative to the root link, in root axes, for joint
/// velocities `qd` (order of robot.actuated): v = Σ z_j × (p − o_j)·q̇_j (revolute), z_j·q̇_j
/// (prismatic); ω = Σ z_j·q̇_j over the moving joints between the root and `link`.
struct RelativeVelocity {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
};
RelativeVelocity CalcRelativeVelocity(const RobotDescription& robot, const std::vector<Pose>& poses_in_root,
                                      int link, const Eigen::Vector3d& point_in_root, const Eigen::VectorXd& qd);

/// Mass properties of everything at and beyond `link` (the distal side of a sensor on its inboard
/// joint), in the sensor frame `sensor_in_link`, at joint positions `q` (for moving joints beyond).
RigidBodyInertia CalcDistalInertia(const RobotDescription& robot, int link, const Pose& sensor_in_link,
                                   const Eigen::VectorXd& q);

/// Per-run state: the sensor frame's kinematics, tick by tick.
///
/// ω_S = ω_R + R_WR·ω_rel with ω_R, the root's angular velocity, from the gyro; the sensor
/// origin's acceleration p̈_S = p̈_I + d/dt(v_S − v_I), with p̈_I = R_WI·(specific force) + g_W from
/// the accelerometer at the IMU origin and v_S − v_I = ω_R × (p_S − p_I) + R_WR·(v_S,rel − v_I,rel)
/// from the encoders. α_S and d/dt(v_S − v_I) are second-order backward differences of the measured
/// velocities, (3·v_k − 4·v_k−1 + v_k−2) / (2·dt): a plain backward difference lags by half a tick,
/// which at 250 Hz and 2.5 Hz shaking is a 3 % error in the inertial terms, while this one has no
/// lag and is exact to (ω·dt)²/3 on a sinusoid. The first two ticks use fewer points. Encoder
/// velocity noise is amplified by about 2.5/dt: with noisy encoders set derivative_cutoff_hz (a
/// first-order low-pass, which lags).
class WristKinematics {
 public:
  explicit WristKinematics(const WristKinematicsModel& model) : model_(model) {}

  /// The wrist sample of tick t from its measurements, has_motion set.
  WristSample Update(double t, const Wrench& wrench, const JointState& joints, const ImuSample& imu);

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
  int ticks_ = 0;
  Tick previous_, before_previous_;
  Eigen::Vector3d alpha_ = Eigen::Vector3d::Zero();   // filtered, world axes
  Eigen::Vector3d relacc_ = Eigen::Vector3d::Zero();  // filtered, world axes
};

}  // namespace counterpoise
