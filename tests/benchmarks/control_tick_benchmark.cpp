// One full control tick of the example experiment: plant advance to the next tick, sensor
// sampling, estimator update, controller update, command. Median of repetitions is the figure.
#include <benchmark/benchmark.h>

#include "core/runner.h"

namespace counterpoise {
namespace {

void BM_PendulumControlTick(benchmark::State& bench) {
  const ExperimentConfig config =
      LoadExperiment(std::string(COUNTERPOISE_SOURCE_DIR) + "/experiments/examples/pendulum.yaml",
                     {"plant.pendulum.push.force=0"});
  Components c = BuildComponents(config);
  RandomStreams random(config.seed);
  auto sim = c.plant->Start(random);
  SensorSnapshot sensors = sim->Sense();
  auto estimator_state = c.estimator->AllocateState();
  auto controller_state = c.controller->AllocateState(sensors);
  const double dt = 1.0 / config.control_rate;
  double t = 0.0;
  for (auto _ : bench) {
    t += dt;
    const PlantStatus status = sim->AdvanceTo(t);
    if (!status.ok()) {
      bench.SkipWithError(status.message.c_str());
      break;
    }
    sensors = sim->Sense();
    PayloadEstimate estimate;
    if (!sensors.wrists.empty()) {
      estimate = c.estimator->Update(EstimatorInput{sensors.wrists.front(), nullptr}, *estimator_state);
    }
    const JointCommand command = c.controller->Update(ControllerInput{sensors, estimate, nullptr}, *controller_state);
    sim->Command(command);
    benchmark::DoNotOptimize(command.q.data());
  }
  bench.counters["real_time_factor"] =
      benchmark::Counter(dt * static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PendulumControlTick)->Unit(benchmark::kMicrosecond)->Iterations(2000)->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace counterpoise

BENCHMARK_MAIN();
