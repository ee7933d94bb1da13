// `hold_posture`: every joint holds the initial posture — the paper's "no control" condition.
#include <cmath>

#include "core/registry.h"

namespace counterpoise {
namespace {

class HoldPosture final : public BalanceController {
 public:
  struct Config {
    template <class A>
    void Visit(A&) {}
  };
  HoldPosture(const Config&, const BuildContext& context) : initial_q_(context.plant->initial_q) {}

  struct State : ComponentState {
    JointCommand command;
  };

  std::unique_ptr<ComponentState> AllocateState(const SensorSnapshot&) const override {
    auto state = std::make_unique<State>();
    state->command.q = initial_q_;
    state->command.qd = Eigen::VectorXd::Zero(initial_q_.size());
    return state;
  }

  JointCommand Update(const ControllerInput&, ComponentState& state) const override {
    return state.As<State>().command;
  }

 private:
  Eigen::VectorXd initial_q_;
};

COUNTERPOISE_REGISTER_CONTROLLER(HoldPosture, "hold_posture",
                                 "every joint holds the plant's initial posture (no balance control)");

}  // namespace
}  // namespace counterpoise
