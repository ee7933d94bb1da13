// The robot's belief about itself: the robot model every estimator, controller and the host's
// sensing see, perturbed from the plant's by a model error drawn from the run's seed. The plant
// keeps its own model: only what the robot believes is wrong.
//
// link_mass: each link's mass times exp(σ_m·n), n ~ N(0, 1): a log-normal factor, positive
//   whatever σ_m, of relative standard deviation ≈ σ_m for small σ_m (inertia scaled with it);
// link_com: each link's CoM moved by σ_c·n per axis of the link frame [m];
// tool_mass: each wrist's known tool mass (PlantInfo::wrist_tool_mass) times exp(σ_t·n).
// Each draws on its own named stream ("model_error.link_mass", ".link_com", ".tool_mass"), so
// one σ never changes another's draws.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/framework/config.h"
#include "core/framework/random.h"
#include "core/framework/types.h"
#include "core/model/model_description.h"

namespace counterpoise {

struct ModelErrorConfig {
  double link_mass = 0.0;  ///< relative standard deviation of each link's mass
  double link_com = 0.0;   ///< standard deviation of each link's CoM, per axis [m]
  double tool_mass = 0.0;  ///< relative standard deviation of each wrist's tool mass

  bool IsZero() const { return link_mass == 0.0 && link_com == 0.0 && tool_mass == 0.0; }

  template <class A>
  void Visit(A& a) {
    a("link_mass", link_mass,
      Doc("relative standard deviation of each link's mass in the robot's model (a log-normal factor "
          "exp(σ·n)); the plant keeps the true masses").Min(0).Max(1));
    a("link_com", link_com,
      Doc("standard deviation of each link's CoM in the robot's model, per axis of the link frame [m]").Min(0).Max(0.1));
    a("tool_mass", tool_mass,
      Doc("relative standard deviation of each wrist's known tool mass (hand and basket beyond the "
          "sensor) the estimators take out (a log-normal factor exp(σ·n))").Min(0).Max(1));
  }
};

/// One draw of a model error: factors and offsets per link (RobotDescription::links order; links
/// without an inertial keep factor 1, offset 0) and per wrist (PlantInfo::wrist_sensors order).
struct ModelPerturbation {
  std::vector<std::string> links;
  std::vector<double> link_mass_factor;
  std::vector<Eigen::Vector3d> link_com_offset;
  std::vector<std::string> wrists;
  std::vector<double> tool_mass_factor;
};

ModelPerturbation DrawModelPerturbation(const ModelErrorConfig& config, const RobotModel& robot, const PlantInfo& info,
                                        const RandomStreams& random);

/// The perturbed model: link masses (and inertias with them) and CoMs changed.
RobotModel ApplyModelPerturbation(const ModelPerturbation& p, const RobotModel& robot);

/// The perturbed plant facts the estimators and controllers see: the wrist tool masses changed.
PlantInfo ApplyModelPerturbation(const ModelPerturbation& p, const PlantInfo& info);

}  // namespace counterpoise
