// The zero-moment point from ankle force/torque sensors, the feet's own weight compensated.
#pragma once

#include <vector>

#include "core/model/robot_description.h"
#include "core/framework/types.h"

namespace counterpoise {

/// One ankle sensor and the foot below it.
struct AnkleSensorReading {
  Wrench wrench;          ///< what the foot exerts on the sensor, at its origin, sensor axes
  Pose sensor_in_world;   ///< sensor frame in the world
  double foot_mass = 0.0;                                  ///< mass below the sensor [kg]
  Eigen::Vector3d foot_com = Eigen::Vector3d::Zero();     ///< its CoM in the world [m]
};

/// The floor's wrench on one foot at rest, world axes, about the sensor origin: the sensor's
/// reading (the foot's push on the leg) minus the foot's weight at its CoM.
Wrench CalcFloorWrench(const AnkleSensorReading& ankle, const Eigen::Vector3d& gravity);

/// ZMP on the floor z = 0 from the ankle sensors.
///
/// With the feet at rest, the floor's wrench on each foot is the sensor's reading (the foot's
/// push on the leg) minus the foot's weight: W_floor = W_sensor − m_f·g at the foot CoM. Summed
/// over the feet about the world origin, M = Σ (n_i + p_i × f_i), the ZMP is
/// p_x = −M_y / F_z, p_y = M_x / F_z. Invalid when F_z < `min_normal_force`.
Zmp CalcZmpFromAnkleSensors(const std::vector<AnkleSensorReading>& ankles,
                            const Eigen::Vector3d& gravity, double min_normal_force = 10.0);

}  // namespace counterpoise
