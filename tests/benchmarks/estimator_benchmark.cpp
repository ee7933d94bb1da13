// Estimator speed: a static_wrench update, a warm-started ceres_inertial solve over 200 samples
// (memory 0.2 s at 1 kHz; with solve_rate 0 every Update is one solve), for mass and CoM and with
// the bias and the inertia too, and one update of the linear estimators (recursive_ls, kalman) for
// mass and first moment, with the bias, and with the inertia too. Medians and spread: run with
// --benchmark_repetitions=5 (docs/estimators.md).
#include <benchmark/benchmark.h>

#include <random>

#include "core/model/payload_math.h"
#include "core/framework/registry.h"
#include "tests/support/shaking_wrist.h"

namespace counterpoise {
namespace {

// A shaking wrist holding 2 kg, with F/T noise σ_f = 0.1 N, σ_n = 0.005 N·m.
std::vector<WristSample> ShakingSamples(int n) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  RigidBodyInertia body;
  body.mass = 2.0;
  body.com = Eigen::Vector3d(0.02, -0.02, -0.2);
  std::vector<WristSample> samples;
  for (int k = 0; k < n; ++k) {
    const double t = 0.001 * k;
    WristSample s = testing::ShakingWristMotion(t);
    s.wrench = CalcBodyWrench(body, s);
    for (int i = 0; i < 3; ++i) {
      s.wrench.force[i] += 0.1 * noise(rng);
      s.wrench.torque[i] += 0.005 * noise(rng);
    }
    samples.push_back(s);
  }
  return samples;
}

std::unique_ptr<PayloadEstimator> Build(const std::string& type, const std::string& yaml) {
  const auto& entry = GetRegistry<PayloadEstimator>().Get(type);
  const std::any config = entry.read_config(ConfigSource("<benchmark>"), YAML::Load(yaml), "estimator." + type);
  return CreateComponent(entry, config, BuildContext{});
}

void BM_StaticWrenchUpdate(benchmark::State& state) {
  const auto estimator = Build("static_wrench", "{tool: {source: none}}");
  const auto samples = ShakingSamples(1000);
  auto st = estimator->AllocateState(RunContext{});
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimator->Update(EstimatorInput{samples[k], nullptr}, *st));
    k = (k + 1) % samples.size();
  }
}
BENCHMARK(BM_StaticWrenchUpdate);

void BM_CeresInertialSolve200(benchmark::State& state, const std::string& yaml) {
  const auto estimator = Build("ceres_inertial", yaml);
  const auto samples = ShakingSamples(3000);
  auto st = estimator->AllocateState(RunContext{});
  std::size_t k = 0;
  for (; k < 200; ++k) estimator->Update(EstimatorInput{samples[k], nullptr}, *st);
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimator->Update(EstimatorInput{samples[k], nullptr}, *st));
    k = k + 1 < samples.size() ? k + 1 : 200;
  }
}
BENCHMARK_CAPTURE(BM_CeresInertialSolve200, mass_com, "{memory: 0.2, solve_rate: 0, tool: {source: none}}")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CeresInertialSolve200, full,
                  "{memory: 0.2, solve_rate: 0, estimate_bias: true, estimate_inertia: true, tool: {source: none}}")
    ->Unit(benchmark::kMicrosecond);

// One update of a linear estimator, after 1000 samples, on the shaking wrist. The samples are
// replayed in a loop, their time running on (a log's time never goes back).
void BM_LinearUpdate(benchmark::State& state, const std::string& type, const std::string& yaml) {
  const auto estimator = Build(type, yaml);
  const auto samples = ShakingSamples(3000);
  auto st = estimator->AllocateState(RunContext{});
  std::size_t k = 0;
  for (; k < 1000; ++k) estimator->Update(EstimatorInput{samples[k], nullptr}, *st);
  double offset = 0.0;
  for (auto _ : state) {
    WristSample s = samples[k];
    s.t += offset;
    benchmark::DoNotOptimize(estimator->Update(EstimatorInput{s, nullptr}, *st));
    if (++k == samples.size()) {
      k = 1000;
      offset += samples.back().t - samples[1000].t + (samples[1].t - samples[0].t);
    }
  }
}
BENCHMARK_CAPTURE(BM_LinearUpdate, recursive_ls_mass_com, "recursive_ls", "{tool: {source: none}}");
BENCHMARK_CAPTURE(BM_LinearUpdate, recursive_ls_bias, "recursive_ls", "{estimate_bias: true, tool: {source: none}}");
BENCHMARK_CAPTURE(BM_LinearUpdate, recursive_ls_full, "recursive_ls",
                  "{estimate_bias: true, estimate_inertia: true, tool: {source: none}}");
BENCHMARK_CAPTURE(BM_LinearUpdate, kalman_mass_com, "kalman", "{tool: {source: none}}");
BENCHMARK_CAPTURE(BM_LinearUpdate, kalman_bias, "kalman", "{estimate_bias: true, tool: {source: none}}");
BENCHMARK_CAPTURE(BM_LinearUpdate, kalman_full, "kalman",
                  "{estimate_bias: true, estimate_inertia: true, tool: {source: none}}");

}  // namespace
}  // namespace counterpoise

BENCHMARK_MAIN();
