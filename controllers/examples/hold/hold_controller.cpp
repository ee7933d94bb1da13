// `hold`: commands every joint to where a fixed target says, moving there from the first reading
// at a bounded speed. The smallest controller plugin: config, per-run state, trace columns.
#include <algorithm>
#include <cmath>

#include "core/framework/registry.h"

namespace {

using counterpoise::Doc;

struct HoldConfig {
  double target = 0.0;  // every joint's target [rad]
  double speed = 0.5;   // [rad/s]

  template <class A>
  void Visit(A& a) {
    a("target", target, Doc("every joint's target position [rad]"));
    a("speed", speed, Doc("how fast the command moves to the target [rad/s]").Greater(0));
  }
};

struct HoldState final : counterpoise::ComponentState {
  Eigen::VectorXd start;
  double t0 = 0.0;
};

class HoldController final : public counterpoise::BalanceController {
 public:
  using Config = HoldConfig;
  explicit HoldController(const Config& config) : config_(config) {}

  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext& run) const override {
    auto state = std::make_unique<HoldState>();
    state->start = run.first->joints.q;
    state->t0 = run.first->t;
    return state;
  }

  void Update(const counterpoise::ControllerInput& input, counterpoise::ComponentState& state,
              counterpoise::JointCommand* command) const override {
    const auto& s = state.As<HoldState>();
    const double reach = config_.speed * (input.sensors.t - s.t0);
    for (Eigen::Index i = 0; i < s.start.size(); ++i) {
      const double gap = config_.target - s.start[i];
      command->q[i] = s.start[i] + std::clamp(gap, -reach, reach);
      command->qd[i] = std::abs(gap) > reach ? std::copysign(config_.speed, gap) : 0.0;
    }
  }

 private:
  Config config_;
};

COUNTERPOISE_REGISTER_CONTROLLER(HoldController, "hold", "moves every joint to one target at a bounded speed, out of tree");

}  // namespace
