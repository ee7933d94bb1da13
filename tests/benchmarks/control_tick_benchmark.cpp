// One control tick, median of repetitions.
//
// BM_HumanoidControlTick: the tick of issue 5 on the default model — robot model update, estimator
// update, CoM–ZMP law and resolver — over sensor snapshots (the host's sensing done) recorded from the plant under the
// Fig. 6 controller while it holds a 1 kg object (loaded from 0.1 s to 0.2 s) (the virtual link of eq. 8–9 present), replayed
// in a loop with time running on. The plant is not in the loop. Target: median ≤ 50 µs with
// static_wrench and MECoM, no heap allocation inside the tick: the counter allocs_per_tick counts
// every malloc (allocation_counter.h): 0 expected, the command written into one the host sized.
// BM_HostSensingTick: the host's side of the same tick, before the estimator and after it — the
// screen, the floating-base estimate, the wrist kinematics, the ZMP and the estimate gate — over the
// same snapshots' raw readings; allocs_per_tick as above, 0 expected.
// BM_CeresInertialPerTick: ceres_inertial's update alone over the same snapshots, at its own solve
// rate (100 Hz by default, so one tick in ten solves): its mean cost per tick.
// BM_PendulumControlTick: the example experiment's whole tick, plant included.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>

#include "../support/allocation_counter.h"
#include "core/experiment/runner.h"
#include "core/sensing/host_sensing.h"
#include "core/sensing/sensor_screen.h"

namespace counterpoise {
namespace {

using testing::AllocationCounter;

struct Recorded {
  Components c;
  std::unique_ptr<ComponentState> estimator_state, controller_state;
  std::unique_ptr<HostSensing> host;
  SensorScreen screen;
  EstimateGateState gate;
  EstimateGateConfig gate_config;
  std::vector<SensorSnapshot> snapshots;
  double t = 0.0;
};

// Runs the plant with the controller in the loop and keeps the last `keep` snapshots; the states
// carry on from the end of the recording.
Recorded Record(const std::string& resolver, const std::string& estimator, int ticks = 600, int keep = 300) {
  Recorded r;
  const ExperimentConfig config = LoadExperiment(
      std::string(COUNTERPOISE_SOURCE_DIR) + "/experiments/paper/fig6_control_augmentation.yaml",
      {"controller.com_zmp.resolver=" + resolver, "estimator.type=" + estimator,
       "controller.com_zmp.start_time=0.05", "controller.com_zmp.reference_window=0.05",
       "plant.simbody_humanoid.payloads=[{time: 0.1, duration: 0.1, name: box, mass: 1.0, action: load, position: [0, 0, 0]}]"});
  r.c = BuildComponents(config);
  const RandomStreams random_streams(config.seed);
  auto sim = r.c.plant->AllocateState(RunContext{&random_streams});
  sim->AdvanceTo(0.0);
  r.host = std::make_unique<HostSensing>(r.c.plant->info(), r.c.plant->robot_model());
  r.gate_config = config.estimate_gate;
  SensorSnapshot s = sim->Sense();
  r.screen.Repair(&s);
  r.host->Update(&s);
  r.estimator_state = r.c.estimator->AllocateState(RunContext{});
  r.controller_state = r.c.controller->AllocateState(RunContext{nullptr, &s});
  const double dt = 1.0 / config.control_rate;
  JointCommand command{Eigen::VectorXd::Zero(s.joints.q.size()), Eigen::VectorXd::Zero(s.joints.q.size())};
  std::vector<PayloadEstimate> estimates(1);  // the one wrist's estimate
  for (int k = 0; k <= ticks; ++k) {
    if (k > 0) {
      if (!sim->AdvanceTo(k * dt).ok()) throw std::runtime_error("the plant failed while recording");
      s = sim->Sense();
      r.screen.Repair(&s);
      r.host->Update(&s);
    }
    estimates[0] = GateEstimate(r.gate_config, "wrist_right", s.t,
                                r.c.estimator->Update({s.wrists.front(), nullptr}, *r.estimator_state), &r.gate);
    r.c.controller->Update({s, estimates, nullptr}, *r.controller_state, &command);
    sim->Command(command);
    if (k > ticks - keep) r.snapshots.push_back(s);
    r.t = s.t;
  }
  return r;
}

// One recording per configuration, shared by the benchmark's runs and repetitions (recording
// takes the plant most of a second).
Recorded& Recording(const std::string& resolver, const std::string& estimator) {
  static std::map<std::string, std::unique_ptr<Recorded>> recordings;
  auto& r = recordings[resolver + "/" + estimator];
  if (!r) r = std::make_unique<Recorded>(Record(resolver, estimator));
  return *r;
}

// Next recorded snapshot, its time moved on by one tick (in place: no copy inside the loop).
SensorSnapshot& Next(Recorded& r, std::size_t* k) {
  SensorSnapshot& s = r.snapshots[*k];
  *k = (*k + 1) % r.snapshots.size();
  r.t += 1e-3;
  s.t = r.t;
  for (auto& w : s.wrists) w.t = r.t;
  for (auto& f : s.force_torque) f.stamp = r.t;
  return s;
}

void BM_HumanoidControlTick(benchmark::State& bench, const std::string& resolver, const std::string& estimator) {
  Recorded& r = Recording(resolver, estimator);
  std::size_t k = 0;
  const Eigen::Index n = r.snapshots.front().joints.q.size();
  JointCommand cmd{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  std::vector<PayloadEstimate> estimates(1);  // the one wrist's estimate
  AllocationCounter counter;
  for (auto _ : bench) {
    const SensorSnapshot& s = Next(r, &k);
    estimates[0] = r.c.estimator->Update({s.wrists.front(), nullptr}, *r.estimator_state);
    r.c.controller->Update({s, estimates, nullptr}, *r.controller_state, &cmd);
    benchmark::DoNotOptimize(cmd.q.data());
  }
  counter.Stop();
  bench.counters["allocs_per_tick"] =
      static_cast<double>(counter.count()) / static_cast<double>(std::max<benchmark::IterationCount>(1, bench.iterations()));
}
BENCHMARK_CAPTURE(BM_HumanoidControlTick, mecom_static_wrench, std::string("mecom"), std::string("static_wrench"))
    ->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK_CAPTURE(BM_HumanoidControlTick, whole_body_static_wrench, std::string("whole_body"), std::string("static_wrench"))
    ->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_HostSensingTick(benchmark::State& bench) {
  Recorded& r = Recording("mecom", "static_wrench");
  std::size_t k = 0;
  PayloadEstimate estimate;
  estimate.valid = true;
  AllocationCounter counter;
  for (auto _ : bench) {
    SensorSnapshot& s = Next(r, &k);
    r.screen.Repair(&s);
    r.host->Update(&s);
    r.screen.ScreenZmp(&s.zmp);
    benchmark::DoNotOptimize(GateEstimate(r.gate_config, "wrist_right", s.t, estimate, &r.gate));
    benchmark::DoNotOptimize(s.zmp.position.data());
  }
  counter.Stop();
  bench.counters["allocs_per_tick"] =
      static_cast<double>(counter.count()) / static_cast<double>(std::max<benchmark::IterationCount>(1, bench.iterations()));
}
BENCHMARK(BM_HostSensingTick)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_CeresInertialPerTick(benchmark::State& bench) {
  Recorded& r = Recording("mecom", "ceres_inertial");
  std::size_t k = 0;
  AllocationCounter counter;
  for (auto _ : bench) {
    const SensorSnapshot& s = Next(r, &k);
    benchmark::DoNotOptimize(r.c.estimator->Update({s.wrists.front(), nullptr}, *r.estimator_state));
  }
  counter.Stop();
  bench.counters["allocs_per_tick"] =
      static_cast<double>(counter.count()) / static_cast<double>(std::max<benchmark::IterationCount>(1, bench.iterations()));
}
BENCHMARK(BM_CeresInertialPerTick)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_PendulumControlTick(benchmark::State& bench) {
  const ExperimentConfig config =
      LoadExperiment(std::string(COUNTERPOISE_SOURCE_DIR) + "/experiments/examples/pendulum.yaml",
                     {"plant.pendulum.push.force=0"});
  Components c = BuildComponents(config);
  RandomStreams random(config.seed);
  auto sim = c.plant->AllocateState(RunContext{&random});
  HostSensing host(c.plant->info(), c.plant->robot_model());
  SensorSnapshot sensors = sim->Sense();
  host.Update(&sensors);
  auto estimator_state = c.estimator->AllocateState(RunContext{});
  auto controller_state = c.controller->AllocateState(RunContext{nullptr, &sensors});
  JointCommand command{Eigen::VectorXd::Zero(sensors.joints.q.size()), Eigen::VectorXd::Zero(sensors.joints.q.size())};
  const double dt = 1.0 / config.control_rate;
  double t = 0.0;
  std::vector<PayloadEstimate> estimates;
  for (auto _ : bench) {
    t += dt;
    const PlantStatus status = sim->AdvanceTo(t);
    if (!status.ok()) {
      bench.SkipWithError(status.message.c_str());
      break;
    }
    sensors = sim->Sense();
    host.Update(&sensors);
    estimates.resize(sensors.wrists.size());  // the pendulum has none: no allocation after the first
    for (std::size_t w = 0; w < sensors.wrists.size(); ++w) {
      estimates[w] = c.estimator->Update(EstimatorInput{sensors.wrists[w], nullptr}, *estimator_state);
    }
    c.controller->Update(ControllerInput{sensors, estimates, nullptr}, *controller_state, &command);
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
