// The shared change detector (core/model/payload_math.h, ChangeDetector) and `recursive_ls`, on
// wrist samples made from first principles: wrench = the Newton–Euler wrench of a known load
// (CalcBodyWrench), plus a sensor bias, white noise and, where stated, quantisation; every random
// stream seeded.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/framework/registry.h"
#include "core/model/payload_math.h"
#include "estimators/barycentric_model.h"
#include "tests/support/shaking_wrist.h"

namespace counterpoise {
namespace {

// --- The detector on standardised innovations ---------------------------------------------------

// Siegmund's in-control run length at the threshold CusumThreshold gives is the one asked for.
TEST(ChangeDetector, ThresholdInvertsSiegmundsRunLength) {
  for (const double L : {1e3, 7.2e3, 7.2e6}) {
    const double h = CusumThreshold(0.5, L);
    const double b = h + 1.166;
    const double arl = (std::exp(b) - b - 1) / 0.5;
    EXPECT_NEAR(arl / L, 1.0, 1e-6) << "L = " << L << ", h = " << h;
  }
}

// White N(0, 1) innovations at 100 Hz for 50 hours with one false alarm an hour asked: the count
// is Poisson-like around 50 (Siegmund's approximation is good to a few per cent at k = 1/2); a
// factor-of-two band is far outside its spread (±3σ ≈ ±21) and still fails a threshold off by
// one unit of h (a factor e in run length).
TEST(ChangeDetector, FalseAlarmRateIsTheConfiguredOne) {
  std::mt19937_64 rng(21);
  std::normal_distribution<double> normal(0.0, 1.0);
  ChangeDetector detector;
  long alarms = 0;
  const long n = 50L * 3600 * 100;
  for (long k = 0; k < n; ++k) alarms += detector.Feed(0.01 * static_cast<double>(k), normal(rng), 1.0);
  EXPECT_GE(alarms, 25) << "false alarms in 50 h";
  EXPECT_LE(alarms, 100) << "false alarms in 50 h";
}

// A shift of δ predictive standard deviations is found after about (h + 1.166)/(δ − 1/2) samples
// (Wald), and the onset it names is within that delay of the true one.
TEST(ChangeDetector, FindsAShiftAndItsOnset) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const double shift : {1.0, 3.0, -10.0}) {
    ChangeDetector detector;
    long alarm_at = -1;
    for (long k = 0; k < 200000 && alarm_at < 0; ++k) {
      const double z = normal(rng) + (k >= 100000 ? shift : 0.0);
      if (detector.Feed(0.001 * static_cast<double>(k), z, 1.0) && k >= 100000) alarm_at = k;
    }
    ASSERT_GE(alarm_at, 100000) << "shift " << shift << " never found";
    const double expected = (detector.threshold + 1.166) / (std::abs(shift) - 0.5);
    EXPECT_LE(alarm_at - 100000, 3 * expected + 2) << "shift " << shift << ": delay in samples";
    EXPECT_NEAR(detector.onset, 100.0, 0.001 * (3 * expected + 2)) << "shift " << shift;
    EXPECT_EQ(detector.alarm_side, shift > 0 ? 1 : -1);
  }
}

// --- recursive_ls on first-principles logs -------------------------------------------------------

// The recording-shaped log of the conformance suite (core/model/payload_math.h): 30 poses one
// second apart, bias (12, −7, 15) N and (0.6, −0.3, 0.8) N·m, 1.166 kg at (0.01, −0.02, 0.08) m.
StaticPoseLogSpec Spec(double rate) {
  StaticPoseLogSpec spec;
  spec.rate = rate;
  return spec;
}

RigidBodyInertia Load(double mass, const Eigen::Vector3d& com) {
  RigidBodyInertia body;
  body.mass = mass;
  body.com = com;
  return body;
}

// The linear estimators share these tests; `kalman` has no linear drift (its bias is a random walk).
class LinearEstimator : public ::testing::TestWithParam<std::string> {};

std::unique_ptr<PayloadEstimator> Build(const std::string& type, const std::string& yaml) {
  const auto& entry = GetRegistry<PayloadEstimator>().Get(type);
  const std::any config = entry.read_config(ConfigSource("<test>"), YAML::Load(yaml), "estimator." + type);
  return CreateComponent(entry, config, BuildContext{});
}

struct Fed {
  std::vector<PayloadEstimate> estimates;
  std::vector<double> trace;
  double restarts() const { return trace[0]; }
  double noise_force() const { return trace[2]; }
};

Fed Feed(const PayloadEstimator& estimator, const std::vector<WristSample>& samples) {
  Fed r;
  auto state = estimator.AllocateState(RunContext{});
  for (const auto& s : samples) r.estimates.push_back(estimator.Update(EstimatorInput{s, nullptr}, *state));
  estimator.AppendTrace(*state, &r.trace);
  return r;
}

// The error of the CoM over its observed axes [m].
double ObservedComError(const PayloadEstimate& e, const Eigen::Vector3d& com) {
  double sq = 0;
  for (int i = 0; i < 3; ++i) {
    if (e.com_observed[i]) sq += std::pow(e.com[i] - com[i], 2);
  }
  return std::sqrt(sq);
}

const RigidBodyInertia kLoad = Load(1.166, Eigen::Vector3d(0.01, -0.02, 0.08));

// Tens of static poses one second apart, with an unknown bias of 5–20 N and 0.2–1 N·m: at 1 kHz
// and with one sample a pose (1 Hz), constant bias and a bias drifting over the first half.
TEST_P(LinearEstimator, StaticPosesWithAnUnknownBias) {
  const auto constant = Build(GetParam(), "{estimate_bias: true, tool: {source: none}}");
  const auto linear = Build(GetParam(), GetParam() == "recursive_ls" ? "{estimate_bias: true, bias_drift: linear, tool: {source: none}}"
                                                        : "{estimate_bias: true, tool: {source: none}}");
  for (const double rate : {1.0, 1000.0}) {
    for (const double drift : {0.0, 0.004}) {
      // At 1 kHz a drift that stops is neither constant nor linear: recursive_ls's detector
      // splits its first half into loads, and the bias's walk (what each carries over ages) is
      // what brings the constant second half back to the truth. Its defaults hold it.
      const bool splits = GetParam() == "recursive_ls" && rate > 1 && drift > 0;
      SCOPED_TRACE("rate " + std::to_string(rate) + " Hz, drift " + std::to_string(drift));
      StaticPoseLogSpec spec = Spec(rate);
      // As in the recording: the bias drifts over the first half, then stays.
      spec.drift_until = drift > 0 ? 15.0 : 0.0;
      spec.force_drift = drift * spec.force_bias;
      spec.torque_drift = drift * spec.torque_bias;
      const auto samples = MakeStaticPoseLog(spec);
      const Fed r = Feed(drift == 0 || splits ? *constant : *linear, samples);
      const PayloadEstimate& e = r.estimates.back();
      ASSERT_TRUE(e.valid);
      EXPECT_LE(std::abs(e.mass - kLoad.mass) / kLoad.mass, 0.005) << "mass " << e.mass << " kg";
      EXPECT_EQ(e.com_observed.sum(), 3) << "several poses show every CoM axis";
      EXPECT_LE(ObservedComError(e, kLoad.com), 0.002) << "CoM " << e.com.transpose();
      if (!splits) {
        EXPECT_EQ(r.restarts(), 0) << "no change of load";
      }
    }
  }
}

// A sensor three times noisier than the config says, and quantised (0.1 N, 0.005 N·m steps):
// the noise level is estimated, so it neither restarts nor loses accuracy.
TEST_P(LinearEstimator, EstimatesTheNoiseLevel) {
  const auto estimator = Build(GetParam(), "{estimate_bias: true, tool: {source: none}}");
  StaticPoseLogSpec spec = Spec(1000);
  spec.force_sigma = 0.3;
  spec.torque_sigma = 0.015;
  spec.force_quantum = 0.1;
  spec.torque_quantum = 0.005;
  const auto samples = MakeStaticPoseLog(spec);
  const Fed r = Feed(*estimator, samples);
  const PayloadEstimate& e = r.estimates.back();
  EXPECT_EQ(r.restarts(), 0);
  // The residual std includes the quantisation's q/√12.
  const double expected = std::sqrt(0.09 + 0.01 / 12);
  EXPECT_NEAR(r.noise_force(), expected, 0.05 * expected);
  EXPECT_LE(std::abs(e.mass - kLoad.mass) / kLoad.mass, 0.005) << "mass " << e.mass << " kg";
  EXPECT_LE(ObservedComError(e, kLoad.com), 0.002) << "CoM " << e.com.transpose();
}

// A step of 2 kg after 20 poses: detected, and the bias carried over, so the new mass is known
// within 1 % in 0.2 s though the new load is seen in one pose only.
TEST_P(LinearEstimator, AStepOfLoadKeepsTheBias) {
  const auto estimator = Build(GetParam(), "{estimate_bias: true, tool: {source: none}}");
  const double step = 20.5;
  const auto samples = MakeStaticPoseLog(Spec(1000), [&](double t) {
    return t < step ? kLoad : Load(kLoad.mass + 2.0, Eigen::Vector3d(0.0, 0.01, 0.05));
  });
  const Fed r = Feed(*estimator, samples);
  // kalman may alarm again shortly after the step: its new load is fitted from the few samples
  // since the onset, which its next innovations can still tell apart.
  if (GetParam() == "recursive_ls") {
    EXPECT_EQ(r.restarts(), 1);
  }
  if (GetParam() == "kalman") {
    EXPECT_GE(r.restarts(), 1);
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double t = samples[k].t;
    if (t < step + 0.2 || t >= 21.0) continue;
    const PayloadEstimate& e = r.estimates[k];
    ASSERT_TRUE(e.valid) << "t = " << t;
    ASSERT_LE(std::abs(e.mass - 3.166) / 3.166, 0.01) << "t = " << t << ": " << e.mass << " kg";
  }
}

// A shaking wrist (tests/support/shaking_wrist.h, angular accelerations up to 14 rad/s²) holding
// a 2 kg box of 0.01–0.02 kg·m² about its CoM, 6 cm out: the inertia's torque, up to 0.4 N·m, is
// 80 times the torque noise. Fitted with the inertia, the innovations are white and the detector
// stays quiet. Left out, that torque is a misfit that follows the motion, correlated from sample
// to sample, and both estimators take it for changes of load within the first second
// (`recursive_ls` 71 alarms over these 10 s, `kalman` 55; a point mass 6 cm out, 3 each): under
// motion this fast the inertia belongs in the model (docs/estimators.md, "Conformance").
TEST_P(LinearEstimator, ShakingWithTheInertiaFittedIsNoChangeOfLoad) {
  const auto estimator = Build(GetParam(), "{tool: {source: none}, estimate_inertia: true}");
  RigidBodyInertia box = Load(2.0, Eigen::Vector3d(0.02, 0.01, 0.06));
  box.inertia = Eigen::Vector3d(0.02, 0.015, 0.01).asDiagonal();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<WristSample> samples;
  for (int k = 0; k < 10000; ++k) {
    WristSample s = testing::ShakingWristMotion(0.001 * k);
    const Wrench w = CalcBodyWrench(box, s);
    for (int i = 0; i < 3; ++i) {
      s.wrench.force[i] = w.force[i] + 0.1 * unit(rng);
      s.wrench.torque[i] = w.torque[i] + 0.005 * unit(rng);
    }
    samples.push_back(s);
  }
  const Fed r = Feed(*estimator, samples);
  const PayloadEstimate& e = r.estimates.back();
  EXPECT_EQ(r.restarts(), 0) << "alarms on a load that did not change";
  ASSERT_TRUE(e.valid);
  EXPECT_LE(std::abs(e.mass - box.mass) / box.mass, 0.01) << "mass " << e.mass << " kg";
  EXPECT_LE((e.com - box.com).norm(), 0.002) << "CoM " << e.com.transpose();
}

// A still hand with no bias fitted: mass and the CoM perpendicular to gravity from one pose; the
// CoM along gravity is not observed (its posterior std stays the prior's).
TEST_P(LinearEstimator, OnePoseObservesOnlyTheCoMAcrossGravity) {
  const auto estimator = Build(GetParam(), "{tool: {source: none}}");
  StaticPoseLogSpec spec = Spec(1000);
  spec.poses = 1;
  spec.force_bias.setZero();
  spec.torque_bias.setZero();
  const auto samples = MakeStaticPoseLog(spec);
  const PayloadEstimate e = Feed(*estimator, samples).estimates.back();
  const Eigen::Vector3d down = StaticPoseGravity(0, 1).normalized();
  EXPECT_LE(std::abs(e.mass - kLoad.mass), 0.002);
  int observed_along = 0;
  for (int i = 0; i < 3; ++i) observed_along += e.com_observed[i] && std::abs(down[i]) > 0.5;
  EXPECT_EQ(observed_along, 0) << "an axis near gravity counted as observed: " << e.com_observed.transpose();
  Eigen::Vector3d d = e.com - kLoad.com;
  d -= down * down.dot(d);
  EXPECT_LE(d.norm(), 0.002) << "CoM across gravity off by " << d.norm();
}

// --- kalman's covariance update ------------------------------------------------------------------

// BarycentricModel::JosephUpdate (kalman's update) against the textbook Joseph form
// (I − KΦ)·P·(I − KΦ)ᵀ + K·R·Kᵀ in long double, from the broad prior over 1000 samples of a
// shaking wrist (mass, first moment and bias: p = 10). The error of each entry, relative to the
// reference's stds, stays under 1e-9; the short form P − (Φ·P)ᵀ·S⁻¹·(Φ·P), equal in exact
// arithmetic, exceeds that bound on the same samples, which is why the Joseph form is kept
// (measured: 4.7e-11 against 4.2e-9).
TEST(BarycentricModel, JosephUpdateKeepsLongDoubleAccuracy) {
  using LMat = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const BarycentricModel model(false, true, false);
  const int p = model.params;
  Eigen::Matrix<double, 6, 1> r;
  r << 0.01, 0.01, 0.01, 2.5e-5, 2.5e-5, 2.5e-5;
  MatP joseph = model.prior_std.cwiseAbs2().asDiagonal(), short_form = joseph;
  LMat reference = joseph.cast<long double>();
  VecP theta = VecP::Zero(p);
  double joseph_error = 0.0, short_error = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = 0.001 * k;
    WristSample s = testing::ShakingWristMotion(t);
    Regressor phi;
    model.Fill(s, 0.0, &phi);
    const Eigen::Matrix<double, 6, 1> y = Eigen::Matrix<double, 6, 1>::Zero();

    BarycentricModel::Prediction pred;
    model.Predict(phi, y, theta, joseph, r[0], r[3], &pred);
    Eigen::Matrix<double, 6, 6> s_inverse;
    BarycentricModel::JosephUpdate(phi, pred, r, &theta, &joseph, &s_inverse);

    model.Predict(phi, y, theta, short_form, r[0], r[3], &pred);
    const Regressor w = pred.llt.matrixL().solve(pred.phi_p);
    short_form -= w.transpose() * w;

    const LMat phi_l = phi.cast<long double>();
    LMat S = phi_l * reference * phi_l.transpose();
    S.diagonal() += r.cast<long double>();
    const LMat gain = S.llt().solve(phi_l * reference).transpose();  // K = P·Φᵀ·S⁻¹
    const LMat a = LMat::Identity(p, p) - gain * phi_l;
    const LMat next = a * reference * a.transpose() + gain * r.cast<long double>().asDiagonal() * gain.transpose();
    reference = 0.5 * (next + next.transpose());

    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < p; ++j) {
        const long double scale = std::sqrt(reference(i, i) * reference(j, j));
        joseph_error = std::max(joseph_error, static_cast<double>(std::fabs(joseph(i, j) - reference(i, j)) / scale));
        short_error = std::max(short_error, static_cast<double>(std::fabs(short_form(i, j) - reference(i, j)) / scale));
      }
    }
  }
  EXPECT_LT(joseph_error, 1e-9);
  EXPECT_GT(short_error, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Builtins, LinearEstimator, ::testing::Values("recursive_ls", "kalman"));

}  // namespace
}  // namespace counterpoise
