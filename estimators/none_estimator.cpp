// `none`: estimates nothing. The baseline of an ablation: the controller sees no payload.
#include "core/framework/registry.h"

namespace counterpoise {
namespace {

class NoneEstimator final : public PayloadEstimator {
 public:
  struct Config {
    template <class A>
    void Visit(A&) {}
  };
  explicit NoneEstimator(const Config&) {}

  std::unique_ptr<ComponentState> AllocateState(const RunContext&) const override {
    return std::make_unique<ComponentState>();
  }
  PayloadEstimate Update(const EstimatorInput&, ComponentState&) const override {
    PayloadEstimate estimate;
    estimate.valid = true;  // a confident "nothing": augmentation adds no mass
    return estimate;
  }
};

COUNTERPOISE_REGISTER_DEFAULT_ESTIMATOR(NoneEstimator, "none", "no estimate: the hand is taken to hold nothing");

}  // namespace
}  // namespace counterpoise
