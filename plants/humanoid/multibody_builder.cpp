// URDF → Simbody: see multibody_builder.h.
#include "plants/humanoid/multibody_builder.h"

#include "plants/humanoid/simbody_eigen.h"

namespace counterpoise::humanoid {
namespace {

using SimTK::Transform;
using SimTK::Vec3;

SimTK::Body::Rigid MakeBody(const RobotDescription& robot, int link) {
  const auto& inertial = robot.links[link].inertial;
  if (!inertial || inertial->mass <= 0) return SimTK::Body::Rigid(SimTK::MassProperties(0, Vec3(0), SimTK::Inertia(0)));
  SimTK::Mat33 I;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) I(r, c) = inertial->inertia(r, c);
  const Vec3 com = ToSimTK(inertial->com);
  return SimTK::Body::Rigid(SimTK::MassProperties(
      inertial->mass, com, SimTK::Inertia(I).shiftFromMassCenter(com, inertial->mass)));
}

// Adds the mobilizer of `joint` (and the weld of a sensor's link) and returns the mobilizer.
SimTK::MobilizedBody AddJoint(const RobotDescription& robot, const JointDescription& joint,
                              const std::map<int, Transform>& sensor_mounts, std::vector<SimTK::MobilizedBody>* link_body) {
  SimTK::MobilizedBody& parent = (*link_body)[joint.parent_link];
  const Transform X_PJ = ToSimTK(joint.origin);
  const auto mount = sensor_mounts.find(joint.child_link);
  const bool has_sensor = mount != sensor_mounts.end();
  SimTK::Body child_body =
      has_sensor ? SimTK::Body(SimTK::Body::Massless()) : SimTK::Body(MakeBody(robot, joint.child_link));
  SimTK::MobilizedBody moved;
  const SimTK::UnitVec3 axis(ToSimTK(joint.axis));
  switch (joint.type) {
    case JointType::kRevolute:
    case JointType::kContinuous: {
      const Transform X_axis(SimTK::Rotation(axis, SimTK::ZAxis));
      moved = SimTK::MobilizedBody::Pin(parent, X_PJ * X_axis, child_body, X_axis);
      break;
    }
    case JointType::kPrismatic: {
      const Transform X_axis(SimTK::Rotation(axis, SimTK::XAxis));
      moved = SimTK::MobilizedBody::Slider(parent, X_PJ * X_axis, child_body, X_axis);
      break;
    }
    case JointType::kFixed:
      moved = SimTK::MobilizedBody::Weld(parent, X_PJ, child_body, Transform());
      break;
  }
  if (has_sensor) {
    (*link_body)[joint.child_link] =
        SimTK::MobilizedBody::Weld(moved, mount->second, MakeBody(robot, joint.child_link), mount->second);
  } else {
    (*link_body)[joint.child_link] = moved;
  }
  return moved;
}

}  // namespace

void BuildMultibodyTree(const RobotDescription& robot, const std::map<int, Transform>& sensor_mounts,
                        SimTK::SimbodyMatterSubsystem& matter, std::vector<SimTK::MobilizedBody>* link_body,
                        std::vector<SimTK::MobilizedBody>* joint_mobilizer) {
  // The URDF's joints in an order where every parent comes first.
  link_body->resize(robot.links.size());
  (*link_body)[robot.root_link] =
      SimTK::MobilizedBody::Free(matter.Ground(), Transform(), MakeBody(robot, robot.root_link), Transform());
  joint_mobilizer->resize(robot.joints.size());
  std::vector<int> stack = {robot.root_link};
  while (!stack.empty()) {
    const int link = stack.back();
    stack.pop_back();
    for (auto it = robot.links[link].child_joints.rbegin(); it != robot.links[link].child_joints.rend(); ++it) {
      const JointDescription& joint = robot.joints[*it];
      (*joint_mobilizer)[*it] = AddJoint(robot, joint, sensor_mounts, link_body);
      stack.push_back(joint.child_link);
    }
  }
}

}  // namespace counterpoise::humanoid
