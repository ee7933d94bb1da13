// URDF → Simbody: the mobilized bodies of a robot's tree. Separate because it changes with the
// URDF's joint types and how F/T sensors are mounted, not with what the plant does with the tree.
#pragma once

#include <Simbody.h>

#include <map>
#include <vector>

#include "core/model/robot_description.h"

namespace counterpoise::humanoid {

/// The robot's mobilized bodies in `matter`, root first on a Free mobilizer: by link in
/// `link_body`, and by joint, the mobilizer each joint moves, in `joint_mobilizer`. A link with an
/// F/T sensor on its inboard joint (`sensor_mounts`: the sensor frame in that link, by link) is
/// welded at the sensor frame to a massless mount the joint moves: the weld's reaction is what the
/// sensor measures.
void BuildMultibodyTree(const RobotDescription& robot, const std::map<int, SimTK::Transform>& sensor_mounts,
                        SimTK::SimbodyMatterSubsystem& matter, std::vector<SimTK::MobilizedBody>* link_body,
                        std::vector<SimTK::MobilizedBody>* joint_mobilizer);

}  // namespace counterpoise::humanoid
