// Broken on purpose, at run time: a controller that holds the posture, then crashes the process
// (a segfault, an abort) or hangs, at a configured time. The sweep tests use it to check that a
// run which takes its process down is recorded as failed while the other runs go on.
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

#include "core/framework/registry.h"

namespace {

class CrashingController final : public counterpoise::BalanceController {
 public:
  struct Config {
    double crash_at = 0.1;
    std::string how = "segfault";
    template <class A>
    void Visit(A& a) {
      a("crash_at", crash_at, counterpoise::Doc("time of the crash [s]").Min(0));
      a("how", how, counterpoise::Doc("what happens then").OneOf({"segfault", "abort", "hang"}));
    }
  };
  CrashingController(const Config& config, const counterpoise::BuildContext& context)
      : config_(config), q_(context.plant->initial_q) {}
  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<counterpoise::ComponentState>();
  }
  void Update(const counterpoise::ControllerInput& input, counterpoise::ComponentState&,
              counterpoise::JointCommand* command) const override {
    if (input.sensors.t >= config_.crash_at) {
      if (config_.how == "abort") std::abort();
      if (config_.how == "hang") {
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
      }
      volatile int* nowhere = nullptr;
      *nowhere = 1;        // the real thing: a write through a null pointer
      std::raise(SIGSEGV);  // should the write somehow not fault
    }
    command->q = q_;
    command->qd.setZero();
  }

 private:
  Config config_;
  Eigen::VectorXd q_;
};

COUNTERPOISE_REGISTER_CONTROLLER(CrashingController, "test_crashing_controller",
                                 "test plugin: crashes its process during the run");

}  // namespace
