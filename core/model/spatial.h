// Spatial helpers shared by the robot model, the estimators and the controllers: the cross-product
// matrix, the parallel-axis shift and a rigid body's mass properties. One definition each.
#pragma once

#include <Eigen/Core>

namespace counterpoise {

/// [v×], the matrix with [v×]·w = v × w.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// Parallel-axis theorem: what a mass m whose CoM lies at d from a point adds to the inertia about
/// that point beyond its own inertia about its CoM, m·(|d|²·I − d·dᵀ).
inline Eigen::Matrix3d ParallelAxisShift(double mass, const Eigen::Vector3d& d) {
  return mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

/// Mass properties of a rigid body (or of several moving together), in some frame's axes.
struct RigidBodyInertia {
  double mass = 0.0;                                   ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       ///< CoM in that frame [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   ///< about the CoM, that frame's axes [kg·m²]
};

}  // namespace counterpoise
