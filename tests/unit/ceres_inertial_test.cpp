// ceres_inertial on synthetic wrist samples from a known load (the Newton–Euler wrench, plus F/T
// noise σ_f = 0.1 N, σ_n = 0.005 N·m, seeded): its solutions are rigid bodies where the linear
// fit's are not, spikes stay out of the fit; and every estimator with the shared detector follows
// steps, ramps, unloads and knocks of load.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <random>

#include "core/framework/registry.h"
#include "core/model/payload_math.h"

namespace counterpoise {
namespace {

// The hand as in the Fig. 6 runs: static, gravity tilted a little in the sensor frame.
const Eigen::Vector3d kGravity = Eigen::Vector3d(-1.31, 0.64, -9.70).normalized() * 9.81;
const Eigen::Vector3d kCom(0.02, -0.02, -0.2);  // sensor frame [m]

struct Sample {
  WristSample wrist;
  double mass = 0.0;  // the true load
};

void AddNoise(std::mt19937_64& rng, WristSample* s) {
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    s->wrench.force[i] += 0.1 * noise(rng);
    s->wrench.torque[i] += 0.005 * noise(rng);
  }
}

// 1 kHz samples from `t0` to `t1` of a load of mass(t) at kCom, plus an external force(t) applied
// at the load's CoM (a knock on the basket).
std::vector<Sample> MakeSamples(double t0, double t1, const std::function<double(double)>& mass,
                                const std::function<Eigen::Vector3d(double)>& force, unsigned seed = 3) {
  std::mt19937_64 rng(seed);
  std::vector<Sample> samples;
  for (long k = std::lround(t0 * 1000); k <= std::lround(t1 * 1000); ++k) {
    Sample s;
    s.wrist.t = 0.001 * static_cast<double>(k);
    s.wrist.gravity = kGravity;
    s.wrist.has_motion = true;  // a moving-capable sensor that happens to stand still
    s.mass = mass(s.wrist.t);
    RigidBodyInertia body;
    body.mass = s.mass;
    body.com = kCom;
    s.wrist.wrench = CalcBodyWrench(body, s.wrist);
    const Eigen::Vector3d push = force(s.wrist.t);
    s.wrist.wrench.force += push;
    s.wrist.wrench.torque += kCom.cross(push);
    AddNoise(rng, &s.wrist);
    samples.push_back(s);
  }
  return samples;
}

Eigen::Vector3d NoForce(double) { return Eigen::Vector3d::Zero(); }

std::unique_ptr<PayloadEstimator> Build(const std::string& type, const std::string& yaml = "{tool: {source: none}}") {
  const auto& entry = GetRegistry<PayloadEstimator>().Get(type);
  const std::any config = entry.read_config(ConfigSource("<test>"), YAML::Load(yaml), "estimator." + type);
  return CreateComponent(entry, config, BuildContext{});
}

struct Replay {
  std::vector<PayloadEstimate> estimates;  // one per sample
  std::vector<std::string> columns;
  std::vector<double> last_row;  // the estimator's trace columns after the last sample

  double Column(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i] == name) return last_row[i];
    }
    ADD_FAILURE() << "no trace column " << name;
    return NAN;
  }
};

Replay Feed(const PayloadEstimator& estimator, const std::vector<WristSample>& samples) {
  Replay r;
  auto state = estimator.AllocateState(RunContext{});
  for (const WristSample& s : samples) r.estimates.push_back(estimator.Update(EstimatorInput{s, nullptr}, *state));
  r.columns = estimator.TraceColumns();
  estimator.AppendTrace(*state, &r.last_row);
  return r;
}

Replay Feed(const PayloadEstimator& estimator, const std::vector<Sample>& samples) {
  std::vector<WristSample> wrist;
  for (const Sample& s : samples) wrist.push_back(s.wrist);
  return Feed(estimator, wrist);
}

// The largest |estimate − truth| / truth over samples with from <= t <= to, and where.
std::pair<double, double> WorstRelativeError(const std::vector<Sample>& samples, const Replay& r, double from, double to) {
  double worst = 0.0, when = NAN;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = samples[k].wrist.t;
    if (t < from || t > to) continue;
    const double e = r.estimates[k].valid ? std::abs(r.estimates[k].mass - samples[k].mass) / samples[k].mass : INFINITY;
    if (e > worst) worst = e, when = t;
  }
  return {worst, when};
}

// The smallest eigenvalue of the second moment about the CoM, Σ_c = ½·tr(I_c)·1 − I_c: a density
// exists with that inertia (I_c's principal moments positive and obeying the triangle
// inequalities, the pseudo-inertia positive semi-definite) iff it is ≥ 0.
double SmallestSecondMoment(const Eigen::Matrix3d& inertia) {
  const Eigen::Matrix3d sigma = 0.5 * inertia.trace() * Eigen::Matrix3d::Identity() - inertia;
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sigma).eigenvalues().minCoeff();
}

// 0.3 s of a wrist swivelling about its own axis, gravity along it (the sensor's z): the inertia
// about x and y, and their product, never act on the sensor. The linear fit puts I_o's unseen
// entries at its prior's centre, 0, so the inertia about the CoM it reports, I_o + m·[c]×[c]×, has
// negative moments; the log-Cholesky fit can only report a body.
TEST(CeresInertial, StaysPhysicalWhereTheLinearFitDoesNot) {
  RigidBodyInertia body;
  body.mass = 1.2;
  body.com = Eigen::Vector3d(0.01, -0.02, 0.08);
  body.inertia = Eigen::Vector3d(4e-3, 3e-3, 2e-3).asDiagonal();
  std::mt19937_64 rng(11);
  std::vector<WristSample> samples;
  for (int k = 0; k <= 300; ++k) {
    WristSample s;
    s.t = 0.001 * k;
    s.gravity = Eigen::Vector3d(0, 0, -9.81);
    s.has_motion = true;
    const double w = 2 * M_PI * 2.0;
    s.omega = Eigen::Vector3d(0, 0, 0.5 * w * std::cos(w * s.t));
    s.alpha = Eigen::Vector3d(0, 0, -0.5 * w * w * std::sin(w * s.t));
    s.wrench = CalcBodyWrench(body, s);
    AddNoise(rng, &s);
    samples.push_back(s);
  }
  const std::string yaml = "{estimate_inertia: true, tool: {source: none}}";
  const PayloadEstimate linear = Feed(*Build("recursive_ls", yaml), samples).estimates.back();
  const Replay fit = Feed(*Build("ceres_inertial", yaml), samples);
  const PayloadEstimate& e = fit.estimates.back();
  ASSERT_TRUE(linear.has_inertia && e.has_inertia);
  const double linear_min = SmallestSecondMoment(linear.inertia), fit_min = SmallestSecondMoment(e.inertia);
  std::cout << "smallest second moment: recursive_ls " << linear_min << ", ceres_inertial " << fit_min
            << " kg·m²; principal moments of ceres_inertial "
            << Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(e.inertia).eigenvalues().transpose() << "\n";
  EXPECT_LT(linear_min, 0.0) << "the linear fit was physical here:\n" << linear.inertia;
  EXPECT_GE(fit_min, 0.0) << "ceres_inertial reported no body:\n" << e.inertia;
  // And the part the window does see is right: the mass, and I_c's zz (the swivel's axis).
  ASSERT_TRUE(e.valid);
  EXPECT_LE(std::abs(e.mass - body.mass) / body.mass, 0.01) << "mass " << e.mass;
  EXPECT_NEAR(e.inertia(2, 2), body.inertia(2, 2), 0.2 * body.inertia(2, 2)) << "I_c:\n" << e.inertia;
}

// Isolated spikes: 1 % of the samples carry ±50 N on one force axis. Each is far beyond what
// one sample of a change of load can bring, so it stays out of the fit, and the detector, which
// sees it clipped, does not take it for a change.
TEST(CeresInertial, SpikesOnOnePercentOfTheSamplesDoNotMoveTheMass) {
  const auto estimator = Build("ceres_inertial");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Eigen::Vector3d> spikes(3001, Eigen::Vector3d::Zero());
  int count = 0;
  for (std::size_t k = 500; k < spikes.size(); ++k) {
    if (uniform(rng) >= 0.01) continue;
    spikes[k][static_cast<int>(3 * uniform(rng)) % 3] = uniform(rng) < 0.5 ? -50.0 : 50.0;
    ++count;
  }
  ASSERT_GT(count, 10);
  const auto samples =
      MakeSamples(0.0, 3.0, [](double) { return 2.0; }, [&](double t) { return spikes[std::lround(t * 1000)]; });
  const Replay r = Feed(*estimator, samples);
  const auto [worst, when] = WorstRelativeError(samples, r, 0.5, 3.0);
  EXPECT_LE(worst, 0.01) << "the 2 kg estimate moved by " << 100 * worst << " % at t = " << when;
  EXPECT_EQ(r.Column("restarts"), 0);
  EXPECT_GE(r.Column("outliers"), count / 2) << "spikes kept out of the fit (" << count << " spikes)";
}

// Steps, ramps, unloads and knocks, for every estimator with the shared detector.
class LoadChange : public ::testing::TestWithParam<std::string> {};

// A step of load, 1 kg → 2 kg at t = 1 s: within 1 % of the new mass 0.2 s after the step. One
// alarm for the step, and at most one more: the onset the CUSUM names is where its statistic last
// left zero, which noise can put a few samples before the step, and the new load's first fit,
// which holds them, can be off enough for the next samples to alarm again.
TEST_P(LoadChange, AStepOfLoadIsFollowedWithinAFifthOfASecond) {
  const auto estimator = Build(GetParam());
  const auto samples = MakeSamples(0.0, 2.0, [](double t) { return t < 1.0 ? 1.0 : 2.0; }, NoForce);
  const Replay r = Feed(*estimator, samples);
  const auto before = WorstRelativeError(samples, r, 0.5, 0.999);
  EXPECT_LE(before.first, 0.01) << "before the step: " << 100 * before.first << " % at t = " << before.second;
  const auto after = WorstRelativeError(samples, r, 1.2, 2.0);
  EXPECT_LE(after.first, 0.01) << "after the step: " << 100 * after.first << " % at t = " << after.second;
  EXPECT_GE(r.Column("restarts"), 1);
  EXPECT_LE(r.Column("restarts"), 2);
}

// The Fig. 6 load: 2 kg put in over 0.5 s (smooth step) onto 1.5 kg. Within 1 % of the new
// mass 0.2 s after the ramp ends, and within 1 % of the old one before it starts.
TEST_P(LoadChange, ALoadPutInOverHalfASecondIsFollowed) {
  const auto estimator = Build(GetParam());
  auto smooth = [](double x) {
    const double s = std::clamp(x, 0.0, 1.0);
    return s * s * (3 - 2 * s);
  };
  const auto samples = MakeSamples(0.0, 2.5, [&](double t) { return 1.5 + 2.0 * smooth((t - 1.0) / 0.5); }, NoForce);
  const Replay r = Feed(*estimator, samples);
  const auto before = WorstRelativeError(samples, r, 0.5, 0.999);
  EXPECT_LE(before.first, 0.01) << "before the ramp: " << 100 * before.first << " % at t = " << before.second;
  const auto after = WorstRelativeError(samples, r, 1.7, 2.5);
  EXPECT_LE(after.first, 0.01) << "after the ramp: " << 100 * after.first << " % at t = " << after.second;
  EXPECT_GE(r.Column("restarts"), 1) << "the ramp is a change";
}

// The load taken out, 2 kg → nothing at t = 1 s: within 20 g of zero 0.2 s later (the acceptance's
// bound below 2 kg, where 1 % would ask for less than the noise allows so soon).
TEST_P(LoadChange, AnUnloadIsFollowedWithinAFifthOfASecond) {
  const auto estimator = Build(GetParam());
  const auto samples = MakeSamples(0.0, 2.0, [](double t) { return t < 1.0 ? 2.0 : 0.0; }, NoForce);
  const Replay r = Feed(*estimator, samples);
  double worst = 0.0, when = NAN;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (samples[k].wrist.t < 1.2) continue;
    const double error = std::abs(r.estimates[k].mass - samples[k].mass);
    if (!r.estimates[k].valid || error > worst) {
      worst = r.estimates[k].valid ? error : INFINITY;
      when = samples[k].wrist.t;
    }
  }
  EXPECT_LE(worst, 0.02) << "after the unload: " << worst << " kg at t = " << when;
  EXPECT_GE(r.Column("restarts"), 1);
}

// A knock on the basket, 40 N for 50 ms straight down, is a change of the wrench like any other
// (no sensor on the wrist tells them apart while it lasts): followed, and when it ends the 2 kg
// are back within 1 % in 0.2 s.
TEST_P(LoadChange, AKnockIsFollowedAndLeftBehind) {
  const auto estimator = Build(GetParam());
  const auto samples = MakeSamples(0.0, 2.0, [](double) { return 2.0; }, [&](double t) {
    return t >= 1.0 && t < 1.05 ? Eigen::Vector3d(40.0 * kGravity.normalized()) : Eigen::Vector3d::Zero();
  });
  const Replay r = Feed(*estimator, samples);
  const auto before = WorstRelativeError(samples, r, 0.5, 0.999);
  EXPECT_LE(before.first, 0.01) << "before the knock: " << 100 * before.first << " % at t = " << before.second;
  const auto after = WorstRelativeError(samples, r, 1.25, 2.0);
  EXPECT_LE(after.first, 0.01) << "after the knock: " << 100 * after.first << " % at t = " << after.second;
}

INSTANTIATE_TEST_SUITE_P(Builtins, LoadChange, ::testing::Values("ceres_inertial", "recursive_ls", "kalman"));

}  // namespace
}  // namespace counterpoise
