// A well-formed plugin: an estimator reporting a configured constant mass.
#include "core/framework/registry.h"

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
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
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

namespace {

// A controller that holds the posture, then throws at a configured time: a run that fails.
class ThrowingController final : public counterpoise::BalanceController {
 public:
  struct Config {
    double throw_at = 0.1;
    template <class A>
    void Visit(A& a) {
      a("throw_at", throw_at, counterpoise::Doc("time of the failure [s]").Min(0));
    }
  };
  ThrowingController(const Config& config, const counterpoise::BuildContext& context)
      : throw_at_(config.throw_at), q_(context.plant->initial_q) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  void Update(const counterpoise::ControllerInput& input, counterpoise::ComponentState&,
              counterpoise::JointCommand* command) const override {
    if (input.sensors.t >= throw_at_) throw std::runtime_error("controller lost its mind");
    command->q = q_;
    command->qd.setZero();
  }

 private:
  double throw_at_;
  Eigen::VectorXd q_;
};

COUNTERPOISE_REGISTER_CONTROLLER(ThrowingController, "test_throwing_controller",
                                 "test plugin: throws during the run");

}  // namespace
