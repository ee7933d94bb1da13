// The drawable geometry of a URDF's links: what a picture of the robot shows (counterpoise view).
// Dynamics never read it.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/model/robot_description.h"

namespace counterpoise {

/// One <visual> (or <collision>) geometry of a link.
struct LinkShape {
  enum class Kind { kBox, kCylinder, kSphere, kMesh };
  Kind kind = Kind::kBox;
  /// Box: the sides; cylinder: radius, radius, length (along the shape's z); sphere: the radius
  /// three times; mesh: its scale.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  std::string mesh;  ///< the mesh's file name as the URDF gives it
  Pose origin;       ///< shape frame in the link frame
};

/// Each link's <visual> geometry, or its <collision> geometry where it has no visual; links
/// with neither are absent. Throws InputError for a file that cannot be read or parsed.
std::map<std::string, std::vector<LinkShape>> ReadLinkShapes(const std::string& urdf_path);

}  // namespace counterpoise
