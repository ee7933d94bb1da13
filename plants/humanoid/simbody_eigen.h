// Conversions between the model's Eigen types and Simbody's. Separate so that every part of the
// plant converts the same way, and the SDK's types never need Simbody.
#pragma once

#include <Simbody.h>

#include <Eigen/Core>

#include "core/model/robot_description.h"

namespace counterpoise::humanoid {

inline SimTK::Vec3 ToSimTK(const Eigen::Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d ToEigen(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

inline SimTK::Transform ToSimTK(const Pose& pose) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = pose.rotation(r, c);
  return SimTK::Transform(SimTK::Rotation(m, true), ToSimTK(pose.translation));
}

inline Pose ToPose(const SimTK::Transform& X) {
  Pose pose;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) pose.rotation(r, c) = X.R()[r][c];
  pose.translation = ToEigen(X.p());
  return pose;
}

}  // namespace counterpoise::humanoid
