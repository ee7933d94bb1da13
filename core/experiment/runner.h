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
  std::unique_ptr<PayloadEstimator> estimator;
  std::unique_ptr<BalanceController> controller;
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
