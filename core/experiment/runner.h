// The experiment runner: a fixed-rate control loop in simulated time.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "core/experiment/experiment.h"

namespace counterpoise {

/// The components of an experiment, built from their configs (the plant first).
struct Components {
  std::unique_ptr<Plant> plant;
  /// The robot's belief when the experiment has a model_error: the plant's model and facts with
  /// the drawn error (core/model/model_error.h); null without one. Declared before the components
  /// that keep pointers into it.
  std::unique_ptr<RobotModel> belief_model;
  std::unique_ptr<PlantInfo> belief_info;
  ModelPerturbation model_perturbation;  ///< the draw (empty without a model_error)
  std::unique_ptr<PayloadEstimator> estimator;
  std::unique_ptr<BalanceController> controller;

  /// The model the estimators, the controller and the host's sensing see.
  const RobotModel* robot_model() const { return belief_model ? belief_model.get() : plant->robot_model(); }
  /// The plant's facts as they see them (the wrist tool masses with the model error).
  const PlantInfo& robot_info() const { return belief_info ? *belief_info : plant->info(); }
};

/// Builds every component; throws InputError when one refuses its config.
Components BuildComponents(const ExperimentConfig& config);

struct RunOptions {
  std::filesystem::path out_dir;
  bool force = false;          ///< replace a non-empty out_dir
  std::string command_line;    ///< recorded in the manifest
  bool progress = false;       ///< progress lines on stderr
};

struct RunSummary {
  std::string status;  ///< "complete" or "failed"
  Outcome outcome = Outcome::kCompleted;
  std::string message;
  std::filesystem::path dir;
  /// 0 for a run that completed (or fell: a fall is a result), 1 for a failed run or a solver or
  /// numerical failure.
  int exit_code() const;
};

/// Runs the experiment and writes its result folder (docs/architecture.md, "Result folder"):
/// config.resolved.yaml, trace.csv, metrics.json, then manifest.json with "status": "complete".
/// Throws InputError before anything runs when the output folder cannot be used.
RunSummary RunExperiment(const ExperimentConfig& config, const RunOptions& options);

}  // namespace counterpoise
