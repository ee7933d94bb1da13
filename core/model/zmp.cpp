#include "core/model/zmp.h"

namespace counterpoise {

Zmp CalcZmpFromAnkleSensors(const std::vector<AnkleSensorReading>& ankles,
                            const Eigen::Vector3d& gravity, double min_normal_force) {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  for (const auto& a : ankles) {
    const Eigen::Matrix3d& R = a.sensor_in_world.rotation;
    const Eigen::Vector3d& p = a.sensor_in_world.translation;
    const Eigen::Vector3d weight = a.foot_mass * gravity;
    const Eigen::Vector3d f = R * a.wrench.force - weight;
    const Eigen::Vector3d n = R * a.wrench.torque - (a.foot_com - p).cross(weight);
    force += f;
    moment += n + p.cross(f);
  }
  Zmp zmp;
  zmp.normal_force = force.z();
  zmp.valid = force.z() >= min_normal_force;
  if (zmp.valid) zmp.position = Eigen::Vector2d(-moment.y() / force.z(), moment.x() / force.z());
  return zmp;
}

}  // namespace counterpoise
