// Broken on purpose: its factory throws.
#include "core/framework/registry.h"

namespace {

class Thrower final : public counterpoise::PayloadEstimator {
 public:
  struct Config {
    template <class A>
    void Visit(A&) {}
  };
  explicit Thrower(const Config&) { throw std::runtime_error("calibration file missing"); }
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  counterpoise::PayloadEstimate Update(const counterpoise::EstimatorInput&,
                                       counterpoise::ComponentState&) const override {
    return {};
  }
};

COUNTERPOISE_REGISTER_ESTIMATOR(Thrower, "test_throwing", "test plugin: a throwing factory");

}  // namespace
