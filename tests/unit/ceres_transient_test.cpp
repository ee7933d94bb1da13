// ceres_inertial under transients, on synthetic wrist samples from a known load: a knock on the
// basket and isolated spikes must not move the mass, a change of load must still be followed — a
// step after change.confirm_time, an object put in over 0.5 s (as in Fig. 6) continuously.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/model/payload_math.h"
#include "core/framework/registry.h"

namespace counterpoise {
namespace {

// The hand as in the Fig. 6 runs: static, gravity tilted a little in the sensor frame.
const Eigen::Vector3d kGravity = Eigen::Vector3d(-1.31, 0.64, -9.70).normalized() * 9.81;
const Eigen::Vector3d kCom(0.02, -0.02, -0.2);  // sensor frame [m]

struct Sample {
  WristSample wrist;
  double mass = 0.0;  // the true load
};

// 1 kHz samples from `t0` to `t1` of a load of mass(t) at kCom, plus an external force(t) applied
// at the load's CoM (a knock on the basket), with F/T noise σ_f = 0.1 N, σ_n = 0.005 N·m.
std::vector<Sample> MakeSamples(double t0, double t1, const std::function<double(double)>& mass,
                                const std::function<Eigen::Vector3d(double)>& force, unsigned seed = 3) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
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
    for (int i = 0; i < 3; ++i) {
      s.wrist.wrench.force[i] += 0.1 * noise(rng);
      s.wrist.wrench.torque[i] += 0.005 * noise(rng);
    }
    samples.push_back(s);
  }
  return samples;
}

Eigen::Vector3d NoForce(double) { return Eigen::Vector3d::Zero(); }

std::unique_ptr<PayloadEstimator> BuildCeres(const std::string& yaml = "{tool: {source: none}}") {
  const auto& entry = GetRegistry<PayloadEstimator>().Get("ceres_inertial");
  const std::any config = entry.read_config(ConfigSource("<test>"), YAML::Load(yaml), "estimator.ceres_inertial");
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

Replay Feed(const PayloadEstimator& estimator, const std::vector<Sample>& samples) {
  Replay r;
  auto state = estimator.AllocateState(RunContext{});
  for (const Sample& s : samples) r.estimates.push_back(estimator.Update(EstimatorInput{s.wrist, nullptr}, *state));
  r.columns = estimator.TraceColumns();
  estimator.AppendTrace(*state, &r.last_row);
  return r;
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

// A knock on the basket: 40 N for 50 ms, straight down (it looks exactly like 4 kg more) or
// sideways. It is shorter than change.confirm_time, so its samples are quarantined and dropped.
TEST(CeresTransients, ABumpOf50msDoesNotMoveTheMass) {
  const auto estimator = BuildCeres();
  for (const Eigen::Vector3d& direction : {Eigen::Vector3d(kGravity.normalized()), Eigen::Vector3d(0, 1, 0)}) {
    SCOPED_TRACE("bump along " + std::to_string(direction.x()) + ", " + std::to_string(direction.y()) + ", " +
                 std::to_string(direction.z()));
    const auto samples = MakeSamples(0.0, 2.0, [](double) { return 2.0; }, [&](double t) {
      return t >= 1.0 && t < 1.05 ? Eigen::Vector3d(40.0 * direction) : Eigen::Vector3d::Zero();
    });
    const Replay r = Feed(*estimator, samples);
    const auto [worst, when] = WorstRelativeError(samples, r, 0.5, 2.0);
    EXPECT_LE(worst, 0.05) << "the 2 kg estimate moved by " << 100 * worst << " % at t = " << when;
    EXPECT_EQ(r.Column("transients"), 1) << "the bump is one transient";
    EXPECT_EQ(r.Column("restarts"), 0) << "and no change of load";
  }
}

// Isolated spikes: 1 % of the samples carry ±50 N on one force axis.
TEST(CeresTransients, SpikesOnOnePercentOfTheSamplesDoNotMoveTheMass) {
  const auto estimator = BuildCeres();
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
  EXPECT_LE(worst, 0.05) << "the 2 kg estimate moved by " << 100 * worst << " % at t = " << when;
  EXPECT_EQ(r.Column("restarts"), 0);
  EXPECT_GE(r.Column("transients"), 0.9 * count) << "each spike rode out as a transient (" << count << " spikes)";
}

// A real step of load, 1 kg → 2 kg at t = 1 s: held at 1 kg while it might still be a knock, then
// followed. Stated time: confirm_time (0.1 s) plus 20 ms to solve on the new samples.
TEST(CeresTransients, AStepOfLoadIsFollowedAfterConfirmTime) {
  const auto estimator = BuildCeres();
  const auto samples = MakeSamples(0.0, 2.0, [](double t) { return t < 1.0 ? 1.0 : 2.0; }, NoForce);
  const Replay r = Feed(*estimator, samples);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = samples[k].wrist.t;
    const PayloadEstimate& e = r.estimates[k];
    if (t >= 0.5 && t < 1.0) {
      ASSERT_TRUE(e.valid && std::abs(e.mass - 1.0) <= 0.02) << "t = " << t << ": " << e.mass << " kg before the step";
    }
    if (t >= 1.0 && t < 1.09) {
      ASSERT_TRUE(e.valid && std::abs(e.mass - 1.0) <= 0.02) << "t = " << t << ": " << e.mass << " kg: held while unconfirmed";
    }
    if (t >= 1.12) {
      ASSERT_TRUE(e.valid && std::abs(e.mass - 2.0) <= 0.04) << "t = " << t << ": " << e.mass << " kg, 2 kg expected";
    }
  }
  EXPECT_EQ(r.Column("restarts"), 1);
}

// The Fig. 6 load: 2 kg put in over 0.5 s (smooth step) onto 1.5 kg. It never jumps off the fit,
// so nothing is quarantined or held: the estimate follows continuously. Bounds: the fit over the
// window of a changing load (25 samples) is the load at its middle, 12 ms back, and a solve comes
// every 10 ms, so the estimate is at most 22 ms behind: at the ramp's fastest, 6 kg/s, 0.132 kg,
// plus 3 σ of a 25-sample mass (6 g). Between two solves it moves by what 10 ms of ramp bring,
// 0.06 kg, plus that noise (the old detector restarted the window every 0.1 s during such a load
// and jumped by 0.3 kg after each restart).
TEST(CeresTransients, ALoadPutInOverHalfASecondIsFollowedContinuously) {
  const auto estimator = BuildCeres();
  auto smooth = [](double x) {
    const double s = std::clamp(x, 0.0, 1.0);
    return s * s * (3 - 2 * s);
  };
  const auto samples = MakeSamples(0.0, 2.0, [&](double t) { return 1.5 + 2.0 * smooth((t - 1.0) / 0.5); }, NoForce);
  const Replay r = Feed(*estimator, samples);
  double worst = 0.0, when = NAN, largest_step = 0.0, step_at = NAN;
  for (std::size_t k = 1; k < samples.size(); ++k) {
    const double t = samples[k].wrist.t;
    if (t < 0.5) continue;
    ASSERT_TRUE(r.estimates[k].valid) << "t = " << t;
    const double e = std::abs(r.estimates[k].mass - samples[k].mass);
    if (e > worst) worst = e, when = t;
    const double step = std::abs(r.estimates[k].mass - r.estimates[k - 1].mass);
    if (step > largest_step) largest_step = step, step_at = t;
  }
  EXPECT_LE(worst, 0.138) << "the estimate fell " << worst << " kg behind at t = " << when;
  EXPECT_LE(largest_step, 0.07) << "the estimate jumped by " << largest_step << " kg at t = " << step_at;
  EXPECT_EQ(r.Column("restarts"), 0);
  EXPECT_EQ(r.Column("transients"), 0);
  // The CoM along gravity is not observed in this static pose: it stays where it was, rather than
  // jumping with each short window of the changing load.
  const Eigen::Vector3d down = kGravity.normalized();
  double along_min = INFINITY, along_max = -INFINITY;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (samples[k].wrist.t < 0.5) continue;
    const double along = down.dot(r.estimates[k].com);
    along_min = std::min(along_min, along);
    along_max = std::max(along_max, along);
  }
  EXPECT_LE(along_max - along_min, 0.001) << "the CoM along gravity moved between " << along_min << " and " << along_max;
}

}  // namespace
}  // namespace counterpoise
