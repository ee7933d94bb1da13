// A robot as plain data, read once from a URDF: links, joints, axes, limits, inertias, frames.
//
// The plant builds its Simbody system from it, and the controller's kinematic model is built from
// the same description: nothing else parses URDF.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace counterpoise {

/// A rigid transform: rotation and translation, child frame expressed in the parent frame.
struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  /// URDF convention: roll about x, then pitch about y, then yaw about z, all in the fixed frame
  /// (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
  static Pose FromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);
  Pose operator*(const Pose& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return rotation * point + translation; }
  Pose Inverse() const;
};

/// Mass properties of a link, about its CoM, in the link frame.
struct LinkInertial {
  double mass = 0.0;                                   ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       ///< CoM in the link frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   ///< about the CoM, link axes [kg·m²]
};

struct LinkDescription {
  std::string name;
  /// Absent for a link without <inertial> (massless: only allowed where it is welded to, or
  /// carries, something with mass).
  std::optional<LinkInertial> inertial;
  int parent_joint = -1;          ///< index into RobotDescription::joints; -1 for the root
  std::vector<int> child_joints;  ///< indices into RobotDescription::joints, document order
};

enum class JointType { kRevolute, kContinuous, kPrismatic, kFixed };

struct JointDescription {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;  ///< index into RobotDescription::links
  int child_link = -1;
  /// Pose of the joint frame (= the child link frame at q = 0) in the parent link frame.
  Pose origin;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit axis in the joint frame
  double lower = -1e300, upper = 1e300;             ///< position limits (continuous: none)
  double effort = 0.0, velocity = 0.0;              ///< URDF limits; 0 when not given

  bool moves() const { return type != JointType::kFixed; }
};

/// A whole robot. Links and joints keep their URDF document order; `actuated` lists the moving
/// joints in that order (it is the order of every joint vector in Counterpoise).
struct RobotDescription {
  std::string name;
  std::string source;  ///< the file it was read from
  std::vector<LinkDescription> links;
  std::vector<JointDescription> joints;
  int root_link = -1;
  std::vector<int> actuated;  ///< indices into joints

  int FindLink(const std::string& name) const;   ///< -1 if absent
  int FindJoint(const std::string& name) const;  ///< -1 if absent
  /// Index into `actuated` of a moving joint, or -1.
  int FindActuated(const std::string& joint_name) const;
  std::vector<std::string> ActuatedNames() const;
  double TotalMass() const;
};

/// Reads a URDF file. Throws InputError naming the file, the element and the reason for: a
/// missing or unreadable file, an XML or URDF parse error, a joint naming a missing link, a link
/// with two parents or a cycle, zero or negative mass on a moving leaf link, an inertia that is not
/// symmetric positive definite or violates the triangle inequality, a zero joint axis, and
/// lower > upper limits.
RobotDescription LoadUrdf(const std::string& path);

/// The same from URDF text (tests, fuzzing); `source` names it in messages.
RobotDescription ParseUrdf(const std::string& xml, const std::string& source);

/// Total mass of the links at and beyond `link` (its distal side) [kg].
double CalcSubtreeMass(const RobotDescription& robot, int link);

/// True when `link` is `ancestor` or lies beyond it (away from the root).
bool IsInSubtree(const RobotDescription& robot, int ancestor, int link);

}  // namespace counterpoise
