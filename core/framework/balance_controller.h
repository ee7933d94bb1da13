// Balance controllers: from sensors and the payload estimate to joint commands.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/framework/payload_estimator.h"
#include "core/framework/types.h"

namespace counterpoise {

struct ControllerInput {
  const SensorSnapshot& sensors;
  const PayloadEstimate& payload;
  /// Ground truth: null unless the controller says needs_ground_truth().
  const GroundTruth* truth = nullptr;
};

/// Built once from its validated config, then const; per-run state lives in AllocateState()'s
/// object. The references a controller holds (posture, CoM, ZMP) are taken from the first reading.
class BalanceController {
 public:
  virtual ~BalanceController() = default;

  virtual std::unique_ptr<ComponentState> AllocateState(const SensorSnapshot& first) const = 0;

  /// Writes this tick's servo targets into `command`, whose q and qd the host sized to the plant's
  /// joints before the first tick: assigning them allocates nothing, so neither does a tick.
  virtual void Update(const ControllerInput& input, ComponentState& state, JointCommand* command) const = 0;

  virtual bool needs_ground_truth() const { return false; }

  virtual std::vector<std::string> TraceColumns() const { return {}; }
  virtual void AppendTrace(const ComponentState& /*state*/, std::vector<double>* /*row*/) const {}
};

}  // namespace counterpoise
