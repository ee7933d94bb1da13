// `kalman`: a Kalman filter on the linear model of `recursive_ls` (estimators/barycentric_model.h):
// the barycentric parameters θ = (m, m·c, [I_o], [b]) as a state under a small random walk, the
// wrench rows as measurements. The random walk lets the parameters move slowly (a bias drifting,
// a load settling in the basket) without a window; steps of load are the shared detector's
// (core/model/payload_math.h, ChangeDetector) on the standardised innovation, so the filter need
// not forget quickly to follow them: on an alarm the state is refitted over the samples since the
// change's onset, the load from the broad prior and the bias, a property of the sensor, from what
// the filter had of it just before that onset (Restart).
//
// The noise variance of each group (force, torque) is estimated from the residuals after each
// update (plus one sample's worth at the configured sigma), see Update. The update is O(1) a sample
// in fixed-size storage; the prior, broad, matters only for what the data does not see.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/framework/registry.h"
#include "core/model/payload_math.h"
#include "estimators/barycentric_model.h"

namespace counterpoise {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct KalmanConfig : LinearEstimatorKeys {
  double mass_walk = 0.001;
  double com_walk = 0.0001;

  // The filter's only memory of the bias within a load is this walk, so it follows a drift by
  // it: wider than the walk of the least-squares fits, which only ages what a change of load
  // carries over (estimators/barycentric_model.h, KeptBias).
  KalmanConfig() { bias_walk = BiasWalkKeys{0.05, 0.0025}; }

  template <class A>
  void Visit(A& a) {
    VisitModel(a);
    VisitNoise(a);
    a("mass_walk", mass_walk,
      Doc("random walk of the mass, std after one second (a load settling); steps are the detector's "
          "[kg/√s]")
          .Min(0));
    a("com_walk", com_walk, Doc("random walk of each first-moment entry m·c, std after one second [kg·m/√s]").Min(0));
    bias_walk.Visit(a, "random walk of the force bias, std after one second [N/√s]");
    VisitEstimate(a);
  }
};

class KalmanEstimator final : public LinearEstimatorBase {
 public:
  using Config = KalmanConfig;

  KalmanEstimator(const Config& config, const BuildContext& context)
      : LinearEstimatorBase(config, context, false), config_(config) {
    walk_var_.setZero(model_.params);
    walk_var_[0] = config.mass_walk * config.mass_walk;
    walk_var_.segment<3>(1).setConstant(config.com_walk * config.com_walk);
    walk_var_.tail(model_.params - model_.bias_at) = config.bias_walk.Variance(model_);
  }

  struct State : StateBase {
    VecP theta;
    MatP covariance;
    double force_excess = 0.0, torque_excess = 0.0;  // Σ |e|² − tr(ΦPΦᵀ), each group
    // The same since each side of the detector left zero: a change's samples, taken back on an alarm.
    double up_excess[3] = {0, 0, 0}, down_excess[3] = {0, 0, 0};  // force, torque, samples
    Sums up, down;  // the samples since each side left zero, for the new load on an alarm
    Sums load;      // the samples since the load began, for a refit at a new noise level
    BarycentricModel::Prediction prediction;  // scratch: the sample's
    Sums sample;    // scratch: the last sample's
    KeptBias kept;  // the bias as the filter had it at the last change of load
    KeptBias up_onset, down_onset;  // the same where each side of the detector last left zero
    MatP kept_info, info;  // scratch
    VecP kept_rhs, rhs;
    Eigen::LLT<MatP> llt;
    double built_force_var = 0.0, built_torque_var = 0.0;  // the noise the samples were weighed at
    double samples = 0.0;
    double last_t = NAN;
  };

  std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const override {
    auto st = std::make_unique<State>();
    InitState(run, st.get());
    st->theta.setZero(model_.params);
    st->up.Clear(model_.params);
    st->down.Clear(model_.params);
    st->load.Clear(model_.params);
    st->covariance = model_.prior_std.cwiseAbs2().asDiagonal();
    st->built_force_var = st->force_var;
    st->built_torque_var = st->torque_var;
    return st;
  }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState& base) const override {
    State& st = base.As<State>();
    const WristSample& s = input.sample;
    Vector6 y;
    if (!Compensate(s, st, &y)) return st.estimate;
    Regressor phi;
    model_.Fill(s, 0.0, &phi);

    // Predict: the random walk over the time since the last sample.
    if (!std::isnan(st.last_t)) st.covariance.diagonal() += walk_var_ * std::max(0.0, s.t - st.last_t);
    st.last_t = s.t;

    BarycentricModel::Prediction& pred = st.prediction;
    model_.Predict(phi, y, st.theta, st.covariance, st.force_var, st.torque_var, &pred);
    st.z = model_.StandardisedInnovation(pred, phi, DetectorCom(st));
    const bool up_fresh = st.detector.up <= 0, down_fresh = st.detector.down <= 0;
    const bool alarm = st.detector.Feed(s.t, st.z, config_.change.false_alarms_per_hour);
    st.sample.Set(phi, y);
    if (up_fresh) std::fill(st.up_excess, st.up_excess + 3, 0.0);
    if (down_fresh) std::fill(st.down_excess, st.down_excess + 3, 0.0);
    if (up_fresh) st.up.Clear(model_.params);
    if (down_fresh) st.down.Clear(model_.params);
    if (model_.params > model_.load_params) {
      // The bias where a side leaves zero, before this sample (its first) updates the state.
      const int b = model_.params - model_.load_params;
      const bool up_left = up_fresh && (st.detector.up > 0 || (alarm && st.detector.alarm_side > 0));
      const bool down_left = down_fresh && (st.detector.down > 0 || (alarm && st.detector.alarm_side < 0));
      if (up_left) st.up_onset.Keep(st.theta.tail(b), st.covariance.bottomRightCorner(b, b), s.t);
      if (down_left) st.down_onset.Keep(st.theta.tail(b), st.covariance.bottomRightCorner(b, b), s.t);
    }
    if (alarm) {
      const double* pending = st.detector.alarm_side > 0 ? st.up_excess : st.down_excess;
      st.force_excess -= pending[0];
      st.torque_excess -= pending[1];
      st.samples -= pending[2];
      std::fill(st.up_excess, st.up_excess + 3, 0.0);
      std::fill(st.down_excess, st.down_excess + 3, 0.0);
      if (st.detector.alarm_side > 0) {
        Restart(st, st.up, st.up_onset);
      } else {
        Restart(st, st.down, st.down_onset);
      }
      st.up.Clear(model_.params);
      st.down.Clear(model_.params);
      model_.Predict(phi, y, st.theta, st.covariance, st.force_var, st.torque_var, &pred);  // from the new load
    } else {
      // A side back at zero starts again at the next sample (fresh): its sums need not grow.
      if (st.detector.up > 0) st.up.Add(st.sample);
      if (st.detector.down > 0) st.down.Add(st.sample);
    }
    st.load.Add(st.sample);

    Eigen::Matrix<double, 6, 1> r;
    r << Eigen::Vector3d::Constant(st.force_var), Eigen::Vector3d::Constant(st.torque_var);
    Matrix6 s_inverse;
    BarycentricModel::JosephUpdate(phi, pred, r, &st.theta, &st.covariance, &s_inverse);

    // The noise level from the residuals after the update, r = y − Φθ⁺: E[rrᵀ] = R − Φ·P⁺·Φᵀ, so
    // |r|² + tr(Φ·P⁺·Φᵀ) estimates tr(R) of each group, with a spread bounded by R itself. With
    // M = Φ·P·Φᵀ, Φ·P⁺·Φᵀ = M − M·S⁻¹·M: 6 × 6 arithmetic, not another pass over P.
    const Vector6 residual = y - phi.lazyProduct(st.theta);
    Matrix6 M = pred.S;
    M.diagonal() -= r;
    const Matrix6 X = s_inverse * M;
    const Vector6 explained = M.diagonal() - M.cwiseProduct(X.transpose()).rowwise().sum();
    const double excess_f = residual.head<3>().squaredNorm() + explained.head<3>().sum();
    const double excess_n = residual.tail<3>().squaredNorm() + explained.tail<3>().sum();
    if (!alarm) {  // the alarm's own sample belongs to the change
      st.force_excess += excess_f;
      st.torque_excess += excess_n;
      st.samples += 1.0;
      for (double* pending : {st.up_excess, st.down_excess}) {
        pending[0] += excess_f;
        pending[1] += excess_n;
        pending[2] += 1.0;
      }
    }
    const double sf2 = config_.force_sigma * config_.force_sigma, sn2 = config_.torque_sigma * config_.torque_sigma;
    st.force_var = (3 * sf2 + st.force_excess) / (3 + 3 * st.samples);
    st.torque_var = (3 * sn2 + st.torque_excess) / (3 + 3 * st.samples);
    if (OffByMoreThanTwo(st.force_var, st.built_force_var) || OffByMoreThanTwo(st.torque_var, st.built_torque_var)) {
      Refit(st, s.t);
    }

    FillEstimate(st.theta, st.covariance, st);
    return st.estimate;
  }

 private:
  // A filter weighs each sample at the noise level known when it came. Where that level was far
  // off (the configured sigma before the residuals told it, or a quiet start before the wrist
  // shook), the early samples would keep a weight the later ones do not have: the estimate then
  // holds to them and its innovations drift, which the detector takes for a change. Weights off
  // by a factor r cost (1 + r)²/4r of the variance of the rightly weighted fit (two equal halves
  // of the data): 12.5 % at r = 2, the most this lets through before the fit is redone.
  static bool OffByMoreThanTwo(double now, double then) { return now > 2 * then || then > 2 * now; }

  // The load's samples, weighed again at the noise level now, with what the filter had of the
  // bias at the last change of load (aged by its walk) and the broad prior: the least-squares
  // fit the filter would have reached had it known this noise level from the start (the walk
  // of the load's parameters within the load left out).
  void Refit(State& st, double now) const {
    const int p = model_.params;
    st.kept.Information(now, walk_var_.tail(p - model_.bias_at), p, &st.kept_info, &st.kept_rhs);
    st.load.Information(st.force_var, st.torque_var, st.kept_info, st.kept_rhs, &st.info, &st.rhs);
    st.info.diagonal().array() += model_.prior_std.head(p).cwiseAbs2().cwiseInverse().array();
    st.llt.compute(st.info);
    if (st.llt.info() != Eigen::Success) return;
    InverseFromCholesky(st.llt, &st.covariance, &st.kept_info);
    st.theta.noalias() = st.covariance.lazyProduct(st.rhs);
    st.built_force_var = st.force_var;
    st.built_torque_var = st.torque_var;
  }

  // A change of load: the least-squares fit of the samples since the change's onset (before this
  // one, which the update adds), with the bias as the filter had it just before that onset (aged
  // by its walk) and the broad prior: the joint posterior, load and bias correlated as the data
  // makes them. The bias at the onset, not now: the filter has since fitted the change's samples
  // with the old load, which bends the bias towards the change; and not fixed at its estimate,
  // which would leave its uncertainty out of the new load's covariance, so that the innovations
  // that follow come out too large and correlated, and the detector alarms again.
  void Restart(State& st, const Sums& since, const KeptBias& onset) const {
    ++st.restarts;
    if (onset.any) st.kept.Keep(onset.mean, onset.covariance, onset.t);
    st.load = since;
    Refit(st, st.last_t);
  }

  Config config_;
  VecP walk_var_;
};

COUNTERPOISE_REGISTER_ESTIMATOR(KalmanEstimator, "kalman",
                                "Kalman filter on the barycentric parameters (mass, first moment, optionally inertia "
                                "and sensor bias) under a small random walk, with the shared change detector");

}  // namespace
}  // namespace counterpoise
