// An experiment: one YAML file mapped onto typed configs (docs/config.md).
#pragma once

#include <yaml-cpp/yaml.h>

#include <any>
#include <cstdint>
#include <string>
#include <vector>

#include "core/config.h"
#include "core/host_sensing.h"
#include "core/registry.h"

namespace counterpoise {

/// A component section, `{type: NAME, NAME: {...keys of NAME...}}`, read strictly.
template <class Interface>
struct ComponentChoice {
  std::string type;
  const ComponentEntry<Interface>* entry = nullptr;
  std::any config;  ///< the typed config of `type`, every default filled in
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

  std::string source_file;  ///< the file it came from, as given
  YAML::Node resolved;      ///< the whole config with every default filled in
};

/// Loads `file`, applies `overrides` ("key.path=value"), loads the plugins it lists and reads every
/// section strictly. Throws InputError with FILE:LINE:COL, the key path, expected and found.
ExperimentConfig LoadExperiment(const std::string& file, const std::vector<std::string>& overrides);

/// The same from an already parsed tree (tests, sweeps).
ExperimentConfig ReadExperiment(const YAML::Node& root, const ConfigSource& source);

}  // namespace counterpoise
