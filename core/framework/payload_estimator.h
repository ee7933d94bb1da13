// Payload estimators: what does the hand hold? (eq. 6–7 of the paper and beyond)
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/framework/component_state.h"
#include "core/framework/types.h"

namespace counterpoise {

struct EstimatorInput {
  const WristSample& sample;
  /// Ground truth: null unless the estimator's needs() say ground_truth (an oracle).
  const GroundTruth* truth = nullptr;
};

/// Built once from its validated config, then const; all per-run state lives in the object that
/// AllocateState() returns, so one estimator can serve many runs, replays and hands at once: the
/// host allocates one state per wrist sensor (run.wrist says which, e.g. to pick that hand's tool).
class PayloadEstimator {
 public:
  virtual ~PayloadEstimator() = default;

  virtual std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const = 0;

  /// Consumes one wrist sample; returns the estimate of the object held beyond the known tool.
  virtual PayloadEstimate Update(const EstimatorInput& input, ComponentState& state) const = 0;

  /// What the estimator needs beyond the wrench and gravity (the host checks it before a run).
  virtual Needs needs() const { return {}; }


  /// Extra trace columns, and their values for the current state.
  virtual std::vector<std::string> TraceColumns() const { return {}; }
  virtual void AppendTrace(const ComponentState& /*state*/, std::vector<double>* /*row*/) const {}
};

}  // namespace counterpoise
