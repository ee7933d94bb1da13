// A well-formed plugin: an estimator reporting a configured constant mass.
#include "core/registry.h"

namespace {

class ConstantEstimator final : public counterpoise::PayloadEstimator {
 public:
  struct Config {
    double mass = 1.5;
    template <class A>
    void Visit(A& a) {
      a("mass", mass, counterpoise::Doc("the mass it always reports [kg]").Min(0));
    }
  };
  explicit ConstantEstimator(const Config& config) : mass_(config.mass) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState() const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  counterpoise::PayloadEstimate Update(const counterpoise::EstimatorInput&,
                                       counterpoise::ComponentState&) const override {
    counterpoise::PayloadEstimate e;
    e.mass = mass_;
    e.valid = true;
    return e;
  }

 private:
  double mass_;
};

COUNTERPOISE_REGISTER_ESTIMATOR(ConstantEstimator, "test_constant", "test plugin: a constant mass");

}  // namespace
