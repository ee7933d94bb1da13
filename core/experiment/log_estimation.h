// An estimator chosen by name with `--set`-style keys, and run over a recorded wrist log: what
// `counterpoise estimate` and `evaluate-estimators` do, shared with the Python package.
#pragma once

#include <any>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/experiment/estimator_log.h"
#include "core/framework/registry.h"

namespace counterpoise {

struct EstimatorChoice {
  const ComponentEntry<PayloadEstimator>* entry = nullptr;
  std::any config;
};

/// Reads the config of estimator `type` from `--set` overrides "TYPE.key.path=value" (the keys of
/// an experiment's estimator section), plus `extra` keys applied first where the estimator has
/// them. Throws InputError for an unknown estimator or key, naming the override.
EstimatorChoice ReadEstimatorConfig(const std::string& type, const std::vector<std::string>& overrides,
                                    const std::map<std::string, std::string>& extra);

/// ReadEstimatorConfig, then the estimator built for `plant` (null: none).
std::unique_ptr<PayloadEstimator> BuildEstimator(const std::string& type, const std::vector<std::string>& overrides,
                                                 const std::map<std::string, std::string>& extra,
                                                 const PlantInfo* plant);

struct LogEstimation {
  WristLog log;
  std::string sensor;           ///< the log's wrist sensor (its header's, or the file's name)
  bool tool_taken_out = false;  ///< tool.source: model, with the tool the log's header records
  ReplayResult replay;
};

/// Runs estimator `type` over the wrist log at `log_path`, a fresh state for the log. Throws
/// InputError for a bad key, an estimator that reads ground truth, a log it cannot use (motion
/// columns it needs, a tool it should take out that the log does not record).
LogEstimation EstimateWristLog(const std::string& type, const std::vector<std::string>& overrides,
                               const std::string& log_path);

}  // namespace counterpoise
