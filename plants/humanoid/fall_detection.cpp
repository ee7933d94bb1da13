// What counts as a fall: see fall_detection.h.
#include "plants/humanoid/fall_detection.h"

#include <algorithm>

#include "plants/humanoid/humanoid_plant.h"

namespace counterpoise::humanoid {

std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  if (p.size() < 3) return p;
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

bool InsideConvexPolygon(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q) {
  if (hull.size() < 3) return false;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    if ((b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x()) < 0) return false;
  }
  return true;
}

FallDetector::FallDetector(const HumanoidPlant& plant, const SimTK::State& state) : plant_(plant) {
  plant.system().realize(state, SimTK::Stage::Position);
  initial_pelvis_z_ = plant.pelvis().getBodyOriginLocation(state)[2];
}

std::optional<PlantStatus> FallDetector::Check(const SimTK::State& state, const Eigen::Vector3d& com) {
  const auto& fall = plant_.config().fall;
  const double t = state.getTime();
  const double pelvis_z = plant_.pelvis().getBodyOriginLocation(state)[2];
  if (pelvis_z < initial_pelvis_z_ - fall.pelvis_drop) {
    return PlantStatus{Outcome::kFell, t, "the pelvis dropped more than fall.pelvis_drop"};
  }
  // Support polygon: the sole points of every foot that is on the floor or hardly above it. A foot
  // lifted by a few millimetres while the robot leans on the other one (a sideways push) still
  // bounds where the robot can roll back to; a foot well off the floor does not.
  const auto& forces = plant_.contact().GetPointForces(state);
  std::vector<Eigen::Vector2d> support;
  bool any_contact = false;
  for (const Foot& foot : plant_.feet()) {
    double lowest = 1e9;
    for (int s : foot.spheres) {
      any_contact |= forces[s].touching;
      lowest = std::min(lowest, -forces[s].penetration);
    }
    if (lowest > fall.lift_height) continue;
    for (int s : foot.spheres) support.emplace_back(forces[s].point[0], forces[s].point[1]);
  }
  lost_since_ = any_contact ? -1.0 : (lost_since_ < 0 ? t : lost_since_);
  if (lost_since_ >= 0 && t - lost_since_ > fall.lost_contact_time) {
    return PlantStatus{Outcome::kFell, t, "the soles lost all contact with the floor"};
  }
  const bool outside = !InsideConvexPolygon(ConvexHull(support), com.head<2>());
  outside_since_ = outside ? (outside_since_ < 0 ? t : outside_since_) : -1.0;
  if (outside_since_ >= 0 && t - outside_since_ > fall.outside_time) {
    return PlantStatus{Outcome::kFell, t, "the CoM's ground projection stayed outside the support polygon"};
  }
  return std::nullopt;
}

}  // namespace counterpoise::humanoid
