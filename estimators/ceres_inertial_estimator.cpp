// `ceres_inertial`: the physically consistent fit. The held object's wrench is linear in its
// barycentric parameters π = (m, h = m·c, I_o) (estimators/barycentric_model.h), but not every π is
// a rigid body: a short or poorly exciting window gives a least-squares π with a negative mass, or
// an inertia that breaks the triangle inequalities. Here π is a function of parameters for which
// every value is a body that exists (the log-Cholesky factor of the pseudo-inertia, Rucker and
// Wensing, RA-L 2022):
//
//   J = [Σ_o  h; hᵀ  m] = U·Uᵀ,   U = e^α·[S  c; 0  1],   S upper triangular, diagonal e^{d₁..₃},
//
// so m = e^{2α}, c is the CoM, and Σ_c = m·S·Sᵀ is the second moment about it: J ≻ 0 for every
// (α, c, d, s₁₂, s₁₃, s₂₃), and J ≻ 0 is exactly what a density can produce. The inertia about the
// CoM is I_c = tr(Σ_c)·1 − Σ_c, about the sensor I_o = I_c + m·(|c|²·1 − c·cᵀ). Without
// estimate_inertia, S = 0: a point mass at c (the boundary J ⪰ 0, still a body). An optional
// 6-axis bias b₀ (+ b₁·t) enters linearly, as in recursive_ls.
//
// The data enters only through its information sums (Φᵀ_fΦ_f, Φᵀ_fy_f, ... since the last change
// of load, optionally forgotten with a time constant in seconds): the window's cost is the
// quadratic form ½·xᵀAx − xᵀr of x = (π, b), which is one residual block Lᵀx − L⁻¹r with A = L·Lᵀ,
// however many samples the window holds. Ceres minimises it over the log-Cholesky parameters,
// warm-started from the last solution, with a weak prior around that solution on all but the mass
// (it holds only what the data does not see: the CoM along gravity in one pose, the inertia while
// the wrist does not turn). The covariance of x is the linear problem's in the directions the
// parameterisation can move x in: what the data knows, whatever the constraint did. The CoM is
// reported only in the directions it observes, and held in the others.
//
// Changes of load are the shared detector's (core/model/payload_math.h, ChangeDetector) on each
// sample's innovation along the direction a change of mass moves the wrench, standardised by its
// predictive covariance (the estimated noise level plus what the fit has not yet separated), as in
// recursive_ls: candidate sums since each CUSUM side left zero become the new load's on an alarm,
// and the bias, the sensor's, is carried over. Derivation and study: docs/estimators.md.
#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "core/framework/registry.h"
#include "core/model/payload_math.h"
#include "estimators/barycentric_model.h"

namespace counterpoise {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The log-Cholesky parameters θ: α (log √m), c (3), d (log of S's diagonal, 3), S₀₁, S₁₂, S₀₂.
constexpr int kTheta = 10;
constexpr int kLoad = 10;  // π = (m, h, I_o) in barycentric_model.h's order
// Where a load's shape starts before the wrist has turned: S = 3 cm·1, a body whose radius of
// gyration is that of a hand-sized object. Only the prior's centre; the data moves it.
constexpr double kStartRadius = 0.03;
// The mass's floor: a milligram, whose weight (10 µN) no wrist sensor resolves. Below it the log
// parameterisation's gradient vanishes.
constexpr double kMinMass = 1e-6;

struct CeresInertialConfig {
  bool estimate_inertia = false;
  bool estimate_bias = false;
  std::string bias_drift = "none";
  double force_sigma = 0.1;
  double torque_sigma = 0.005;
  double memory = 0.0;
  double solve_rate = 100.0;
  int max_iterations = 10;
  double observable_std = 0.001;
  double valid_mass_std = 0.01;
  BiasWalkKeys bias_walk;
  ChangeDetectorConfig change;
  ToolConfig tool;

  template <class A>
  void Visit(A& a) {
    a("estimate_inertia", estimate_inertia,
      Doc("also fit the inertia, kept physical (seen only while the wrist turns); otherwise the load is a "
          "point mass at its CoM"));
    a("estimate_bias", estimate_bias,
      Doc("also fit a 6-axis sensor bias (told from the mass only by several poses; kept across changes "
          "of load)"));
    a("bias_drift", bias_drift,
      Doc("with estimate_bias: none (a constant bias) or linear (constant plus a rate, b₀ + b₁·t)")
          .OneOf({"none", "linear"}));
    bias_walk.Visit(a,
                    "random walk of the force bias, std after one second: within one load the bias is "
                    "taken as constant, and what earlier loads said of it ages by this [N/√s]");
    a("force_sigma", force_sigma,
      Doc("force noise the fit starts from; the noise level is then estimated from the residuals [N]").Greater(0));
    a("torque_sigma", torque_sigma, Doc("torque noise, likewise [N·m]").Greater(0));
    a("memory", memory,
      Doc("time constant of an exponential forgetting of old samples; 0: every sample since the last "
          "detected change of load [s]")
          .Min(0));
    a("solve_rate", solve_rate, Doc("solves per second of sample time; 0: after every sample [Hz]").Min(0));
    a("max_iterations", max_iterations, Doc("Levenberg–Marquardt iterations a solve").Min(1));
    a("observable_std", observable_std,
      Doc("a CoM axis counts as observed when its posterior std is below this [m]").Greater(0));
    a("valid_mass_std", valid_mass_std,
      Doc("the estimate is valid once the mass's posterior std is below this [kg]").Greater(0));
    a("change", change, Doc("the shared load-change detector"));
    a("tool", tool, Doc("the known hand and basket beyond the sensor"));
  }
};

// π(θ): every θ a rigid body (see the top of the file).
template <class T>
void BarycentricOf(const T* th, bool inertia, T* pi) {
  using std::exp;
  const T m = exp(T(2) * th[0]);
  const T c[3] = {th[1], th[2], th[3]};
  T S[3][3] = {{T(0), T(0), T(0)}, {T(0), T(0), T(0)}, {T(0), T(0), T(0)}};
  if (inertia) {
    S[0][0] = exp(th[4]);
    S[1][1] = exp(th[5]);
    S[2][2] = exp(th[6]);
    S[0][1] = th[7];
    S[1][2] = th[8];
    S[0][2] = th[9];
  }
  T sigma[3][3];  // Σ_c = m·S·Sᵀ
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      T sum(0);
      for (int k = 0; k < 3; ++k) sum += S[i][k] * S[j][k];
      sigma[i][j] = m * sum;
    }
  }
  const T trace = sigma[0][0] + sigma[1][1] + sigma[2][2];
  const T cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  // I_o = tr(Σ_c)·1 − Σ_c + m·(|c|²·1 − c·cᵀ)
  auto io = [&](int i, int j) { return (i == j ? trace + m * cc : T(0)) - sigma[i][j] - m * c[i] * c[j]; };
  pi[0] = m;
  for (int i = 0; i < 3; ++i) pi[1 + i] = m * c[i];
  pi[4] = io(0, 0);
  pi[5] = io(1, 1);
  pi[6] = io(2, 2);
  pi[7] = io(0, 1);
  pi[8] = io(0, 2);
  pi[9] = io(1, 2);
}

struct BarycentricFunctor {
  bool inertia;
  template <class T>
  bool operator()(const T* th, T* pi) const {
    BarycentricOf(th, inertia, pi);
    return true;
  }
};
using BarycentricMap = ceres::AutoDiffCostFunction<BarycentricFunctor, kLoad, kTheta>;

// π and dπ/dθ (row-major kLoad × kTheta) at θ.
void EvaluateBarycentric(const BarycentricMap& map, const double* theta, double* pi, double* jacobian) {
  const double* params[] = {theta};
  double* jacobians[] = {jacobian};
  map.Evaluate(params, pi, jacobian != nullptr ? jacobians : nullptr);
}

// The window's data as one residual block: Lᵀ·x(θ, b) − w, with A = L·Lᵀ and w = L⁻¹r, whose
// squared norm is xᵀAx − 2xᵀr up to a constant. L and w live in the estimator's state and are
// refreshed before each solve.
class WindowCost final : public ceres::CostFunction {
 public:
  WindowCost(int params, bool inertia, const MatP* upper, const VecP* w)
      : params_(params), map_(new BarycentricFunctor{inertia}), upper_(upper), w_(w) {
    set_num_residuals(params);
    mutable_parameter_block_sizes()->push_back(kTheta);
    if (params > kLoad) mutable_parameter_block_sizes()->push_back(params - kLoad);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    double pi[kLoad], d_pi[kLoad * kTheta];
    const bool want = jacobians != nullptr && jacobians[0] != nullptr;
    EvaluateBarycentric(map_, parameters[0], pi, want ? d_pi : nullptr);
    const int b = params_ - kLoad;
    VecP x(params_);
    x.head<kLoad>() = Eigen::Map<const Eigen::Matrix<double, kLoad, 1>>(pi);
    if (b > 0) x.tail(b) = Eigen::Map<const Eigen::VectorXd>(parameters[1], b);
    // A step so long that the mass overflows is refused (Ceres then takes a shorter one).
    if (!std::all_of(pi, pi + kLoad, [](double v) { return std::isfinite(v); })) return false;
    const MatP& U = *upper_;
    Eigen::Map<Eigen::VectorXd>(residuals, params_) = U * x - *w_;
    if (want) {
      const Eigen::Map<const Eigen::Matrix<double, kLoad, kTheta, Eigen::RowMajor>> G(d_pi);
      Eigen::Map<RowMajor>(jacobians[0], params_, kTheta) = U.leftCols<kLoad>() * G;
    }
    if (b > 0 && jacobians != nullptr && jacobians[1] != nullptr) {
      Eigen::Map<RowMajor>(jacobians[1], params_, b) = U.rightCols(b);
    }
    return true;
  }

 private:
  int params_;
  BarycentricMap map_;
  const MatP* upper_;
  const VecP* w_;
};

// The weak prior on θ around the last solution: unit std in θ's own units (1 m on the CoM and on
// S's off-diagonal, a factor e on S's diagonal), none on the mass. Wider than any load a hand holds;
// it decides only what the data does not see.
constexpr double kThetaPriorWeight[kTheta] = {0, 1, 1, 1, 1, 1, 1, 1, 1, 1};

class ThetaPrior final : public ceres::SizedCostFunction<kTheta, kTheta> {
 public:
  explicit ThetaPrior(const double* centre) : centre_(centre) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    for (int i = 0; i < kTheta; ++i) residuals[i] = kThetaPriorWeight[i] * (parameters[0][i] - centre_[i]);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + kTheta * kTheta, 0.0);
      for (int i = 0; i < kTheta; ++i) jacobians[0][i * kTheta + i] = kThetaPriorWeight[i];
    }
    return true;
  }

 private:
  const double* centre_;
};

class CeresInertialEstimator final : public PayloadEstimator {
 public:
  using Config = CeresInertialConfig;

  CeresInertialEstimator(const Config& config, const BuildContext& context)
      : config_(config),
        tools_(ResolveTools(config.tool, context.plant)),
        model_(true, config.estimate_bias, config.bias_drift == "linear"),
        params_(model_.params),
        walk_var_(config.bias_walk.Variance(model_)),
        map_(new BarycentricFunctor{config.estimate_inertia}) {}

  struct State : ComponentState {
    Sums load, up, down;  // since the change; since each CUSUM side left zero
    Sums sample;          // scratch: the last sample's
    KeptBias kept;        // what earlier loads told about the bias
    MatP kept_info;       // its information now
    VecP kept_rhs;
    VecP x;           // (π, b) of the last solve
    MatP covariance;  // of x
    MatP info;        // the window's information at the last solve
    MatP upper;       // Lᵀ of it, for the solve
    VecP w;           // L⁻¹·r
    double theta[kTheta] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    double centre[kTheta] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};  // of the prior: the last solution
    double bias[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    std::unique_ptr<ceres::Problem> problem;
    double pooled_force_rss = 0.0, pooled_torque_rss = 0.0;  // of earlier loads
    double pooled_force_dof = 0.0, pooled_torque_dof = 0.0;
    double force_var = 0.0, torque_var = 0.0;  // estimated noise variances
    double t0 = NAN, last_t = NAN, last_solve_t = -INFINITY;
    double load_since = NAN;  // when the current load began
    bool solved = false;
    HeldCom held_com;  // the CoM reported, held where the fit does not observe it
    double z = 0.0;
    long restarts = 0, outliers = 0;
    int iterations = 0;
    ChangeDetector detector;
    RigidBodyInertia tool;
    TareState tare;
    PayloadEstimate estimate;
  };

  Needs needs() const override {
    Needs n;
    n.motion = true;
    return n;
  }

  std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const override {
    auto st = std::make_unique<State>();
    st->tool = tools_.at(static_cast<std::size_t>(run.wrist));
    st->load.Clear(params_);
    st->up.Clear(params_);
    st->down.Clear(params_);
    st->kept_info.setZero(params_, params_);
    st->kept_rhs.setZero(params_);
    st->x.setZero(params_);
    st->covariance = model_.prior_std.cwiseAbs2().asDiagonal();
    st->info.setZero(params_, params_);
    st->upper.setZero(params_, params_);
    st->w.setZero(params_);
    st->force_var = config_.force_sigma * config_.force_sigma;
    st->torque_var = config_.torque_sigma * config_.torque_sigma;
    for (int i = 4; i < 7; ++i) st->theta[i] = st->centre[i] = std::log(kStartRadius);

    st->problem = std::make_unique<ceres::Problem>();
    std::vector<double*> blocks = {st->theta};
    if (params_ > kLoad) blocks.push_back(st->bias);
    st->problem->AddResidualBlock(new WindowCost(params_, config_.estimate_inertia, &st->upper, &st->w), nullptr,
                                  blocks);
    st->problem->AddResidualBlock(new ThetaPrior(st->centre), nullptr, st->theta);
    st->problem->SetParameterLowerBound(st->theta, 0, 0.5 * std::log(kMinMass));
    if (!config_.estimate_inertia) st->problem->SetManifold(st->theta, new ceres::SubsetManifold(kTheta, {4, 5, 6, 7, 8, 9}));
    return st;
  }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState& base) const override {
    State& st = base.As<State>();
    const WristSample& s = input.sample;
    if (st.tare.Feed(s.t, CompensateTool(s, st.tool, Wrench{}), config_.tool.tare_duration)) return st.estimate;
    const Vector6 y = ToVector(CompensateTool(s, st.tool, st.tare.bias));
    if (std::isnan(st.t0)) st.t0 = st.load_since = s.t;
    st.kept.Information(s.t, walk_var_, params_, &st.kept_info, &st.kept_rhs);
    Regressor phi;
    model_.Fill(s, s.t - st.t0, &phi);

    if (config_.memory > 0 && !std::isnan(st.last_t)) {
      const double keep = std::exp(-(s.t - st.last_t) / config_.memory);
      st.load.Scale(keep);
      st.up.Scale(keep);
      st.down.Scale(keep);
    }
    st.last_t = s.t;

    // Spikes. A sample whose innovation alone would carry the CUSUM over its threshold is an
    // outlier: it stays out of every sum. The detector sees each innovation clipped at half its
    // threshold, so that an alarm takes at least three samples far off the fit, one after another:
    // a real change brings them, isolated spikes do not. After the alarm the new load's fit
    // starts from the prior, and its samples are no longer far off it.
    st.z = Innovation(st, phi, y);
    const double h = st.detector.threshold > 0 ? st.detector.threshold : INFINITY;
    const bool outlier = std::abs(st.z) > h + ChangeDetector::kReference;
    st.outliers += outlier ? 1 : 0;
    const bool up_fresh = st.detector.up <= 0, down_fresh = st.detector.down <= 0;
    const bool alarm = st.detector.Feed(s.t, std::clamp(st.z, -0.5 * h, 0.5 * h), config_.change.false_alarms_per_hour);
    if (up_fresh) st.up.Clear(params_);
    if (down_fresh) st.down.Clear(params_);
    if (!outlier) {
      st.sample.Set(phi, y);
      st.load.Add(st.sample);
      st.up.Add(st.sample);
      st.down.Add(st.sample);
    }
    if (alarm) Restart(st, st.detector.alarm_side > 0 ? st.up : st.down, st.detector.onset);
    if (st.detector.up <= 0) st.up.Clear(params_);
    if (st.detector.down <= 0) st.down.Clear(params_);

    const bool due = !st.solved || config_.solve_rate <= 0 ||
                     s.t - st.last_solve_t >= 1.0 / config_.solve_rate - 1e-9;
    if (due && st.load.count > 0) {
      Solve(st);
      st.last_solve_t = s.t;
    }
    return st.estimate;
  }

  std::vector<std::string> TraceColumns() const override {
    return {"restarts", "outliers", "innovation_z", "noise_force", "noise_torque", "iterations"};
  }
  void AppendTrace(const ComponentState& base, std::vector<double>* row) const override {
    const State& st = base.As<State>();
    row->push_back(static_cast<double>(st.restarts));
    row->push_back(static_cast<double>(st.outliers));
    row->push_back(st.z);
    row->push_back(std::sqrt(st.force_var));
    row->push_back(std::sqrt(st.torque_var));
    row->push_back(st.iterations);
  }

 private:
  // The innovation y − Φx along the direction a change of mass moves the wrench (c and the shape
  // kept: ∂π/∂m = π/m), standardised by its predictive covariance Φ·P·Φᵀ + noise.
  double Innovation(const State& st, const Regressor& phi, const Vector6& y) const {
    const Vector6 e = y - phi * st.x;
    Matrix6 S = phi * st.covariance * phi.transpose();
    S.diagonal().head<3>().array() += st.force_var;
    S.diagonal().tail<3>().array() += st.torque_var;
    Eigen::Matrix<double, kLoad, 1> per_kg = Eigen::Matrix<double, kLoad, 1>::Unit(0);
    if (st.x[0] > 0) per_kg = st.x.head<kLoad>() / st.x[0];
    const Vector6 d = phi.leftCols<kLoad>() * per_kg;
    const Eigen::LLT<Matrix6> llt(S);
    const Vector6 Sd = llt.solve(d);
    const double dSd = d.dot(Sd);
    return dSd > 0 ? Sd.dot(e) / std::sqrt(dSd) : 0.0;
  }

  // The information of the load's samples at the current noise levels, with what earlier loads
  // told about the bias, and the broad prior of barycentric_model.h on the bias (around 0).
  void Information(const State& st, MatP* info, VecP* rhs) const {
    st.load.Information(st.force_var, st.torque_var, st.kept_info, st.kept_rhs, info, rhs);
    for (int i = kLoad; i < params_; ++i) (*info)(i, i) += 1.0 / (model_.prior_std[i] * model_.prior_std[i]);
  }

  void Solve(State& st) const {
    VecP rhs;
    Information(st, &st.info, &rhs);
    // A ridge far under any prior (1e-12 of the mean diagonal), so that the factor exists where
    // the data is blind (the inertia in a static pose); the θ prior decides those directions.
    st.info.diagonal().array() += 1e-12 * (st.info.trace() / params_ + 1.0);
    const Eigen::LLT<MatP> llt(st.info);
    st.upper = llt.matrixU();
    st.w = llt.matrixL().solve(rhs);
    std::copy(st.theta, st.theta + kTheta, st.centre);
    StartFromTheBetter(st, llt.solve(rhs));

    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = config_.max_iterations;
    options.logging_type = ceres::SILENT;
    options.num_threads = 1;
    options.function_tolerance = 1e-12;
    options.gradient_tolerance = 1e-12;
    options.parameter_tolerance = 1e-12;
    ceres::Solver::Summary summary;
    ceres::Solve(options, st.problem.get(), &summary);
    st.iterations = static_cast<int>(summary.iterations.size());
    const bool finite = std::all_of(st.theta, st.theta + kTheta, [](double v) { return std::isfinite(v); });
    if (!summary.IsSolutionUsable() || !finite) {
      std::copy(st.centre, st.centre + kTheta, st.theta);  // back to the last good solution
      st.estimate.valid = false;
      return;
    }
    st.solved = true;
    Covariance(st);
    UpdateNoise(st);
    const Eigen::Vector3d reported = st.estimate.com;
    model_.FillEstimate(st.x, st.covariance, config_.observable_std, config_.valid_mass_std, &st.estimate);
    st.estimate.has_inertia = config_.estimate_inertia;
    if (!config_.estimate_inertia) st.estimate.inertia.setZero();
    st.held_com.Hold(st.x, st.covariance, config_.observable_std, reported, &st.estimate);
  }

  // The window's cost at (θ, b): the data's quadratic form and the θ prior.
  double Cost(const State& st, const double* theta, const double* bias) const {
    double pi[kLoad];
    EvaluateBarycentric(map_, theta, pi, nullptr);
    VecP x(params_);
    x.head<kLoad>() = Eigen::Map<const Eigen::Matrix<double, kLoad, 1>>(pi);
    for (int i = kLoad; i < params_; ++i) x[i] = bias[i - kLoad];
    double cost = (st.upper * x - st.w).squaredNorm();
    for (int i = 0; i < kTheta; ++i) cost += std::pow(kThetaPriorWeight[i] * (theta[i] - st.centre[i]), 2);
    return cost;
  }

  // The solve starts from the last solution (warm) or from the linear least-squares solution made
  // a body (its mass, at least kMinMass, its CoM, the last shape), whichever costs less: a window
  // that once drove the mass to its floor (one pose, with a bias that takes the whole force) does
  // not hold the next solve there, where the mass's gradient vanishes.
  void StartFromTheBetter(State& st, const VecP& linear) const {
    double theta[kTheta], bias[12];
    std::copy(st.theta, st.theta + kTheta, theta);
    theta[0] = 0.5 * std::log(std::max(linear[0], kMinMass));
    if (linear[0] > kMinMass) {
      for (int i = 0; i < 3; ++i) theta[1 + i] = linear[1 + i] / linear[0];
    }
    for (int i = kLoad; i < params_; ++i) bias[i - kLoad] = linear[i];
    if (!st.solved || Cost(st, theta, bias) < Cost(st, st.theta, st.bias)) {
      std::copy(theta, theta + kTheta, st.theta);
      std::copy(bias, bias + (params_ - kLoad), st.bias);
    }
  }

  // x = (π(θ), b), and the covariance of x: that of the linear problem (the data's information and
  // the broad prior of barycentric_model.h) in the directions the parameterisation moves x in, at
  // x. With the inertia, every π is reachable; without it, I_o is the point mass's, whose change
  // follows m and h. This is what the data knows whatever the constraint did to the point
  // estimate: at a mass driven to its floor the log-Cholesky Jacobian would claim it known.
  void Covariance(State& st) const {
    double pi[kLoad];
    EvaluateBarycentric(map_, st.theta, pi, nullptr);
    const int b = params_ - kLoad;
    st.x.head<kLoad>() = Eigen::Map<const Eigen::Matrix<double, kLoad, 1>>(pi);
    for (int i = 0; i < b; ++i) st.x[kLoad + i] = st.bias[i];
    const int free_load = config_.estimate_inertia ? kLoad : 4, q = free_load + b;
    MatP T = MatP::Zero(params_, q);  // dx/d(free parameters)
    T.topLeftCorner(free_load, free_load).setIdentity();
    if (!config_.estimate_inertia) {
      // I_o = m·(|c|²·1 − c·cᵀ) = (|h|²·1 − h·hᵀ)/m: ∂/∂m at h kept, ∂/∂h_k.
      const Eigen::Vector3d c(st.theta[1], st.theta[2], st.theta[3]);
      const Eigen::Matrix3d point = c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
      T.block<6, 1>(4, 0) = -SymmetricVector(point);
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
        T.block<6, 1>(4, 1 + k) =
            SymmetricVector(2 * c[k] * Eigen::Matrix3d::Identity() - e * c.transpose() - c * e.transpose());
      }
    }
    if (b > 0) T.bottomRightCorner(b, b).setIdentity();
    MatP H = T.transpose() * st.info * T;
    for (int i = 0; i < free_load; ++i) H(i, i) += 1.0 / (model_.prior_std[i] * model_.prior_std[i]);
    const MatP P = H.ldlt().solve(MatP::Identity(q, q));
    st.covariance = T * P * T.transpose();
  }

  static Vector6 SymmetricVector(const Eigen::Matrix3d& m) {
    Vector6 v;
    v << m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2);
    return v;
  }

  // The noise variance of each group: residuals of this load and of earlier ones, plus one
  // sample's worth at the configured sigma; each group's share of the fitted directions.
  void UpdateNoise(State& st) const {
    const double fitted = 4 + (config_.estimate_inertia ? 6 : 0) + (params_ - kLoad);
    const double dof = std::max(0.0, 3 * st.load.count - 0.5 * fitted);
    const double sf2 = config_.force_sigma * config_.force_sigma, sn2 = config_.torque_sigma * config_.torque_sigma;
    st.force_var = (3 * sf2 + st.pooled_force_rss + (dof > 0 ? st.load.ForceRss(st.x) : 0.0)) /
                   (3 + st.pooled_force_dof + dof);
    st.torque_var = (3 * sn2 + st.pooled_torque_rss + (dof > 0 ? st.load.TorqueRss(st.x) : 0.0)) /
                    (3 + st.pooled_torque_dof + dof);
  }

  // A change of load: the new load's sums are the candidate's. The old load's samples leave their
  // residuals to the noise estimate, and the bias its marginal information (the old load's
  // parameters integrated out: the inverse of the bias block of the covariance) around its
  // estimate. The fit is warm-started from the old load: the same basket.
  void Restart(State& st, const Sums& candidate, double onset) const {
    ++st.restarts;
    st.load.Subtract(candidate);
    const double fitted = 4 + (config_.estimate_inertia ? 6 : 0) + (params_ - kLoad);
    const double dof = std::max(0.0, 3 * st.load.count - 0.5 * fitted);
    if (dof > 0) {
      st.pooled_force_rss += st.load.ForceRss(st.x);
      st.pooled_torque_rss += st.load.TorqueRss(st.x);
      st.pooled_force_dof += dof;
      st.pooled_torque_dof += dof;
    }
    const int b = params_ - kLoad;
    if (b > 0 && st.solved) {
      st.kept.Keep(st.x.tail(b), st.covariance.bottomRightCorner(b, b), KeptBias::StandsFor(st.load_since, onset));
      st.kept.Information(st.last_t, walk_var_, params_, &st.kept_info, &st.kept_rhs);
    }
    st.load_since = onset;
    st.load = candidate;
    // What the old load's fit said about the new one is gone: the load's part of the covariance
    // is the broad prior again until the next solve (due now), uncorrelated with the bias.
    const int l = kLoad;
    st.covariance.topRightCorner(l, b).setZero();
    st.covariance.bottomLeftCorner(b, l).setZero();
    st.covariance.topLeftCorner<kLoad, kLoad>() = model_.prior_std.head<kLoad>().cwiseAbs2().asDiagonal();
    st.last_solve_t = -INFINITY;
  }

  Config config_;
  std::vector<RigidBodyInertia> tools_;
  BarycentricModel model_;  // with I_o always: a point mass has one too
  int params_;
  VecP walk_var_;  // of the bias block, a second
  BarycentricMap map_;
};

COUNTERPOISE_REGISTER_ESTIMATOR(CeresInertialEstimator, "ceres_inertial",
                                "physically consistent fit, with Ceres, of the barycentric parameters under a "
                                "log-Cholesky parameterisation of the pseudo-inertia (mass, CoM, optionally inertia "
                                "and a drifting sensor bias), warm-started, with the shared change detector");

}  // namespace
}  // namespace counterpoise
