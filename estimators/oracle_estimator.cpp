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

  Needs needs() const override {
    Needs n;
    n.ground_truth = true;
    return n;
  }

  struct State : ComponentState {
    std::size_t wrist = 0;  // whose hand's truth to report
  };

  std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const override {
    auto state = std::make_unique<State>();
    state->wrist = static_cast<std::size_t>(run.wrist);
    return state;
  }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState& base) const override {
    PayloadEstimate e;
    const std::size_t wrist = base.As<State>().wrist;
    if (input.truth == nullptr || wrist >= input.truth->hands.size()) return e;  // not valid: nothing to read
    e.mass = input.truth->hands[wrist].payload_mass;
    e.com = input.truth->hands[wrist].payload_com;
    e.com_observed = Eigen::Vector3i::Ones();
    e.valid = true;
    return e;
  }
};

COUNTERPOISE_REGISTER_ESTIMATOR(OracleEstimator, "oracle",
                                "GROUND TRUTH: the simulator's true payload mass and CoM (ablations only; "
                                "the manifest names it under ground_truth_used_by)");

}  // namespace
}  // namespace counterpoise
