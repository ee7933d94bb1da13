#include "core/model/model_error.h"

#include <cmath>

#include "core/framework/errors.h"

namespace counterpoise {

ModelPerturbation DrawModelPerturbation(const ModelErrorConfig& config, const RobotModel& robot, const PlantInfo& info,
                                        const RandomStreams& random) {
  ModelPerturbation p;
  std::mt19937_64 mass_stream = random.Stream("model_error.link_mass");
  std::mt19937_64 com_stream = random.Stream("model_error.link_com");
  std::mt19937_64 tool_stream = random.Stream("model_error.tool_mass");
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const LinkDescription& link : robot.robot.links) {
    p.links.push_back(link.name);
    double factor = 1.0;
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    if (link.inertial.has_value()) {
      factor = std::exp(config.link_mass * normal(mass_stream));
      for (int k = 0; k < 3; ++k) offset[k] = config.link_com * normal(com_stream);
    }
    p.link_mass_factor.push_back(factor);
    p.link_com_offset.push_back(offset);
  }
  for (const std::string& wrist : info.wrist_sensors) {
    p.wrists.push_back(wrist);
    p.tool_mass_factor.push_back(std::exp(config.tool_mass * normal(tool_stream)));
  }
  return p;
}

RobotModel ApplyModelPerturbation(const ModelPerturbation& p, const RobotModel& robot) {
  RobotModel belief = robot;
  CP_CHECK(p.links.size() == belief.robot.links.size(), "a model perturbation drawn for this model");
  for (std::size_t i = 0; i < belief.robot.links.size(); ++i) {
    auto& inertial = belief.robot.links[i].inertial;
    if (!inertial.has_value()) continue;
    inertial->mass *= p.link_mass_factor[i];
    inertial->inertia *= p.link_mass_factor[i];
    inertial->com += p.link_com_offset[i];
  }
  return belief;
}

PlantInfo ApplyModelPerturbation(const ModelPerturbation& p, const PlantInfo& info) {
  PlantInfo belief = info;
  for (std::size_t w = 0; w < belief.wrist_tool_mass.size() && w < p.tool_mass_factor.size(); ++w) {
    belief.wrist_tool_mass[w] *= p.tool_mass_factor[w];
  }
  return belief;
}

}  // namespace counterpoise
