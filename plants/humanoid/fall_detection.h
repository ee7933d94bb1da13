// What counts as a fall: the pelvis dropping, the soles losing the floor, the CoM's ground
// projection leaving the support polygon. Separate because it changes with the definition of a
// fall (the `fall` keys), not with how the robot is simulated.
#pragma once

#include <Simbody.h>

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/framework/plant.h"

namespace counterpoise::humanoid {

class HumanoidPlant;

/// The convex hull of `p`, counter-clockwise (Andrew's monotone chain).
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p);
/// Whether q lies inside the counter-clockwise convex polygon `hull` (a hull of fewer than three
/// points holds nothing).
bool InsideConvexPolygon(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q);

/// One run's fall detection: how long each condition has held.
class FallDetector {
 public:
  /// `state`: the run's initial state, whose pelvis height a drop is measured from.
  FallDetector(const HumanoidPlant& plant, const SimTK::State& state);

  /// A fall in `state`, realized to Stage::Dynamics, with the whole-body CoM `com`; none if the
  /// robot stands.
  std::optional<PlantStatus> Check(const SimTK::State& state, const Eigen::Vector3d& com);

 private:
  const HumanoidPlant& plant_;
  double outside_since_ = -1.0;
  double lost_since_ = -1.0;
  double initial_pelvis_z_ = 0.0;
};

}  // namespace counterpoise::humanoid
