// `ceres_inertial`: a sliding-window least-squares fit, with Ceres, of the Newton–Euler model of
// the held object's wrench on the sensor (core/payload_math.h, CalcNewtonEulerWrench):
//   f = m·(g − a − α×c − ω×(ω×c)),   n = c×f − I_c·α − ω×(I_c·ω)   (+ a constant bias),
// after the known tool's own inertial wrench is taken out. Unknowns: m ≥ 0, c, optionally I_c and
// the bias. A robust loss keeps contacts and spikes from dragging the fit; weak priors pin what the
// window cannot see (the CoM along gravity in a static pose, a bias in one pose), and the posterior
// covariance says which CoM axes, and whether the bias, were observed. A change detector restarts
// the window when the wrench stops matching the fit (a load or an unload).
#include <ceres/ceres.h>

#include <cmath>
#include <deque>

#include "core/payload_math.h"
#include "core/registry.h"

namespace counterpoise {
namespace {

struct ChangeDetectorConfig {
  double force_threshold = 3.0;
  int samples = 5;

  template <class A>
  void Visit(A& a) {
    a("force_threshold", force_threshold,
      Doc("a force residual against the current fit above this is a change of load [N]").Greater(0));
    a("samples", samples, Doc("consecutive samples above the threshold that restart the window").Min(1));
  }
};

struct CeresInertialConfig {
  int window = 200;
  double solve_rate = 100.0;
  int min_samples = 20;
  bool estimate_inertia = false;
  bool estimate_bias = false;
  double force_sigma = 0.1;
  double torque_sigma = 0.005;
  std::string robust_loss = "huber";
  double robust_scale = 3.0;
  int max_iterations = 10;
  Eigen::Vector3d com_prior = Eigen::Vector3d::Zero();
  double com_prior_sigma = 0.5;
  double inertia_prior_sigma = 0.05;
  double bias_force_prior_sigma = 5.0;
  double bias_torque_prior_sigma = 0.5;
  double observable_std = 0.005;
  double bias_mass_std = 0.02;
  ToolConfig tool;
  ChangeDetectorConfig change;

  template <class A>
  void Visit(A& a) {
    a("window", window, Doc("samples in the sliding window").Min(2));
    a("solve_rate", solve_rate, Doc("solves per second of sample time; 0: after every sample [Hz]").Min(0));
    a("min_samples", min_samples, Doc("samples in the window before the first solve").Min(1));
    a.Check(min_samples <= window, "min_samples", "at most ceres_inertial.window");
    a("estimate_inertia", estimate_inertia, Doc("also fit the object's inertia about its CoM"));
    a("estimate_bias", estimate_bias,
      Doc("also fit a constant sensor bias (separable from the mass only with several poses; the "
          "estimate is marked invalid while it is not)"));
    a("force_sigma", force_sigma, Doc("force noise the residuals are scaled by [N]").Greater(0));
    a("torque_sigma", torque_sigma, Doc("torque noise the residuals are scaled by [N·m]").Greater(0));
    a("robust_loss", robust_loss, Doc("loss on each sample's scaled residual").OneOf({"huber", "cauchy", "none"}));
    a("robust_scale", robust_scale, Doc("where the robust loss starts to bend [in sigmas]").Greater(0));
    a("max_iterations", max_iterations, Doc("Levenberg–Marquardt iterations a solve").Min(1));
    a("com_prior", com_prior,
      Doc("CoM prior of a new load, for axes its first windows do not observe; later windows are held to "
          "the load's last solution instead [m, sensor frame]"));
    a("com_prior_sigma", com_prior_sigma, Doc("its standard deviation [m]").Greater(0));
    a("inertia_prior_sigma", inertia_prior_sigma, Doc("prior std of each inertia entry, around 0 [kg·m²]").Greater(0));
    a("bias_force_prior_sigma", bias_force_prior_sigma, Doc("prior std of the force bias, around 0 [N]").Greater(0));
    a("bias_torque_prior_sigma", bias_torque_prior_sigma, Doc("prior std of the torque bias [N·m]").Greater(0));
    a("observable_std", observable_std,
      Doc("a CoM axis counts as observed when its posterior std is below this [m]").Greater(0));
    a("bias_mass_std", bias_mass_std,
      Doc("with estimate_bias, the mass counts as separated from the bias when its posterior std is "
          "below this [kg]").Greater(0));
    a("tool", tool, Doc("the known hand and basket beyond the sensor"));
    a("change", change, Doc("load-change detector"));
  }
};

using Vector6 = Eigen::Matrix<double, 6, 1>;

// One sample's whitened residual W·(model(θ) − y), with analytic derivatives.
class SampleCost final : public ceres::CostFunction {
 public:
  SampleCost(const WristSample& sample, const Vector6& weight, bool inertia, bool bias)
      : sample_(sample), weight_(weight), inertia_(inertia), bias_(bias) {
    set_num_residuals(6);
    mutable_parameter_block_sizes()->push_back(4);
    if (inertia) mutable_parameter_block_sizes()->push_back(6);
    if (bias) mutable_parameter_block_sizes()->push_back(6);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    NewtonEulerParameters p;
    p.mass = parameters[0][0];
    p.com = Eigen::Vector3d(parameters[0][1], parameters[0][2], parameters[0][3]);
    int block = 1;
    const int inertia_block = inertia_ ? block++ : -1;
    const int bias_block = bias_ ? block++ : -1;
    if (inertia_block >= 0) p.inertia = Eigen::Map<const Vector6>(parameters[inertia_block]);
    if (bias_block >= 0) p.bias = Eigen::Map<const Vector6>(parameters[bias_block]);
    Eigen::Matrix<double, 6, 4> d_mc;
    Eigen::Matrix<double, 6, 6> d_inertia;
    const bool want = jacobians != nullptr;
    const Vector6 predicted = CalcNewtonEulerWrench(p, sample_, want ? &d_mc : nullptr,
                                                    want && inertia_ ? &d_inertia : nullptr);
    Eigen::Map<Vector6> r(residuals);
    r = weight_.cwiseProduct(predicted - ToVector(sample_.wrench));
    if (!want) return true;
    using RowMajor6x4 = Eigen::Matrix<double, 6, 4, Eigen::RowMajor>;
    using RowMajor6x6 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
    if (jacobians[0] != nullptr) {
      Eigen::Map<RowMajor6x4> j(jacobians[0]);
      j = weight_.asDiagonal() * d_mc;
    }
    if (inertia_block >= 0 && jacobians[inertia_block] != nullptr) {
      Eigen::Map<RowMajor6x6> j(jacobians[inertia_block]);
      j = weight_.asDiagonal() * d_inertia;
    }
    if (bias_block >= 0 && jacobians[bias_block] != nullptr) {
      Eigen::Map<RowMajor6x6> j(jacobians[bias_block]);
      j = weight_.asDiagonal().toDenseMatrix();
    }
    return true;
  }

 private:
  WristSample sample_;  // wrench: the object's, tool taken out
  Vector6 weight_;
  bool inertia_, bias_;
};

// A Gaussian prior (x − x0)/σ on the first `n` entries of a block (offset `offset`).
class PriorCost final : public ceres::CostFunction {
 public:
  PriorCost(int block_size, int offset, Eigen::VectorXd x0, Eigen::VectorXd inv_sigma)
      : offset_(offset), x0_(std::move(x0)), inv_sigma_(std::move(inv_sigma)) {
    set_num_residuals(static_cast<int>(x0_.size()));
    mutable_parameter_block_sizes()->push_back(block_size);
    block_size_ = block_size;
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(x0_.size());
    for (int i = 0; i < n; ++i) residuals[i] = (parameters[0][offset_ + i] - x0_[i]) * inv_sigma_[i];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + n * block_size_, 0.0);
      for (int i = 0; i < n; ++i) jacobians[0][i * block_size_ + offset_ + i] = inv_sigma_[i];
    }
    return true;
  }

 private:
  int offset_, block_size_ = 0;
  Eigen::VectorXd x0_, inv_sigma_;
};

class CeresInertialEstimator final : public PayloadEstimator {
 public:
  using Config = CeresInertialConfig;

  CeresInertialEstimator(const Config& config, const BuildContext& context)
      : config_(config), tool_(ResolveTool(config.tool, context.plant)) {
    weight_ << Eigen::Vector3d::Constant(1.0 / config.force_sigma), Eigen::Vector3d::Constant(1.0 / config.torque_sigma);
    if (config.robust_loss == "huber") loss_ = std::make_shared<ceres::HuberLoss>(config.robust_scale);
    if (config.robust_loss == "cauchy") loss_ = std::make_shared<ceres::CauchyLoss>(config.robust_scale);
  }

  struct State : ComponentState {
    std::deque<WristSample> window;  // wrenches are the object's (tool and tare bias out)
    double mass_com[4] = {0, 0, 0, 0};
    double inertia[6] = {0, 0, 0, 0, 0, 0};
    double bias[6] = {0, 0, 0, 0, 0, 0};
    bool has_solution = false;
    // Centre of the CoM prior: the last solution for the same load. A window without excitation
    // says nothing about the CoM along gravity; the prior then keeps what earlier windows saw,
    // instead of pulling that axis back to com_prior (a jump the controller would feel).
    Eigen::Vector3d com_anchor = Eigen::Vector3d::Zero();
    bool anchored = false;
    double last_solve_t = -1e300;
    int above = 0;
    long solves = 0, restarts = 0;
    int iterations = 0;
    bool bias_separable = true;
    TareState tare;
    PayloadEstimate estimate;
  };

  std::unique_ptr<ComponentState> AllocateState() const override { return std::make_unique<State>(); }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState& base) const override {
    State& st = base.As<State>();
    WristSample s = input.sample;
    if (st.tare.Feed(s.t, CompensateTool(s, tool_, Wrench{}), config_.tool.tare_duration)) return st.estimate;
    s.wrench = CompensateTool(s, tool_, st.tare.bias);

    if (st.has_solution && DetectChange(st, s)) {
      // Keep the samples that showed the change: they belong to the new load.
      while (static_cast<int>(st.window.size()) > config_.change.samples - 1) st.window.pop_front();
      st.has_solution = false;
      st.anchored = false;
      st.above = 0;
      ++st.restarts;
      st.estimate.valid = false;
      st.estimate.confidence = 0.0;
    }
    st.window.push_back(s);
    while (static_cast<int>(st.window.size()) > config_.window) st.window.pop_front();

    const bool due = !st.has_solution || config_.solve_rate <= 0 || s.t - st.last_solve_t >= 1.0 / config_.solve_rate - 1e-9;
    if (static_cast<int>(st.window.size()) >= config_.min_samples && due) {
      Solve(st);
      st.last_solve_t = s.t;
    }
    return st.estimate;
  }

  std::vector<std::string> TraceColumns() const override {
    return {"window", "restarts", "iterations", "bias_separable"};
  }
  void AppendTrace(const ComponentState& base, std::vector<double>* row) const override {
    const State& st = base.As<State>();
    row->push_back(static_cast<double>(st.window.size()));
    row->push_back(static_cast<double>(st.restarts));
    row->push_back(st.iterations);
    row->push_back(st.bias_separable ? 1.0 : 0.0);
  }

  // One solve over the current window, warm-started from the last solution.
  void Solve(State& st) const {
    if (!st.has_solution) Initialize(st);
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.enable_fast_removal = false;
    ceres::Problem problem(problem_options);
    std::vector<double*> blocks = {st.mass_com};
    if (config_.estimate_inertia) blocks.push_back(st.inertia);
    if (config_.estimate_bias) blocks.push_back(st.bias);
    for (const WristSample& s : st.window) {
      problem.AddResidualBlock(new SampleCost(s, weight_, config_.estimate_inertia, config_.estimate_bias),
                               loss_.get(), blocks);
    }
    problem.AddResidualBlock(new PriorCost(4, 1, st.anchored ? st.com_anchor : config_.com_prior,
                                           Eigen::Vector3d::Constant(1.0 / config_.com_prior_sigma)),
                             nullptr, st.mass_com);
    if (config_.estimate_inertia) {
      problem.AddResidualBlock(new PriorCost(6, 0, Vector6::Zero(), Vector6::Constant(1.0 / config_.inertia_prior_sigma)),
                               nullptr, st.inertia);
    }
    if (config_.estimate_bias) {
      Vector6 inv;
      inv << Eigen::Vector3d::Constant(1.0 / config_.bias_force_prior_sigma),
          Eigen::Vector3d::Constant(1.0 / config_.bias_torque_prior_sigma);
      problem.AddResidualBlock(new PriorCost(6, 0, Vector6::Zero(), inv), nullptr, st.bias);
    }
    problem.SetParameterLowerBound(st.mass_com, 0, 0.0);

    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    options.max_num_iterations = config_.max_iterations;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    options.num_threads = 1;
    options.function_tolerance = 1e-8;
    options.parameter_tolerance = 1e-10;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    ++st.solves;
    st.iterations = static_cast<int>(summary.iterations.size());
    st.has_solution = summary.IsSolutionUsable() && std::isfinite(st.mass_com[0]);
    if (!st.has_solution) {
      st.estimate.valid = false;
      st.estimate.confidence = 0.0;
      return;
    }
    FillEstimate(st);
    st.com_anchor = st.estimate.com;
    st.anchored = true;
  }

 private:
  // Eq. 6–7 on the window's mean wrench: a starting point close enough for a few iterations.
  void Initialize(State& st) const {
    Wrench mean;
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const auto& s : st.window) {
      mean.force += s.wrench.force;
      mean.torque += s.wrench.torque;
      g += s.gravity - (s.has_motion ? s.accel : Eigen::Vector3d::Zero());
    }
    const double n = static_cast<double>(st.window.size());
    mean.force /= n;
    mean.torque /= n;
    st.mass_com[0] = CalcStaticMass(mean.force, g / n);
    const Eigen::Vector3d axis = mean.force.normalized();
    const Eigen::Vector3d c = st.mass_com[0] > 0.05 ? Eigen::Vector3d(CalcStaticCom(mean) + axis * axis.dot(config_.com_prior))
                                                    : Eigen::Vector3d(config_.com_prior);
    for (int i = 0; i < 3; ++i) st.mass_com[1 + i] = c[i];
    std::fill(st.inertia, st.inertia + 6, 0.0);
    std::fill(st.bias, st.bias + 6, 0.0);
  }

  NewtonEulerParameters Parameters(const State& st) const {
    NewtonEulerParameters p;
    p.mass = st.mass_com[0];
    p.com = Eigen::Vector3d(st.mass_com[1], st.mass_com[2], st.mass_com[3]);
    if (config_.estimate_inertia) p.inertia = Eigen::Map<const Vector6>(st.inertia);
    if (config_.estimate_bias) p.bias = Eigen::Map<const Vector6>(st.bias);
    return p;
  }

  bool DetectChange(State& st, const WristSample& s) const {
    const Vector6 predicted = CalcNewtonEulerWrench(Parameters(st), s);
    const double residual = (predicted.head<3>() - s.wrench.force).norm();
    st.above = residual > config_.change.force_threshold ? st.above + 1 : 0;
    return st.above >= config_.change.samples;
  }

  // The estimate, with the Gauss–Newton covariance of (m, c) from the whitened Jacobian.
  void FillEstimate(State& st) const {
    const NewtonEulerParameters p = Parameters(st);
    const int n = 4 + (config_.estimate_inertia ? 6 : 0) + (config_.estimate_bias ? 6 : 0);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::MatrixXd J(6, n);
    for (const WristSample& s : st.window) {
      Eigen::Matrix<double, 6, 4> d_mc;
      Eigen::Matrix<double, 6, 6> d_inertia;
      CalcNewtonEulerWrench(p, s, &d_mc, &d_inertia);
      int col = 0;
      J.middleCols(col, 4) = weight_.asDiagonal() * d_mc;
      col += 4;
      if (config_.estimate_inertia) {
        J.middleCols(col, 6) = weight_.asDiagonal() * d_inertia;
        col += 6;
      }
      if (config_.estimate_bias) J.middleCols(col, 6) = weight_.asDiagonal().toDenseMatrix();
      H.noalias() += J.transpose() * J;
    }
    for (int i = 1; i < 4; ++i) H(i, i) += 1.0 / (config_.com_prior_sigma * config_.com_prior_sigma);
    int col = 4;
    if (config_.estimate_inertia) {
      for (int i = 0; i < 6; ++i) H(col + i, col + i) += 1.0 / (config_.inertia_prior_sigma * config_.inertia_prior_sigma);
      col += 6;
    }
    if (config_.estimate_bias) {
      for (int i = 0; i < 6; ++i) {
        const double s = i < 3 ? config_.bias_force_prior_sigma : config_.bias_torque_prior_sigma;
        H(col + i, col + i) += 1.0 / (s * s);
      }
    }
    H(0, 0) += 1e-12;  // the mass has no prior; keep H invertible at m = 0
    const Eigen::MatrixXd cov = H.ldlt().solve(Eigen::MatrixXd::Identity(n, n));

    PayloadEstimate& e = st.estimate;
    e.mass = p.mass;
    e.com = p.com;
    e.covariance = cov.topLeftCorner<4, 4>();
    e.has_inertia = config_.estimate_inertia;
    e.inertia = config_.estimate_inertia ? InertiaFromVector(p.inertia) : Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) e.com_observed[i] = std::sqrt(std::max(0.0, cov(1 + i, 1 + i))) < config_.observable_std;
    st.bias_separable = !config_.estimate_bias || std::sqrt(std::max(0.0, cov(0, 0))) < config_.bias_mass_std;
    e.valid = st.bias_separable;
    const double mass_std = std::sqrt(std::max(0.0, cov(0, 0)));
    e.confidence = e.valid ? 1.0 / (1.0 + mass_std / 0.01) : 0.0;
  }

  Config config_;
  RigidBodyInertia tool_;
  Vector6 weight_;
  std::shared_ptr<ceres::LossFunction> loss_;
};

COUNTERPOISE_REGISTER_ESTIMATOR(CeresInertialEstimator, "ceres_inertial",
                                "sliding-window Ceres fit of the Newton-Euler model (mass, CoM, optionally "
                                "inertia and sensor bias), robust, with a load-change detector");

}  // namespace
}  // namespace counterpoise
