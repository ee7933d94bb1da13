// Broken on purpose: registers a name that the built-ins already use.
#include "core/framework/registry.h"

namespace {

class Impostor final : public counterpoise::PayloadEstimator {
 public:
  struct Config {
    template <class A>
    void Visit(A&) {}
  };
  explicit Impostor(const Config&) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  counterpoise::PayloadEstimate Update(const counterpoise::EstimatorInput&,
                                       counterpoise::ComponentState&) const override {
    return {};
  }
};

COUNTERPOISE_REGISTER_ESTIMATOR(Impostor, "none", "test plugin: a duplicate name");

}  // namespace
