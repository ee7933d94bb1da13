// The held object's wrench, linear in its barycentric parameters (Atkeson, An, Hollerbach 1986),
// shared by the linear estimators (`recursive_ls`, `kalman`): θ = (m, h = m·c, [I_o], [b₀], [b₁]),
//   f = m·(g − a) − ([α]× + [ω]×[ω]×)·h,   n = h×(g − a) − I_o·α − ω×(I_o·ω)   (+ b₀ + b₁·t),
// with I_o the inertia about the sensor origin and b₀ + b₁·t a sensor bias with an optional
// linear drift. Fixed-capacity storage: nothing here allocates.
#pragma once

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/framework/payload_estimator.h"
#include "core/framework/registry.h"
#include "core/framework/types.h"
#include "core/model/payload_math.h"
#include "core/model/spatial.h"

namespace counterpoise {

constexpr int kMaxBarycentricParams = 22;  // m, h (4) + I_o (6) + b₀ (6) + b₁ (6)
using MatP = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBarycentricParams, kMaxBarycentricParams>;
using VecP = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBarycentricParams, 1>;
using Regressor = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxBarycentricParams>;

/// The inverse of a symmetric positive definite matrix from its Cholesky factor (A = L·Lᵀ):
/// A⁻¹ = L⁻ᵀ·L⁻¹, by forward substitution column by column and dot products of columns. At these
/// sizes the blocked triangular solve's packing costs more than its arithmetic, and the
/// column-wise updates keep the arithmetic in contiguous, vectorisable runs. For the p × p
/// information and the 6 × 6 predictive covariance alike.
template <class Matrix>
inline void InverseFromCholesky(const Eigen::LLT<Matrix>& llt, Matrix* inverse, Matrix* scratch) {
  const Matrix& L = llt.matrixLLT();  // L in the lower triangle
  const Eigen::Index n = L.rows();
  Matrix& W = *scratch;  // L⁻¹, lower triangular
  W.setIdentity(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index k = j; k < n; ++k) {
      W(k, j) /= L(k, k);
      const Eigen::Index rest = n - k - 1;
      if (rest > 0) W.col(j).segment(k + 1, rest) -= W(k, j) * L.col(k).segment(k + 1, rest);
    }
  }
  inverse->resize(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) {
      (*inverse)(i, j) = (*inverse)(j, i) = W.col(i).tail(n - i).dot(W.col(j).tail(n - i));
    }
  }
}

/// L⁻¹·B in place for a lower-triangular 6 × 6 L (a Cholesky factor) and a 6 × n B, row by row:
/// a triangular solve with a matrix right-hand side takes Eigen's blocked path, whose packing
/// costs more than these 18·n multiplications.
inline void SolveLower6(const Eigen::Matrix<double, 6, 6>& L, Regressor* B) {
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < i; ++k) B->row(i) -= L(i, k) * B->row(k);
    B->row(i) /= L(i, i);
  }
}

/// Information sums of samples, the force rows and the torque rows apart (each group is weighted
/// by its own noise level).
struct Sums {
  MatP force_info, torque_info;  // Φᵀ_f Φ_f, Φᵀ_n Φ_n
  VecP force_rhs, torque_rhs;    // Φᵀ_f y_f, Φᵀ_n y_n
  double force_yy = 0.0, torque_yy = 0.0;
  double count = 0.0;  // samples (weighted, with forgetting)

  void Clear(int p) {
    if (count == 0.0 && force_info.rows() == p) return;  // already empty: count 0 only when zeroed
    force_info.setZero(p, p);
    torque_info.setZero(p, p);
    force_rhs.setZero(p);
    torque_rhs.setZero(p);
    force_yy = torque_yy = count = 0.0;
  }
  // The sums of one sample. Coefficient-wise products: at these sizes the blocked kernels'
  // packing costs more than the arithmetic.
  void Set(const Regressor& phi, const Eigen::Matrix<double, 6, 1>& y) {
    force_info.noalias() = phi.topRows<3>().transpose().lazyProduct(phi.topRows<3>());
    torque_info.noalias() = phi.bottomRows<3>().transpose().lazyProduct(phi.bottomRows<3>());
    force_rhs.noalias() = phi.topRows<3>().transpose().lazyProduct(y.head<3>());
    torque_rhs.noalias() = phi.bottomRows<3>().transpose().lazyProduct(y.tail<3>());
    force_yy = y.head<3>().squaredNorm();
    torque_yy = y.tail<3>().squaredNorm();
    count = 1.0;
  }
  void Add(const Sums& o) {
    force_info += o.force_info;
    torque_info += o.torque_info;
    force_rhs += o.force_rhs;
    torque_rhs += o.torque_rhs;
    force_yy += o.force_yy;
    torque_yy += o.torque_yy;
    count += o.count;
  }
  void Scale(double s) {
    force_info *= s;
    torque_info *= s;
    force_rhs *= s;
    torque_rhs *= s;
    force_yy *= s;
    torque_yy *= s;
    count *= s;
  }
  void Subtract(const Sums& o) {
    force_info -= o.force_info;
    torque_info -= o.torque_info;
    force_rhs -= o.force_rhs;
    torque_rhs -= o.torque_rhs;
    force_yy -= o.force_yy;
    torque_yy -= o.torque_yy;
    count -= o.count;
  }
  /// The information of the samples at the noise variances of each group, plus `carried` (what
  /// earlier loads said of the bias).
  void Information(double force_var, double torque_var, const MatP& carried_info, const VecP& carried_rhs, MatP* info,
                   VecP* rhs) const {
    info->noalias() = force_info / force_var + torque_info / torque_var + carried_info;
    rhs->noalias() = force_rhs / force_var + torque_rhs / torque_var + carried_rhs;
  }
  // Residual sums of squares of each group at θ.
  double ForceRss(const VecP& th) const {
    return std::max(0.0, force_yy - 2 * th.dot(force_rhs) + th.dot(force_info.lazyProduct(th)));
  }
  double TorqueRss(const VecP& th) const {
    return std::max(0.0, torque_yy - 2 * th.dot(torque_rhs) + th.dot(torque_info.lazyProduct(th)));
  }
};

/// Which parameters are fitted, where they sit in θ, and the broad prior that acts only where the
/// data is blind: wider than any load a hand holds, than any bias a sensor carries, than any drift
/// over an hour.
struct BarycentricModel {
  bool inertia = false, bias = false, drift = false;
  int inertia_at = 4, bias_at = 4, drift_at = 4, params = 4;
  int load_params = 4;  // m, h and I_o: what a change of load replaces
  VecP prior_std;

  BarycentricModel(bool estimate_inertia, bool estimate_bias, bool linear_drift)
      : inertia(estimate_inertia), bias(estimate_bias), drift(estimate_bias && linear_drift) {
    bias_at = inertia_at + (inertia ? 6 : 0);
    drift_at = bias_at + (bias ? 6 : 0);
    params = drift_at + (drift ? 6 : 0);
    load_params = bias_at;
    prior_std.setZero(params);
    prior_std[0] = 100.0;                                                // m [kg]
    prior_std.segment<3>(1).setConstant(10.0);                          // h [kg·m]
    if (inertia) prior_std.segment<6>(inertia_at).setConstant(1.0);    // I_o [kg·m²]
    if (bias) {
      prior_std.segment<3>(bias_at).setConstant(50.0);                  // [N]
      prior_std.segment<3>(bias_at + 3).setConstant(5.0);               // [N·m]
    }
    if (drift) {
      prior_std.segment<3>(drift_at).setConstant(0.1);                  // [N/s]
      prior_std.segment<3>(drift_at + 3).setConstant(0.01);             // [N·m/s]
    }
  }

  /// The 6 × params regressor of one sample, `tau` seconds after the drift's reference time.
  void Fill(const WristSample& s, double tau, Regressor* phi_out) const {
    Regressor& phi = *phi_out;
    phi.setZero(6, params);
    const Eigen::Vector3d u = s.gravity - (s.has_motion ? s.accel : Eigen::Vector3d::Zero());
    phi.block<3, 1>(0, 0) = u;
    phi.block<3, 3>(3, 1) = -Skew(u);
    if (s.has_motion) {
      const Eigen::Matrix3d W = Skew(s.omega);
      phi.block<3, 3>(0, 1) = -(Skew(s.alpha) + W * W);
      if (inertia) {
        Eigen::Matrix<double, 6, 6> d_inertia;
        CalcNewtonEulerWrench(NewtonEulerParameters{}, s, nullptr, &d_inertia);
        phi.block<3, 6>(3, inertia_at) = d_inertia.bottomRows<3>();
      }
    }
    if (bias) phi.block<6, 6>(0, bias_at).setIdentity();
    if (drift) phi.block<6, 6>(0, drift_at) = tau * Eigen::Matrix<double, 6, 6>::Identity();
  }

  /// A sample's prediction from θ and its covariance P: the innovation e = y − Φθ, Φ·P, and the
  /// predictive covariance S = Φ·P·Φᵀ + noise with its factor. A filter's update reuses it.
  struct Prediction {
    Eigen::Matrix<double, 6, 1> e;
    Regressor phi_p;
    Eigen::Matrix<double, 6, 6> S;
    Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt;
  };
  void Predict(const Regressor& phi, const Eigen::Matrix<double, 6, 1>& y, const VecP& theta, const MatP& covariance,
               double force_var, double torque_var, Prediction* out) const {
    out->e = y - phi.lazyProduct(theta);
    out->phi_p = phi.lazyProduct(covariance);
    out->S = out->phi_p.lazyProduct(phi.transpose());
    out->S.diagonal().head<3>().array() += force_var;
    out->S.diagonal().tail<3>().array() += torque_var;
    out->llt.compute(out->S);
  }

  /// A Kalman filter's update of θ and its covariance P by the sample of `pred` (noise variances
  /// r on its rows), in Joseph form: the prior is broad (100 kg) and the data tells the mass to
  /// grams, a range of variances over which the shorter P − (Φ·P)ᵀ·Kᵀ, equal in exact arithmetic,
  /// loses accuracy to cancellation. Leaves S⁻¹ in `s_inverse`. Coefficient-wise products
  /// throughout: at these sizes the blocked kernels' packing costs more than the arithmetic.
  static void JosephUpdate(const Regressor& phi, const Prediction& pred, const Eigen::Matrix<double, 6, 1>& r,
                           VecP* theta, MatP* covariance, Eigen::Matrix<double, 6, 6>* s_inverse) {
    const Regressor& PhiP = pred.phi_p;  // 6 × p
    // S⁻¹ from its factor, then a product: a triangular solve with a matrix right-hand side takes
    // Eigen's blocked path even at 6 × 6, whose packing costs more than this arithmetic.
    Eigen::Matrix<double, 6, 6> scratch;
    InverseFromCholesky(pred.llt, s_inverse, &scratch);
    const Regressor gain_t = s_inverse->lazyProduct(PhiP);  // Kᵀ = S⁻¹ Φ P
    theta->noalias() += gain_t.transpose().lazyProduct(pred.e);
    // (I − KΦ)·P·(I − KΦ)ᵀ + K·R·Kᵀ as X = P − K·(Φ·P), then X − (X·Φᵀ − K·R)·Kᵀ: the Joseph
    // form's products in its order, the last two sharing their factor Kᵀ, at 12·p²
    // multiplications where forming I − KΦ first costs 2·p³. X·Φᵀ − K·R, zero in exact
    // arithmetic, is formed from the X actually computed, so that it corrects that X's rounding
    // (docs/estimators.md); the equal (Φ·P)ᵀ − K·S would not.
    MatP next = *covariance;
    next.noalias() -= gain_t.transpose().lazyProduct(PhiP);
    Regressor d_t = phi.lazyProduct(next.transpose());  // (X·Φᵀ)ᵀ = Φ·Xᵀ, 6 × p
    d_t -= r.asDiagonal() * gain_t;                     // (X·Φᵀ − K·R)ᵀ
    next.noalias() -= d_t.transpose().lazyProduct(gain_t);
    // The mean of both triangles, not a copy of one: what makes them differ is rounding, which
    // the mean's symmetric part leaves out and a copy keeps (a copy of the lower one loses two to
    // three orders of magnitude: BarycentricModel.JosephUpdateKeepsLongDoubleAccuracy).
    *covariance = 0.5 * (next + next.transpose());
  }

  /// The innovation along the direction a change of mass (the CoM kept) moves the wrench,
  /// standardised by its predictive covariance: N(0, 1) while the load is the fit's.
  double StandardisedInnovation(const Prediction& p, const Regressor& phi, const Eigen::Vector3d& com) const {
    const Eigen::Matrix<double, 6, 1> d = phi.col(0) + phi.middleCols<3>(1) * com;
    const Eigen::Matrix<double, 6, 1> Sd = p.llt.solve(d);
    const double dSd = d.dot(Sd);
    return dSd > 0 ? Sd.dot(p.e) / std::sqrt(dSd) : 0.0;
  }

  /// The estimate from θ and its covariance: the mass (valid once its std is under
  /// `valid_mass_std`), c = h/m with its first-order covariance (an axis is observed when its std
  /// is under `observable_std`), and the inertia about the CoM, I_c = I_o + m·[c]×[c]×.
  void FillEstimate(const VecP& theta, const MatP& covariance, double observable_std, double valid_mass_std,
                    PayloadEstimate* out) const {
    PayloadEstimate& e = *out;
    const double m = theta[0];
    const Eigen::Vector3d h = theta.segment<3>(1);
    const double mass_std = std::sqrt(std::max(0.0, covariance(0, 0)));
    e.mass = std::max(0.0, m);
    e.valid = mass_std < valid_mass_std;
    if (m > 0 && m > 3 * mass_std) {
      e.com = h / m;
      Eigen::Matrix<double, 3, 4> J;
      J << -h / (m * m), Eigen::Matrix3d::Identity() / m;
      const Eigen::Matrix3d cov = J * covariance.topLeftCorner<4, 4>() * J.transpose();
      for (int i = 0; i < 3; ++i) e.com_observed[i] = std::sqrt(std::max(0.0, cov(i, i))) < observable_std;
    } else {
      e.com.setZero();
      e.com_observed.setZero();
    }
    e.has_inertia = inertia;
    if (inertia) {
      const Eigen::Matrix3d C = Skew(e.com);
      e.inertia = InertiaFromVector(theta.segment<6>(inertia_at)) + e.mass * C * C;
    }
  }
};

/// The CoM is reported as the fit has it in the directions the data has observed (posterior std
/// under observable_std). In the others (gravity, in a pose the wrist holds) the fit of a few
/// samples, after a change of load, pretends to see it through the wrist's small accelerations,
/// and the controller would feel every such jump: there the value reported before stands, unless
/// the fit now knows that direction better than it was known then.
struct HeldCom {
  bool any = false;                                  // a CoM has been reported
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // how well it was known

  /// `estimate` was just filled from θ and its covariance; `reported` is the CoM reported before.
  void Hold(const VecP& theta, const MatP& theta_covariance, double observable_std, const Eigen::Vector3d& reported,
            PayloadEstimate* estimate) {
    const double m = theta[0];
    const double mass_std = std::sqrt(std::max(0.0, theta_covariance(0, 0)));
    if (!(m > 0 && m > 3 * mass_std)) return;  // no CoM reported at all
    const Eigen::Vector3d h = theta.segment<3>(1);
    Eigen::Matrix<double, 3, 4> J;
    J << -h / (m * m), Eigen::Matrix3d::Identity() / m;
    const Eigen::Matrix3d cov = J * theta_covariance.topLeftCorner<4, 4>() * J.transpose();
    const Eigen::Matrix3d held = covariance;
    covariance = cov;
    if (!any) {
      any = true;
      return;
    }
    // Every direction observed (each eigenvalue is at most the trace): nothing to hold.
    if (cov.trace() < observable_std * observable_std) return;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(cov);
    for (int i = 0; i < 3; ++i) {
      const double now = std::max(0.0, eigen.eigenvalues()[i]);
      const Eigen::Vector3d v = eigen.eigenvectors().col(i);
      const double then = v.dot(held * v);
      if (std::sqrt(now) < observable_std || now <= then) continue;
      estimate->com += v * v.dot(reported - estimate->com);
      covariance += (then - now) * v * v.transpose();
    }
  }
};

/// The keys of the bias's random walk, the same in every estimator that fits a bias.
struct BiasWalkKeys {
  double force = 0.02;    // 1.2 N in an hour (docs/estimators.md: the walk's sensitivity)
  double torque = 0.001;  // 0.06 N·m in an hour

  template <class A>
  void Visit(A& a, const char* force_doc) {
    a("bias_force_walk", force, Doc(force_doc).Min(0));
    a("bias_torque_walk", torque, Doc("random walk of the torque bias, likewise [N·m/√s]").Min(0));
  }
  /// Its variance a second on each entry of the model's bias block: the constant part b₀ walks,
  /// a drift rate b₁ does not.
  VecP Variance(const BarycentricModel& model) const {
    VecP v = VecP::Zero(model.params - model.bias_at);
    if (model.bias) {
      v.head<3>().setConstant(force * force);
      v.segment<3>(3).setConstant(torque * torque);
    }
    return v;
  }
};

/// What earlier loads said about the sensor bias, carried across a change of load: the bias is
/// the sensor's, not the load's. Within one load the fit takes the bias as constant (the detector
/// sees when it is not); across loads it random-walks, so what was known of it at time t is known
/// less well later: its covariance grows by the walk's variance times the time since. Without
/// that, a bias learnt while it drifted would be held to forever after, and every new pose would
/// disagree with it. Fixed-capacity storage: nothing here allocates.
struct KeptBias {
  bool any = false;
  double t = 0.0;   // the time the estimate stands for
  VecP mean;        // of the bias block of θ
  MatP covariance;  // of it, at t
  MatP aged, inverse, scratch;  // scratch
  Eigen::LLT<MatP> llt;

  /// The time a constant-bias fit over a load held from `since` to `until` stands for: the fit
  /// is the walk's mean over the load, which differs from the walk at `until` by a variance of
  /// q·L/3 (L = until − since), the walk's own over L/3.
  static double StandsFor(double since, double until) { return until - (until - since) / 3.0; }

  void Keep(const VecP& bias_mean, const MatP& bias_covariance, double at) {
    mean = bias_mean;
    covariance = bias_covariance;
    t = at;
    any = true;
  }
  /// Its information and right-hand side at time `now`, in the bias block (the last rows) of the
  /// p-sized `info` and `rhs`; zero elsewhere.
  void Information(double now, const VecP& walk_variance, int params, MatP* info, VecP* rhs) {
    info->setZero(params, params);
    rhs->setZero(params);
    if (!any) return;
    const int b = static_cast<int>(mean.size());
    aged = covariance;
    aged.diagonal() += walk_variance * std::max(0.0, now - t);
    llt.compute(aged);
    if (llt.info() != Eigen::Success) return;
    InverseFromCholesky(llt, &inverse, &scratch);
    info->bottomRightCorner(b, b) = inverse;
    rhs->tail(b).noalias() = inverse.lazyProduct(mean);
  }
};

/// The keys both linear estimators have. Each config derives from it and lists its own keys
/// between VisitModel and VisitEstimate, so that every key keeps its place.
struct LinearEstimatorKeys {
  bool estimate_inertia = false;
  bool estimate_bias = false;
  double force_sigma = 0.1;
  double torque_sigma = 0.005;
  double observable_std = 0.001;
  double valid_mass_std = 0.01;
  BiasWalkKeys bias_walk;
  ChangeDetectorConfig change;
  ToolConfig tool;

  template <class A>
  void VisitModel(A& a) {
    a("estimate_inertia", estimate_inertia, Doc("also estimate the inertia (seen only while the wrist turns)"));
    a("estimate_bias", estimate_bias,
      Doc("also estimate a 6-axis sensor bias (told from the mass only by several poses; kept across changes "
          "of load)"));
  }
  template <class A>
  void VisitNoise(A& a) {
    a("force_sigma", force_sigma,
      Doc("force noise the estimate starts from; the noise level is then estimated from the residuals [N]")
          .Greater(0));
    a("torque_sigma", torque_sigma, Doc("torque noise, likewise [N·m]").Greater(0));
  }
  template <class A>
  void VisitEstimate(A& a) {
    a("observable_std", observable_std,
      Doc("a CoM axis counts as observed when its posterior std is below this [m]").Greater(0));
    a("valid_mass_std", valid_mass_std,
      Doc("the estimate is valid once the mass's posterior std is below this [kg]").Greater(0));
    a("change", change, Doc("the shared load-change detector"));
    a("tool", tool, Doc("the known hand and basket beyond the sensor"));
  }
};

/// What both linear estimators share: the keys above, the tool of each wrist, the model, the state
/// every sample goes through (tare, tool taken out, regressor, detector) and the trace columns.
class LinearEstimatorBase : public PayloadEstimator {
 public:
  struct StateBase : ComponentState {
    double force_var = 0.0, torque_var = 0.0;  // estimated noise variances
    double z = 0.0;                            // the last standardised innovation
    long restarts = 0;
    ChangeDetector detector;
    RigidBodyInertia tool;
    TareState tare;
    PayloadEstimate estimate;
    HeldCom held_com;  // the CoM reported, held where the fit does not observe it
  };

  std::vector<std::string> TraceColumns() const override {
    return {"restarts", "innovation_z", "noise_force", "noise_torque"};
  }
  void AppendTrace(const ComponentState& base, std::vector<double>* row) const override {
    const StateBase& st = base.As<StateBase>();
    row->push_back(static_cast<double>(st.restarts));
    row->push_back(st.z);
    row->push_back(std::sqrt(st.force_var));
    row->push_back(std::sqrt(st.torque_var));
  }

 protected:
  LinearEstimatorBase(const LinearEstimatorKeys& keys, const BuildContext& context, bool linear_drift)
      : keys_(keys), tools_(ResolveTools(keys.tool, context.plant)),
        model_(keys.estimate_inertia, keys.estimate_bias, linear_drift) {}

  /// The state's part both share, at the configured noise.
  void InitState(const RunContext& run, StateBase* st) const {
    st->tool = tools_.at(static_cast<std::size_t>(run.wrist));
    st->force_var = keys_.force_sigma * keys_.force_sigma;
    st->torque_var = keys_.torque_sigma * keys_.torque_sigma;
  }

  /// The held object's wrench y of a sample, the tool (and a tare's bias) taken out; false while a
  /// tare is under way (the sample is not for estimation).
  bool Compensate(const WristSample& s, StateBase& st, Eigen::Matrix<double, 6, 1>* y) const {
    if (st.tare.Feed(s.t, CompensateTool(s, st.tool, Wrench{}), keys_.tool.tare_duration)) return false;
    *y = ToVector(CompensateTool(s, st.tool, st.tare.bias));
    return true;
  }

  /// The CoM the detector's direction keeps: the estimate's, once there is a load.
  static Eigen::Vector3d DetectorCom(const StateBase& st) {
    return st.estimate.mass > 0 ? st.estimate.com : Eigen::Vector3d::Zero();
  }

  void FillEstimate(const VecP& theta, const MatP& covariance, StateBase& st) const {
    const Eigen::Vector3d reported = st.estimate.com;
    model_.FillEstimate(theta, covariance, keys_.observable_std, keys_.valid_mass_std, &st.estimate);
    st.held_com.Hold(theta, covariance, keys_.observable_std, reported, &st.estimate);
  }

  LinearEstimatorKeys keys_;
  std::vector<RigidBodyInertia> tools_;
  BarycentricModel model_;
};

}  // namespace counterpoise
