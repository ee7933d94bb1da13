// `oracle`: reports the true payload (ground truth). An upper bound for ablations only; every
// result folder that uses it lists it under `ground_truth_used_by` in its manifest.
#include "core/framework/registry.h"

namespace counterpoise {
namespace {

class OracleEstimator final : public PayloadEstimator {
 public:
  struct Config {
    template <class A>
    void Visit(A&) {}
  };
  explicit OracleEstimator(const Config&) {}

  bool needs_ground_truth() const override { return true; }

  std::unique_ptr<ComponentState> AllocateState() const override {
    return std::make_unique<ComponentState>();
  }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState&) const override {
    PayloadEstimate e;
    if (input.truth == nullptr) return e;  // not valid: nothing to read
    e.mass = input.truth->payload_mass;
    e.com = input.truth->payload_com;
    e.com_observed = Eigen::Vector3i::Ones();
    e.valid = true;
    e.confidence = 1.0;
    return e;
  }
};

COUNTERPOISE_REGISTER_ESTIMATOR(OracleEstimator, "oracle",
                                "GROUND TRUTH: the simulator's true payload mass and CoM (ablations only; "
                                "the manifest names it under ground_truth_used_by)");

}  // namespace
}  // namespace counterpoise
