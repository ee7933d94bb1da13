// The shaking wrist the estimator tests and benchmark feed: its motion at time t, without the
// wrench (each caller adds its load's and its own noise).
#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "core/framework/types.h"

namespace counterpoise::testing {

/// Tilting by up to 0.2 rad at 1.5 Hz, accelerating by up to 3 m/s² and turning at up to
/// 1.5 rad/s: every barycentric parameter and a bias are excited within a second.
inline WristSample ShakingWristMotion(double t) {
  WristSample s;
  s.t = t;
  s.gravity = Eigen::AngleAxisd(0.2 * std::sin(2 * M_PI * 1.5 * t), Eigen::Vector3d::UnitX()) *
              Eigen::Vector3d(0, 0, -9.81);
  s.accel = Eigen::Vector3d(3 * std::sin(2 * M_PI * 2 * t), 2 * std::cos(2 * M_PI * 1.5 * t), std::sin(2 * M_PI * t));
  s.omega = Eigen::Vector3d(1.5 * std::cos(2 * M_PI * 1.5 * t), 0.5 * std::sin(2 * M_PI * 2 * t), 0.3);
  s.alpha = Eigen::Vector3d(-14 * std::sin(2 * M_PI * 1.5 * t), 6 * std::cos(2 * M_PI * 2 * t), 0);
  s.has_motion = true;
  return s;
}

}  // namespace counterpoise::testing
