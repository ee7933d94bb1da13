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
  /// One estimate per wrist sensor, order of PlantInfo::wrist_sensors (empty without any).
  const std::vector<PayloadEstimate>& payloads;
  /// Ground truth: null unless the controller's needs() say ground_truth.
  const GroundTruth* truth = nullptr;
};

/// Built once from its validated config, then const; per-run state lives in AllocateState()'s
/// object. The references a controller holds (posture, CoM, ZMP) may be taken from run.first.
class BalanceController {
 public:
  virtual ~BalanceController() = default;

  virtual std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const = 0;

  /// Writes this tick's servo targets into `command`, whose q and qd the host sized to the plant's
  /// joints before the first tick: assigning them allocates nothing, so neither does a tick.
  virtual void Update(const ControllerInput& input, ComponentState& state, JointCommand* command) const = 0;

  /// What the controller needs from the plant (the host checks it before a run).
  virtual Needs needs() const { return {}; }

  virtual std::vector<std::string> TraceColumns() const { return {}; }
  virtual void AppendTrace(const ComponentState& /*state*/, std::vector<double>* /*row*/) const {}
};

}  // namespace counterpoise
