// What the host computes from a plant's raw readings before an estimator or a controller sees
// them, through the robot model and never ground truth (docs/architecture.md, "One control tick"):
//
//   raw readings → screen → floating-base estimate → wrist kinematics → ZMP → estimators
//   → estimate gate → controller
//
// A plant reports encoders, the IMU, raw F/T wrenches in sensor frames and time stamps only, so a
// real robot's Plant has nothing else to compute. HostSensing fills SensorSnapshot::base, ::zmp
// and ::wrists; the estimate gate keeps an estimator's last valid estimate for a while and then
// gives it up, once per hand.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/framework/config.h"
#include "core/model/kinematics.h"
#include "core/model/model_description.h"
#include "core/framework/types.h"
#include "core/model/wrist_kinematics.h"
#include "core/model/zmp.h"

namespace counterpoise {

/// Moves the raw readings of a fresh snapshot (t, joints, imu, force_torque) into `into`, whose
/// host-side fields (base, zmp, wrists) keep their storage from tick to tick: moves allocate
/// nothing, so neither does the host's sensing that fills them.
void TakeRawReadings(SensorSnapshot&& raw, SensorSnapshot* into);

/// The host's sensing for one run of a plant: built once (it sizes everything then), updated every
/// tick without allocating.
///
/// Floating-base estimate: the root's orientation is the IMU's, R_WR = R_WI·R_IRᵀ with R_IR from
/// the encoders; its position follows from the support foot, which stays where it was put:
/// p_R = p_F − R_WR·p_F,R (p_F,R the foot's position relative to the root, from the encoders). At
/// the first tick the world is the one the robot stands in (CalcStandingRootPose: the root above
/// x = y = 0, the soles on z = 0) and the support foot is the one the floor pushes hardest. The
/// support foot changes (and is re-anchored where the estimate puts it then, so the base does not
/// jump) when the floor's normal force on it falls below the ZMP's contact threshold while another
/// foot carries more than that: standing, it never changes; walking, it changes at every step.
///
/// ZMP: CalcZmpFromAnkleSensors on every foot's ankle sensor, its pose and the foot's mass and CoM
/// all from the robot model at the measured joint positions and the base estimate, plus the
/// plant's force plates (PlantInfo::force_plates, fixed in the world).
///
/// Wrist samples: one per PlantInfo::wrist_sensors entry, by WristKinematics from the same model
/// kinematics; the sample's time is the F/T reading's stamp and it is saturated when the reading is.
///
/// Without a robot model (RobotModel null) only force plates give a ZMP; base stays invalid and
/// wrists empty.
class HostSensing {
 public:
  HostSensing(const PlantInfo& info, const RobotModel* robot);
  HostSensing(const HostSensing&) = delete;
  HostSensing& operator=(const HostSensing&) = delete;

  /// Fills s->base, s->zmp and s->wrists from the (screened) raw readings of `s`.
  void Update(SensorSnapshot* s);

  /// The floor's normal force on each foot at the last update, order of the model's feet [N].
  const std::vector<double>& foot_normal_forces() const { return normal_force_; }

 private:
  struct Foot {
    int link = -1;
    int sensor = -1;  // index into the snapshot's force_torque; -1: no ankle sensor
    Pose sensor_in_link;
  };
  struct Wrist {
    int sensor = -1;  // index into the snapshot's force_torque
    WristKinematics kinematics;
  };

  void UpdateBase(SensorSnapshot* s);
  // Fills the ankle readings and the feet's normal forces from world_; returns the most loaded
  // foot with a sensor, or -1.
  int ReadFeet(const SensorSnapshot& s);

  const RobotModel* robot_;
  Eigen::Vector3d gravity_;
  std::unique_ptr<KinematicModel> model_;  // null without a robot model
  std::unique_ptr<KinematicData> root_frame_, world_;  // root at the origin; root at the estimate
  int imu_link_ = -1;
  std::vector<Foot> feet_;
  std::vector<Wrist> wrists_;
  std::vector<int> plates_;  // per PlantInfo::force_plates: index into force_torque
  std::vector<AnkleSensorReading> ankles_;  // feet with a sensor, then the plates
  std::vector<double> normal_force_;
  int support_ = -1;
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();  // the support foot in the world
};

/// How long an estimate may stand after the estimator stopped giving valid ones.
struct EstimateGateConfig {
  double timeout = 1.0;  ///< [s]

  template <class A>
  void Visit(A& a) {
    a("timeout", timeout,
      Doc("after this long without a valid estimate (having had one), a hand's estimate is given up "
          "(invalid: the controller does not augment) until a valid estimate returns [s]").Min(0));
  }
};

/// Per-hand state of the estimate gate.
struct EstimateGateState {
  PayloadEstimate held;       ///< the last valid estimate
  double invalid_since = -1;  ///< first tick of the current run of invalid estimates; -1: valid
  bool fallback = false;      ///< timeout passed: the estimate is given up
};

/// The estimate a controller gets for one hand at time t: the last valid estimate until `timeout`
/// has passed without one, then an invalid one until a valid estimate returns; before the first
/// valid estimate, the estimator's own. Logs once when it gives an estimate up and once when a
/// valid one returns (`hand` names the wrist sensor). Allocates nothing on the normal path.
PayloadEstimate GateEstimate(const EstimateGateConfig& config, const std::string& hand, double t,
                             const PayloadEstimate& estimate, EstimateGateState* state);

}  // namespace counterpoise
