// The controller's robot model: kinematics, frame Jacobians, whole-body CoM and CoM Jacobian,
// with point masses added at run time (the held object as a virtual link, eq. 8–9).
//
// Built from the same RobotDescription as the plant, but independent of any simulation: it sees
// joint angles and a base pose, nothing else. Model is const after construction; all results go
// into a Data object of preallocated buffers, so an update allocates nothing (Pinocchio's
// model/data split).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/model/robot_description.h"
#include "core/model/spatial.h"

namespace counterpoise {

/// A point mass attached to a link (the held payload: eq. 8–9 add it to the hand's link).
struct PointMass {
  int link = -1;
  double mass = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< in the link frame
};

class KinematicModel {
 public:
  explicit KinematicModel(const RobotDescription& robot);

  int num_joints() const { return static_cast<int>(actuated_.size()); }
  int num_links() const { return static_cast<int>(links_.size()); }
  double mass() const { return mass_; }
  const RobotDescription& robot() const { return *robot_; }

  struct Link {
    int parent = -1;       ///< parent link, -1 for the root
    int joint = -1;        ///< index of its inboard joint in the actuated list, -1 if fixed/root
    JointType type = JointType::kFixed;
    Pose origin;           ///< joint frame in the parent link frame
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    double mass = 0.0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< in the link frame
  };
  /// Links in an order where every parent comes before its children (index = link index).
  const std::vector<int>& order() const { return order_; }
  const Link& link(int i) const { return links_[i]; }
  /// The link moved by actuated joint j.
  int joint_link(int j) const { return actuated_[j]; }

 private:
  const RobotDescription* robot_;
  std::vector<Link> links_;
  std::vector<int> order_;
  std::vector<int> actuated_;  // actuated joint index -> child link
  double mass_ = 0.0;
};

/// Results of the free functions below; sized for one model, reused every tick.
struct KinematicData {
  explicit KinematicData(const KinematicModel& model);

  std::vector<Pose> pose;                    ///< every link in the world
  Eigen::Matrix3Xd joint_axis;               ///< world axis of each actuated joint
  Eigen::Matrix3Xd joint_origin;             ///< world origin of each actuated joint
  std::vector<double> subtree_mass;          ///< per link: mass at and beyond it (point masses included)
  std::vector<Eigen::Vector3d> subtree_moment;  ///< per link: Σ m·p over the subtree (world)
  double mass = 0.0;                         ///< whole body, point masses included
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd com_jacobian;             ///< ∂com/∂q, base held fixed (3 × joints)
  /// ∂ṗ_G/∂[v_o; ω_o] for the root link's twist (its origin's linear velocity, its angular
  /// velocity, world axes): [I, −[(p_G − p_o)×]], the base block of eq. 3.
  Eigen::Matrix<double, 3, 6> com_base_jacobian = Eigen::Matrix<double, 3, 6>::Zero();
};

/// Forward kinematics: every link pose, joint axes and origins for joint angles q (order of the
/// actuated joints) and the root link at `base`.
void UpdateKinematics(const KinematicModel& model, const Eigen::VectorXd& q, const Pose& base,
                      KinematicData* data);

/// Subtree masses and moments (KinematicData::subtree_mass, subtree_moment) after
/// UpdateKinematics, `extra` point masses counted as parts of their links. Allocates nothing.
void UpdateSubtrees(const KinematicModel& model, const std::vector<PointMass>& extra, KinematicData* data);

/// Whole-body CoM, its 3×n Jacobian with respect to the joint angles (base fixed) and its base
/// block (eq. 3), after UpdateKinematics. Allocates nothing. `extra` point masses (a held object) count as parts of their links, so
/// every joint that carries them sees them in its column. O(n): subtree masses and moments
/// accumulated from the leaves, column j = a_j × (c_j − o_j)·m_j / M for a revolute joint (a_j its
/// axis, o_j its origin, m_j and c_j its subtree's mass and CoM), a_j·m_j / M for a prismatic one.
void UpdateCenterOfMass(const KinematicModel& model, const std::vector<PointMass>& extra,
                        KinematicData* data);

/// 6×n Jacobian of a point fixed in `link` (given in the link frame), base fixed, world axes:
/// rows 0–2 the point's linear velocity, rows 3–5 the link's angular velocity. Only joints between
/// the root and the link have non-zero columns.
void CalcPointJacobian(const KinematicModel& model, const KinematicData& data, int link,
                       const Eigen::Vector3d& point, Eigen::Matrix<double, 6, Eigen::Dynamic>* jacobian);

/// Mass properties of everything at and beyond `link` (the distal side of a sensor on its inboard
/// joint) in the frame `frame_in_link` of that link, after UpdateSubtrees: the subtree's mass and
/// moment give its CoM, each link's inertia is rotated into the frame and shifted to that CoM.
RigidBodyInertia CalcSubtreeInertia(const KinematicModel& model, const KinematicData& data, int link,
                                    const Pose& frame_in_link);

/// The same at joint positions `q` (order of robot.actuated) for a robot description: builds a
/// model and its data (allocates; for set-up and tools, not for a control tick).
RigidBodyInertia CalcDistalInertia(const RobotDescription& robot, int link, const Pose& sensor_in_link,
                                   const Eigen::VectorXd& q);

/// Forward kinematics for a robot description: the pose of every link in the world (indexed like
/// robot.links) for joint positions `q_actuated` (order of robot.actuated) and the root link at
/// `root_pose`, through UpdateKinematics (allocates; for set-up, tools and tests).
std::vector<Pose> CalcLinkPoses(const RobotDescription& robot, const Eigen::VectorXd& q_actuated,
                                const Pose& root_pose = Pose());

/// Whole-body CoM of a robot description at joint positions `q_actuated` and the root at
/// `root_pose`, through UpdateCenterOfMass (allocates; for set-up, tools and tests).
Eigen::Vector3d CalcCenterOfMass(const RobotDescription& robot, const Eigen::VectorXd& q_actuated,
                                 const Pose& root_pose = Pose());

/// True when actuated joint j moves `link` (lies on the path from the root to it).
bool JointMovesLink(const KinematicModel& model, int joint, int link);

}  // namespace counterpoise
