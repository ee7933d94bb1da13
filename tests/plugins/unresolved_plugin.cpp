// Broken on purpose: calls a function that no library defines.
#include "core/framework/registry.h"

extern "C" double counterpoise_test_function_nobody_defines(double);

namespace {

class Unresolved final : public counterpoise::PayloadEstimator {
 public:
  struct Config {
    template <class A>
    void Visit(A&) {}
  };
  explicit Unresolved(const Config&) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  counterpoise::PayloadEstimate Update(const counterpoise::EstimatorInput& input,
                                       counterpoise::ComponentState&) const override {
    counterpoise::PayloadEstimate e;
    e.mass = counterpoise_test_function_nobody_defines(input.sample.t);
    return e;
  }
};

COUNTERPOISE_REGISTER_ESTIMATOR(Unresolved, "test_unresolved", "test plugin: an unresolved symbol");

}  // namespace
