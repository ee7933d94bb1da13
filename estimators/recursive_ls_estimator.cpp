// `recursive_ls`: exact least squares of the held object's wrench, linear in its barycentric
// parameters (Atkeson, An, Hollerbach 1986): mass m, first moment h = m·c and optionally the
// inertia I_o about the sensor origin, plus optionally a 6-axis sensor bias b₀ (+ b₁·t, a drift):
//   f = m·(g − a) − ([α]× + [ω]×[ω]×)·h,   n = h×(g − a) − I_o·α − ω×(I_o·ω)   (+ b₀ + b₁·t).
// Derivation and study: docs/estimators.md.
//
// - Information form. The sums Φᵀ_fΦ_f, Φᵀ_fy_f, y_fᵀy_f (and the same for the torque rows) over
//   every sample since the last change of load are updated in O(1) a sample, in fixed-size storage:
//   nothing is allocated in the tick. Force and torque rows are kept apart so that each is weighted
//   by its own noise level, estimated from its own residuals (below).
// - The noise level. The residual sum of squares follows exactly from the sums; pooled over every
//   load seen so far it gives the noise variance of each group (a prior of one sample at the
//   configured sigma), so a sensor noisier than its config, or quantised, weighs and tests its
//   samples at its real noise.
// - A prior only where the data is blind. In coordinates whitened by a broad prior (wider than any
//   load the hand can hold), each eigen-direction of the data's information gets prior information
//   only for what the data lacks of the prior's (max(0, 1 − λ)): where the data knows more than the
//   prior, the prior does not touch the solution. The posterior covariance comes from the same
//   decomposition; the CoM axes whose std is under observable_std are the observed ones.
// - Changes of load: the shared detector (core/model/payload_math.h, ChangeDetector) on each
//   sample's innovation along the direction a change of mass moves it, standardised by its
//   predictive covariance (the noise level plus what the fit has not yet separated). Two candidate
//   sums, started where each side of the CUSUM last left zero, become the new load's sums on an
//   alarm: the samples since the change's onset are not lost. The bias is a property of the sensor,
//   not of the load: its information is carried over (the old load's parameters marginalised out).
// - Optionally, forgetting with a time constant in seconds (memory), never a count of samples.
// - Between full solves, one sample's step. Once every direction is seen (the prior out of the
//   solution), a sample adds Φᵀ·R⁻¹·Φ to the information, so the covariance and θ follow from the
//   sample's rank-6 update (Woodbury: an information filter's step on Φ·P, S and its factor, which
//   the detector has already formed): exact for the weights of the last full solve. The full solve
//   is done again when those weights are off from today's by more than a factor kWeightRatio
//   (Step, docs/estimators.md: what that costs), and on a change of load, with forgetting, and
//   while some direction is still under the prior; always where θ has no more than 6 entries
//   (mass and first moment), since the step then costs as much as the solve.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "core/framework/registry.h"
#include "core/model/payload_math.h"
#include "estimators/barycentric_model.h"

namespace counterpoise {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// The most the weights of a sample's step may be off from a full solve's, as a ratio: the
// weighted fit's variance is then at most (1 + r)²/4r of the rightly weighted one's (the
// Kantorovich bound, docs/estimators.md), 0.23 % at r = 1.1, and its covariance within r of it.
constexpr double kWeightRatio = 1.1;

struct RecursiveLsConfig : LinearEstimatorKeys {
  std::string bias_drift = "none";
  double memory = 0.0;

  template <class A>
  void Visit(A& a) {
    VisitModel(a);
    a("bias_drift", bias_drift,
      Doc("with estimate_bias: none (a constant bias) or linear (constant plus a rate, b₀ + b₁·t)")
          .OneOf({"none", "linear"}));
    bias_walk.Visit(a,
                    "random walk of the force bias, std after one second: within one load the bias is "
                    "taken as constant, and what earlier loads said of it ages by this [N/√s]");
    VisitNoise(a);
    a("memory", memory,
      Doc("time constant of an exponential forgetting of old samples; 0: every sample since the last "
          "detected change of load [s]")
          .Min(0));
    VisitEstimate(a);
  }
};

class RecursiveLsEstimator final : public LinearEstimatorBase {
 public:
  using Config = RecursiveLsConfig;

  RecursiveLsEstimator(const Config& config, const BuildContext& context)
      : LinearEstimatorBase(config, context, config.bias_drift == "linear"),
        config_(config),
        params_(model_.params),
        load_params_(model_.load_params),
        prior_std_(model_.prior_std),
        walk_var_(config.bias_walk.Variance(model_)) {}

  struct State : StateBase {
    Sums load, up, down;  // since the change; since each CUSUM side left zero
    Sums sample;          // scratch: the last sample's
    KeptBias kept;        // what earlier loads said of the bias
    MatP kept_info;       // its information now
    VecP kept_rhs;
    VecP theta;
    MatP covariance;
    MatP system, shifted, scratch;  // scratch: the whitened information, and its inverse
    Eigen::LLT<MatP> llt;
    Eigen::SelfAdjointEigenSolver<MatP> eigen;
    double pooled_force_rss = 0.0, pooled_torque_rss = 0.0;  // of earlier loads
    double pooled_force_dof = 0.0, pooled_torque_dof = 0.0;
    double seen = 0.0;  // directions the data determines
    double t0 = NAN, last_t = NAN;
    double load_since = NAN;  // when the current load began
    BarycentricModel::Prediction prediction;  // scratch: the sample's
    // The last full solve: whether a sample's step may follow it (every direction seen, no
    // forgetting), the noise variances it weighed the samples at, and the kept bias's age then.
    bool steppable = false;
    double solved_force_var = 0.0, solved_torque_var = 0.0, solved_kept_age = 0.0;
  };

  std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const override {
    auto st = std::make_unique<State>();
    InitState(run, st.get());
    st->load.Clear(params_);
    st->up.Clear(params_);
    st->down.Clear(params_);
    st->kept_info.setZero(params_, params_);
    st->kept_rhs.setZero(params_);
    st->theta.setZero(params_);
    st->covariance = prior_std_.cwiseAbs2().asDiagonal();
    st->system.setZero(params_, params_);
    st->shifted.setZero(params_, params_);
    st->eigen = Eigen::SelfAdjointEigenSolver<MatP>(params_);
    return st;
  }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState& base) const override {
    State& st = base.As<State>();
    const WristSample& s = input.sample;
    Vector6 y;
    if (!Compensate(s, st, &y)) return st.estimate;
    if (std::isnan(st.t0)) st.t0 = st.load_since = s.t;
    Regressor phi;
    model_.Fill(s, s.t - st.t0, &phi);

    if (config_.memory > 0 && !std::isnan(st.last_t)) {
      const double keep = std::exp(-(s.t - st.last_t) / config_.memory);
      st.load.Scale(keep);
      st.up.Scale(keep);
      st.down.Scale(keep);
    }
    st.last_t = s.t;

    BarycentricModel::Prediction& pred = st.prediction;
    model_.Predict(phi, y, st.theta, st.covariance, st.force_var, st.torque_var, &pred);
    st.z = model_.StandardisedInnovation(pred, phi, DetectorCom(st));

    // Each side's sums hold the samples since it last left zero: this one too while the side is
    // above zero or alarms, and none once it is back at zero.
    const bool alarm = st.detector.Feed(s.t, st.z, config_.change.false_alarms_per_hour);
    const bool up_on = alarm ? st.detector.alarm_side > 0 : st.detector.up > 0;
    const bool down_on = alarm ? st.detector.alarm_side < 0 : st.detector.down > 0;
    st.sample.Set(phi, y);
    st.load.Add(st.sample);
    if (up_on) st.up.Add(st.sample);
    if (down_on) st.down.Add(st.sample);
    if (alarm) Restart(st, st.detector.alarm_side > 0 ? st.up : st.down, st.detector.onset);
    if (st.detector.up <= 0) st.up.Clear(params_);
    if (st.detector.down <= 0) st.down.Clear(params_);

    if (alarm || config_.memory > 0 || !Step(st, s.t)) Solve(st, s.t);
    UpdateNoise(st);
    FillEstimate(st.theta, st.covariance, st);
    return st.estimate;
  }

 private:
  // θ and its covariance, with the broad prior (centred at 0) only on the directions where the
  // data's whitened information is below the prior's.
  void Solve(State& st, double now) const {
    st.kept.Information(now, walk_var_, params_, &st.kept_info, &st.kept_rhs);
    st.solved_force_var = st.force_var;
    st.solved_torque_var = st.torque_var;
    st.solved_kept_age = now - st.kept.t;
    st.steppable = false;
    VecP rhs(params_);
    st.load.Information(st.force_var, st.torque_var, st.kept_info, st.kept_rhs, &st.system, &rhs);
    st.system = prior_std_.asDiagonal() * st.system * prior_std_.asDiagonal();
    // Where the data knows more than the prior in every direction (every eigenvalue above 1, so
    // the system less the identity is positive definite), the prior drops out and the covariance
    // is the inverse of the information: two Cholesky factorisations instead of the eigensystem.
    // Whitened, every eigenvalue above 1 is every eigenvalue of the inverse below 1: the inverse's
    // trace below 1 shows it at once (its largest eigenvalue is at most its trace); otherwise the
    // system less the identity has a Cholesky factor exactly when it holds.
    st.llt.compute(st.system);
    if (st.llt.info() == Eigen::Success) {
      InverseFromCholesky(st.llt, &st.shifted, &st.scratch);
      bool all_seen = st.shifted.trace() < 1.0;
      if (!all_seen) {
        st.covariance = st.system;
        st.covariance.diagonal().array() -= 1.0;
        all_seen = Eigen::LLT<MatP>(st.covariance).info() == Eigen::Success;
      }
      if (all_seen) {
        st.seen = params_;
        st.covariance = prior_std_.asDiagonal() * st.shifted * prior_std_.asDiagonal();
        st.theta.noalias() = st.covariance.lazyProduct(rhs);
        // A step factors the 6 × 6 S where a solve factors the p × p information: worth it only
        // where p exceeds the sample's 6 rows.
        st.steppable = config_.memory == 0 && params_ > 6;
        return;
      }
    }
    st.eigen.compute(st.system);
    const auto& lambda = st.eigen.eigenvalues();
    const auto& V = st.eigen.eigenvectors();
    VecP inv(params_);
    st.seen = 0;
    for (int i = 0; i < params_; ++i) {
      inv[i] = 1.0 / std::max(lambda[i], 1.0);
      if (lambda[i] > 1.0) st.seen += 1;
    }
    // P = D V diag(inv) Vᵀ D, θ = P·rhs.
    st.covariance.noalias() = V * inv.asDiagonal() * V.transpose();
    st.covariance = prior_std_.asDiagonal() * st.covariance * prior_std_.asDiagonal();
    st.theta.noalias() = st.covariance * rhs;
  }

  // One sample's step after a full solve where every direction was seen: the information grows by
  // Φᵀ·R⁻¹·Φ at the solve's noise variances R, and with it the prior stays out, so
  //   P⁺ = P − P·Φᵀ·S⁻¹·Φ·P = P − Wᵀ·W,   θ⁺ = θ + Wᵀ·L⁻¹·e,   W = L⁻¹·Φ·P,   S = Φ·P·Φᵀ + R = L·Lᵀ,
  // the full solve's result at those weights (Woodbury), from the prediction's Φ·P and Φ·P·Φᵀ.
  // The full solve weighs every sample at today's noise variances and the kept bias at its age
  // today (its covariance grows by the walk); the step keeps the weights of its last solve. Each
  // weight's ratio to today's: ρ_f, ρ_n for the force and torque rows, and between 1 and ρ_b for
  // the kept bias, where ρ_b = age now / age then bounds its covariance's growth (the walk adds
  // q·Δt, at most Δt / age then of the aged covariance, which holds q·age then). While all of them,
  // and 1, lie within a factor kWeightRatio, the step stands; otherwise (false) a full solve.
  bool Step(State& st, double now) const {
    if (!st.steppable) return false;
    const double rho_f = st.force_var / st.solved_force_var, rho_n = st.torque_var / st.solved_torque_var;
    double rho_b = 1.0;
    if (st.kept.any) {
      const double age = now - st.kept.t;
      if (age > st.solved_kept_age) rho_b = st.solved_kept_age > 0 ? age / st.solved_kept_age : INFINITY;
    }
    const double lo = std::min({1.0, rho_f, rho_n}), hi = std::max({1.0, rho_f, rho_n, rho_b});
    if (!(hi <= kWeightRatio * lo)) return false;
    const BarycentricModel::Prediction& pred = st.prediction;
    Matrix6 S = pred.S;
    S.diagonal().head<3>().array() += st.solved_force_var - st.force_var;
    S.diagonal().tail<3>().array() += st.solved_torque_var - st.torque_var;
    const Eigen::LLT<Matrix6> llt(S);
    if (llt.info() != Eigen::Success) return false;
    const Matrix6& L = llt.matrixLLT();
    Regressor W = pred.phi_p;
    SolveLower6(L, &W);
    Vector6 v = pred.e;
    llt.matrixL().solveInPlace(v);
    st.theta.noalias() += W.transpose().lazyProduct(v);
    st.covariance.noalias() -= W.transpose().lazyProduct(W);
    return true;
  }

  // The noise variance of each group: residuals of this load and of earlier ones, plus one
  // sample's worth at the configured sigma; each group's share of the fitted directions.
  void UpdateNoise(State& st) const {
    const double share = 0.5 * st.seen;
    const double f_dof = std::max(0.0, 3 * st.load.count - share), n_dof = std::max(0.0, 3 * st.load.count - share);
    const double sf2 = config_.force_sigma * config_.force_sigma, sn2 = config_.torque_sigma * config_.torque_sigma;
    st.force_var = (3 * sf2 + st.pooled_force_rss + (f_dof > 0 ? st.load.ForceRss(st.theta) : 0.0)) /
                   (3 + st.pooled_force_dof + f_dof);
    st.torque_var = (3 * sn2 + st.pooled_torque_rss + (n_dof > 0 ? st.load.TorqueRss(st.theta) : 0.0)) /
                    (3 + st.pooled_torque_dof + n_dof);
  }

  // A change of load: the new load's sums are the candidate's; the old load's samples (the sums
  // minus the candidate's) leave their residuals to the noise estimate and, with the old load's
  // parameters marginalised out, their information about the bias.
  void Restart(State& st, const Sums& candidate, double onset) const {
    ++st.restarts;
    st.kept.Information(st.last_t, walk_var_, params_, &st.kept_info, &st.kept_rhs);
    st.load.Subtract(candidate);
    MatP info;
    VecP rhs;
    st.load.Information(st.force_var, st.torque_var, st.kept_info, st.kept_rhs, &info, &rhs);
    const VecP old_theta = SolveRegularised(info, rhs);
    const double share = 0.5 * std::min<double>(params_, 6 * st.load.count);
    const double force_rss = st.load.ForceRss(old_theta), torque_rss = st.load.TorqueRss(old_theta);
    const double dof = std::max(0.0, 3 * st.load.count - share);
    st.pooled_force_rss += force_rss;
    st.pooled_torque_rss += torque_rss;
    st.pooled_force_dof += dof;
    st.pooled_torque_dof += dof;
    const int l = load_params_, b = params_ - load_params_;
    if (b > 0) {
      // The bias's marginal information (the old load's parameters integrated out), with the
      // broad prior, as an estimate and a covariance.
      MatP ll = info.topLeftCorner(l, l);
      for (int i = 0; i < l; ++i) ll(i, i) += 1.0 / (prior_std_[i] * prior_std_[i]);
      const Eigen::LDLT<MatP> ldlt(ll);
      const MatP lb = info.topRightCorner(l, b);
      MatP bb = info.bottomRightCorner(b, b) - lb.transpose() * ldlt.solve(lb);
      const VecP rb = rhs.tail(b) - lb.transpose() * ldlt.solve(VecP(rhs.head(l)));
      for (int i = 0; i < b; ++i) bb(i, i) += 1.0 / (prior_std_[l + i] * prior_std_[l + i]);
      const Eigen::LLT<MatP> llt(bb);
      MatP covariance = MatP::Identity(b, b);
      llt.solveInPlace(covariance);
      st.kept.Keep(covariance * rb, covariance, KeptBias::StandsFor(st.load_since, onset));
      st.kept.Information(st.last_t, walk_var_, params_, &st.kept_info, &st.kept_rhs);
    }
    st.load_since = onset;
    st.load = candidate;
  }

  VecP SolveRegularised(MatP info, const VecP& rhs) const {
    for (int i = 0; i < params_; ++i) info(i, i) += 1.0 / (prior_std_[i] * prior_std_[i]);
    return info.ldlt().solve(rhs);
  }

  Config config_;
  int params_, load_params_;
  VecP prior_std_;
  VecP walk_var_;  // of the bias block, a second
};

COUNTERPOISE_REGISTER_ESTIMATOR(RecursiveLsEstimator, "recursive_ls",
                                "exact least squares in the barycentric parameters (mass, first moment, optionally "
                                "inertia and a drifting sensor bias), O(1) a sample, with the shared change detector");

}  // namespace
}  // namespace counterpoise
