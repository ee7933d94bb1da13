#include "core/model/kinematics.h"

#include <Eigen/Geometry>

#include "core/framework/errors.h"

namespace counterpoise {

KinematicModel::KinematicModel(const RobotDescription& robot) : robot_(&robot) {
  links_.resize(robot.links.size());
  actuated_.resize(robot.actuated.size());
  std::vector<int> actuated_index(robot.joints.size(), -1);
  for (std::size_t a = 0; a < robot.actuated.size(); ++a) {
    actuated_index[robot.actuated[a]] = static_cast<int>(a);
    actuated_[a] = robot.joints[robot.actuated[a]].child_link;
  }
  for (std::size_t l = 0; l < robot.links.size(); ++l) {
    Link& link = links_[l];
    const auto& desc = robot.links[l];
    if (desc.inertial) {
      link.mass = desc.inertial->mass;
      link.com = desc.inertial->com;
    }
    mass_ += link.mass;
    if (desc.parent_joint >= 0) {
      const JointDescription& joint = robot.joints[desc.parent_joint];
      link.parent = joint.parent_link;
      link.joint = actuated_index[desc.parent_joint];
      link.type = joint.type;
      link.origin = joint.origin;
      link.axis = joint.axis.normalized();
    }
  }
  // Parents first: a breadth-first walk from the root.
  order_.push_back(robot.root_link);
  for (std::size_t i = 0; i < order_.size(); ++i) {
    for (int j : robot.links[order_[i]].child_joints) order_.push_back(robot.joints[j].child_link);
  }
  CP_CHECK(order_.size() == links_.size(), "the robot description is a tree");
}

KinematicData::KinematicData(const KinematicModel& model)
    : pose(model.num_links()),
      joint_axis(3, model.num_joints()),
      joint_origin(3, model.num_joints()),
      subtree_mass(model.num_links(), 0.0),
      subtree_moment(model.num_links(), Eigen::Vector3d::Zero()),
      com_jacobian(3, model.num_joints()) {}

void UpdateKinematics(const KinematicModel& model, const Eigen::VectorXd& q, const Pose& base,
                      KinematicData* data) {
  CP_CHECK(q.size() == model.num_joints(), "one angle per actuated joint");
  for (int l : model.order()) {
    const KinematicModel::Link& link = model.link(l);
    if (link.parent < 0) {
      data->pose[l] = base;
      continue;
    }
    const Pose& parent = data->pose[link.parent];
    Pose& pose = data->pose[l];
    // Joint frame in the world, then the joint's own motion about/along its axis.
    pose.rotation.noalias() = parent.rotation * link.origin.rotation;
    pose.translation.noalias() = parent.rotation * link.origin.translation;
    pose.translation += parent.translation;
    if (link.joint < 0) continue;
    const Eigen::Vector3d axis_world = pose.rotation * link.axis;
    data->joint_axis.col(link.joint) = axis_world;
    data->joint_origin.col(link.joint) = pose.translation;
    const double v = q[link.joint];
    if (link.type == JointType::kPrismatic) {
      pose.translation += v * axis_world;
    } else {
      pose.rotation = Eigen::AngleAxisd(v, axis_world).toRotationMatrix() * pose.rotation;
    }
  }
}

void UpdateSubtrees(const KinematicModel& model, const std::vector<PointMass>& extra, KinematicData* data) {
  const auto& order = model.order();
  for (int l : order) {
    const KinematicModel::Link& link = model.link(l);
    data->subtree_mass[l] = link.mass;
    data->subtree_moment[l] = link.mass * (data->pose[l] * link.com);
  }
  for (const PointMass& p : extra) {
    if (p.link < 0 || p.mass == 0.0) continue;
    data->subtree_mass[p.link] += p.mass;
    data->subtree_moment[p.link] += p.mass * (data->pose[p.link] * p.position);
  }
  // Leaves first: each link hands its subtree to its parent.
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const int parent = model.link(*it).parent;
    if (parent < 0) continue;
    data->subtree_mass[parent] += data->subtree_mass[*it];
    data->subtree_moment[parent] += data->subtree_moment[*it];
  }
}

void UpdateCenterOfMass(const KinematicModel& model, const std::vector<PointMass>& extra,
                        KinematicData* data) {
  UpdateSubtrees(model, extra, data);
  const int root = model.order().front();
  data->mass = data->subtree_mass[root];
  data->com = data->subtree_moment[root] / data->mass;
  // v_G = v_o + ω_o × (p_G − p_o) = v_o − [(p_G − p_o)×] ω_o.
  const Eigen::Vector3d r = data->com - data->pose[root].translation;
  data->com_base_jacobian.leftCols<3>().setIdentity();
  data->com_base_jacobian.rightCols<3>() = -Skew(r);
  for (int j = 0; j < model.num_joints(); ++j) {
    const int l = model.joint_link(j);
    const double m = data->subtree_mass[l];
    const Eigen::Vector3d a = data->joint_axis.col(j);
    if (model.link(l).type == JointType::kPrismatic) {
      data->com_jacobian.col(j) = a * (m / data->mass);
    } else {
      // a × (c − o)·m = a × (moment − m·o)
      data->com_jacobian.col(j) =
          a.cross(data->subtree_moment[l] - m * data->joint_origin.col(j)) / data->mass;
    }
  }
}

void CalcPointJacobian(const KinematicModel& model, const KinematicData& data, int link,
                       const Eigen::Vector3d& point, Eigen::Matrix<double, 6, Eigen::Dynamic>* jacobian) {
  jacobian->setZero(6, model.num_joints());
  const Eigen::Vector3d p = data.pose[link] * point;
  for (int l = link; l >= 0; l = model.link(l).parent) {
    const int j = model.link(l).joint;
    if (j < 0) continue;
    const Eigen::Vector3d a = data.joint_axis.col(j);
    if (model.link(l).type == JointType::kPrismatic) {
      jacobian->col(j).head<3>() = a;
    } else {
      jacobian->col(j).head<3>() = a.cross(p - data.joint_origin.col(j));
      jacobian->col(j).tail<3>() = a;
    }
  }
}

RigidBodyInertia CalcSubtreeInertia(const KinematicModel& model, const KinematicData& data, int link,
                                    const Pose& frame_in_link) {
  RigidBodyInertia total;
  total.mass = data.subtree_mass[link];
  if (total.mass <= 0) return total;
  const Pose world_to_frame = (data.pose[link] * frame_in_link).Inverse();
  total.com = world_to_frame * Eigen::Vector3d(data.subtree_moment[link] / total.mass);
  const RobotDescription& robot = model.robot();
  for (int l = 0; l < model.num_links(); ++l) {
    if (!IsInSubtree(robot, link, l) || !robot.links[l].inertial) continue;
    const LinkInertial& in = *robot.links[l].inertial;
    const Eigen::Matrix3d R = world_to_frame.rotation * data.pose[l].rotation;
    total.inertia += R * in.inertia * R.transpose() +
                     ParallelAxisShift(in.mass, world_to_frame * (data.pose[l] * in.com) - total.com);
  }
  return total;
}

RigidBodyInertia CalcDistalInertia(const RobotDescription& robot, int link, const Pose& sensor_in_link,
                                   const Eigen::VectorXd& q) {
  const KinematicModel model(robot);
  KinematicData data(model);
  UpdateKinematics(model, q, Pose(), &data);
  UpdateSubtrees(model, {}, &data);
  return CalcSubtreeInertia(model, data, link, sensor_in_link);
}

std::vector<Pose> CalcLinkPoses(const RobotDescription& robot, const Eigen::VectorXd& q_actuated,
                                const Pose& root_pose) {
  CP_CHECK(q_actuated.size() == static_cast<Eigen::Index>(robot.actuated.size()),
           "expected " + std::to_string(robot.actuated.size()) + " joint positions for " + robot.name +
               ", found " + std::to_string(q_actuated.size()));
  const KinematicModel model(robot);
  KinematicData data(model);
  UpdateKinematics(model, q_actuated, root_pose, &data);
  return data.pose;
}

Eigen::Vector3d CalcCenterOfMass(const RobotDescription& robot, const Eigen::VectorXd& q_actuated,
                                 const Pose& root_pose) {
  const KinematicModel model(robot);
  KinematicData data(model);
  UpdateKinematics(model, q_actuated, root_pose, &data);
  UpdateCenterOfMass(model, {}, &data);
  return data.com;
}

bool JointMovesLink(const KinematicModel& model, int joint, int link) {
  for (int l = link; l >= 0; l = model.link(l).parent) {
    if (model.link(l).joint == joint) return true;
  }
  return false;
}

}  // namespace counterpoise
