// Payload estimators: what does the hand hold? (eq. 6–7 of the paper and beyond)
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/framework/types.h"

namespace counterpoise {

/// Per-run mutable state of a component; each component defines its own subclass.
class ComponentState {
 public:
  virtual ~ComponentState() = default;
  template <class T>
  T& As() { return dynamic_cast<T&>(*this); }
  template <class T>
  const T& As() const { return dynamic_cast<const T&>(*this); }
};

struct EstimatorInput {
  const WristSample& sample;
  /// Ground truth: null unless the estimator says needs_ground_truth() (an oracle).
  const GroundTruth* truth = nullptr;
};

/// Built once from its validated config, then const; all per-run state lives in the object that
/// AllocateState() returns, so one estimator can serve many runs and replays at once.
class PayloadEstimator {
 public:
  virtual ~PayloadEstimator() = default;

  virtual std::unique_ptr<ComponentState> AllocateState() const = 0;

  /// Consumes one wrist sample; returns the estimate of the object held beyond the known tool.
  virtual PayloadEstimate Update(const EstimatorInput& input, ComponentState& state) const = 0;

  /// True only for an oracle, which reads ground truth (and the run's manifest says so).
  virtual bool needs_ground_truth() const { return false; }

  /// Extra trace columns, and their values for the current state.
  virtual std::vector<std::string> TraceColumns() const { return {}; }
  virtual void AppendTrace(const ComponentState& /*state*/, std::vector<double>* /*row*/) const {}
};

}  // namespace counterpoise
