// Broken on purpose: an estimator and a controller whose output turns to NaN at a given time, as
// a plugin with a numerical bug would.
#include <cmath>

#include "core/framework/registry.h"

namespace {

using counterpoise::Doc;

struct FromConfig {
  double from = 0.0;
  template <class A>
  void Visit(A& a) {
    a("from", from, Doc("when the output turns to NaN [s]").Min(0));
  }
};

class NanEstimator final : public counterpoise::PayloadEstimator {
 public:
  using Config = FromConfig;
  explicit NanEstimator(const Config& config) : config_(config) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  counterpoise::PayloadEstimate Update(const counterpoise::EstimatorInput& input,
                                       counterpoise::ComponentState&) const override {
    counterpoise::PayloadEstimate e;
    e.valid = true;
    e.mass = input.sample.t >= config_.from ? std::nan("") : 0.0;
    return e;
  }

 private:
  Config config_;
};

class NanController final : public counterpoise::BalanceController {
 public:
  using Config = FromConfig;
  NanController(const Config& config, const counterpoise::BuildContext& context)
      : config_(config), q0_(context.plant->initial_q) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  void Update(const counterpoise::ControllerInput& input, counterpoise::ComponentState&,
              counterpoise::JointCommand* command) const override {
    command->q = q0_;
    command->qd.setZero();
    if (input.sensors.t >= config_.from) command->qd[q0_.size() - 1] = std::nan("");
  }

 private:
  Config config_;
  Eigen::VectorXd q0_;
};

COUNTERPOISE_REGISTER_ESTIMATOR(NanEstimator, "test_nan_estimator", "test plugin: a NaN mass from a given time");
COUNTERPOISE_REGISTER_CONTROLLER(NanController, "test_nan_controller",
                                 "test plugin: holds the posture, then a NaN velocity for the last joint");

}  // namespace
