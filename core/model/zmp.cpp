#include "core/model/zmp.h"

namespace counterpoise {

Wrench CalcFloorWrench(const AnkleSensorReading& a, const Eigen::Vector3d& gravity) {
  const Eigen::Matrix3d& R = a.sensor_in_world.rotation;
  const Eigen::Vector3d weight = a.foot_mass * gravity;
  Wrench floor;
  floor.force = R * a.wrench.force - weight;
  floor.torque = R * a.wrench.torque - (a.foot_com - a.sensor_in_world.translation).cross(weight);
  return floor;
}

Zmp CalcZmpFromAnkleSensors(const std::vector<AnkleSensorReading>& ankles,
                            const Eigen::Vector3d& gravity, double min_normal_force) {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (const auto& a : ankles) {
    const Eigen::Vector3d& p = a.sensor_in_world.translation;
    const Wrench floor = CalcFloorWrench(a, gravity);
    force += floor.force;
    moment += floor.torque + p.cross(floor.force);
  }
  Zmp zmp;
  zmp.normal_force = force.z();
  zmp.valid = force.z() >= min_normal_force;
  if (zmp.valid) zmp.position = Eigen::Vector2d(-moment.y() / force.z(), moment.x() / force.z());
  return zmp;
}

}  // namespace counterpoise
