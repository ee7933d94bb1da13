// An experiment: one YAML file mapped onto typed configs (docs/config.md).
#pragma once

#include <yaml-cpp/yaml.h>

#include <any>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/framework/config.h"
#include "core/framework/registry.h"
#include "core/model/model_error.h"
#include "core/sensing/host_sensing.h"

namespace counterpoise {

/// A component section, `{type: NAME, NAME: {...keys of NAME...}}`, read strictly.
template <class Interface>
struct ComponentChoice {
  std::string type;
  const ComponentEntry<Interface>* entry = nullptr;
  std::any config;  ///< the typed config of `type`, every default filled in
  std::string key;  ///< its section's key path, e.g. "plant.simbody_humanoid"
  YAML::Node node;  ///< that section as read (undefined when the file has none)
};

struct LogConfig {
  int every = 1;              ///< log every N-th control tick
  bool wrist_samples = true;  ///< also write <sensor>.csv (wrist_right.csv) in the estimator log format

  template <class A>
  void Visit(A& a) {
    a("every", every, Doc("write every N-th control tick to trace.csv").Min(1));
    a("wrist_samples", wrist_samples, Doc("also write each wrist sensor's samples as <sensor>.csv (the estimator log format)"));
  }
};

struct ExperimentConfig {
  std::string description;
  std::uint64_t seed = 1;
  double duration = 5.0;        ///< simulated time [s]
  double control_rate = 1000.0;  ///< control ticks per second [Hz]
  std::vector<std::string> plugins;  ///< resolved paths, loaded before the sections are read
  ComponentChoice<Plant> plant;
  ComponentChoice<PayloadEstimator> estimator;
  ComponentChoice<BalanceController> controller;
  LogConfig log;
  EstimateGateConfig estimate_gate;
  ModelErrorConfig model_error;  ///< the robot model's error, drawn from the seed (core/model/model_error.h)

  std::string source_file;  ///< the file it came from, as given
  std::shared_ptr<const ConfigSource> source;  ///< the file and the overrides, for messages
  YAML::Node resolved;      ///< the whole config with every default filled in
};

/// What the component of `choice` is built with: the plant's facts (null while the plant itself
/// is built) and where its section came from, for its constructor's errors.
template <class Interface>
BuildContext MakeBuildContext(const ExperimentConfig& config, const ComponentChoice<Interface>& choice,
                              const PlantInfo* plant = nullptr, const RobotModel* robot_model = nullptr) {
  BuildContext context;
  context.plant = plant;
  context.robot_model = robot_model;
  context.key = choice.key;
  context.source = config.source.get();
  context.node.reset(choice.node);
  return context;
}

/// Loads `file`, applies `overrides` ("key.path=value"), loads the plugins it lists and reads every
/// section strictly. Throws InputError with FILE:LINE:COL, the key path, expected and found.
ExperimentConfig LoadExperiment(const std::string& file, const std::vector<std::string>& overrides);

/// The same from an already parsed tree (tests, sweeps).
ExperimentConfig ReadExperiment(const YAML::Node& root, const ConfigSource& source);

}  // namespace counterpoise
