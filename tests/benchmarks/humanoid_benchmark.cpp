// The humanoid plant's real-time factor standing, and the cost of one control tick on it.
#include <benchmark/benchmark.h>

#include <chrono>

#include "core/runner.h"

namespace counterpoise {
namespace {

ExperimentConfig Config(const std::vector<std::string>& overrides) {
  return LoadExperiment(std::string(COUNTERPOISE_SOURCE_DIR) + "/experiments/paper/fig4_no_control.yaml", overrides);
}

// 20 s of standing with hold_posture, the runner's loop at 1 kHz; the counter is simulated
// seconds per wall second.
void BM_HumanoidStanding20s(benchmark::State& bench) {
  const ExperimentConfig config = Config({"plant.simbody_humanoid.payloads=[]"});
  Components c = BuildComponents(config);
  for (auto _ : bench) {
    auto sim = c.plant->Start(RandomStreams(1));
    SensorSnapshot s = sim->Sense();
    auto state = c.controller->AllocateState(s);
    const auto start = std::chrono::steady_clock::now();
    for (int k = 1; k <= 20000; ++k) {
      if (!sim->AdvanceTo(k * 1e-3).ok()) bench.SkipWithError("the robot fell");
      s = sim->Sense();
      sim->Command(c.controller->Update({s, PayloadEstimate{}, nullptr}, *state));
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    bench.counters["real_time_factor"] = 20.0 / wall;
  }
}
BENCHMARK(BM_HumanoidStanding20s)->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3);

// One control tick without the plant: estimator update, robot model update, CoM–ZMP law and the
// resolver, on a fixed sensor snapshot taken from the plant after the controller has started.
void BM_ControlTick(benchmark::State& bench, const std::string& resolver, const std::string& estimator) {
  const ExperimentConfig config =
      Config({"controller={type: com_zmp, com_zmp: {resolver: " + resolver + ", start_time: 0.01, reference_window: 0.01}}",
              "estimator.type=" + estimator, "plant.simbody_humanoid.payloads=[]"});
  Components c = BuildComponents(config);
  auto sim = c.plant->Start(RandomStreams(1));
  SensorSnapshot s = sim->Sense();
  auto controller_state = c.controller->AllocateState(s);
  auto estimator_state = c.estimator->AllocateState();
  for (int k = 1; k <= 20; ++k) {
    sim->AdvanceTo(k * 1e-3);
    s = sim->Sense();
    sim->Command(c.controller->Update({s, PayloadEstimate{}, nullptr}, *controller_state));
  }
  for (auto _ : bench) {
    s.t += 1e-3;
    const PayloadEstimate e = c.estimator->Update({s.wrists.front(), nullptr}, *estimator_state);
    const JointCommand cmd = c.controller->Update({s, e, nullptr}, *controller_state);
    benchmark::DoNotOptimize(cmd.q.data());
  }
}
BENCHMARK_CAPTURE(BM_ControlTick, mecom_static_wrench, std::string("mecom"), std::string("static_wrench"))
    ->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_ControlTick, whole_body_static_wrench, std::string("whole_body"), std::string("static_wrench"))
    ->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace counterpoise

BENCHMARK_MAIN();
