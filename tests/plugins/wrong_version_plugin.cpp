// Broken on purpose: built against another plugin API version (set by the build).
#include "core/framework/registry.h"

namespace {

class OtherVersion final : public counterpoise::PayloadEstimator {
 public:
  struct Config {
    template <class A>
    void Visit(A&) {}
  };
  explicit OtherVersion(const Config&) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  counterpoise::PayloadEstimate Update(const counterpoise::EstimatorInput&,
                                       counterpoise::ComponentState&) const override {
    return {};
  }
};

COUNTERPOISE_REGISTER_ESTIMATOR(OtherVersion, "test_other_version", "test plugin: another API version");

}  // namespace
