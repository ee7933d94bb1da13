// `ceres_inertial`: a sliding-window least-squares fit, with Ceres, of the Newton–Euler model of
// the held object's wrench on the sensor (core/model/payload_math.h, CalcNewtonEulerWrench):
//   f = m·(g − a − α×c − ω×(ω×c)),   n = c×f − I_c·α − ω×(I_c·ω)   (+ a constant bias),
// after the known tool's own inertial wrench is taken out. Unknowns: m ≥ 0, c, optionally I_c and
// the bias. A robust loss keeps contacts and spikes from dragging the fit; a weak prior pins what
// the window cannot see (a bias in one pose), and the posterior covariance says which CoM axes, and
// whether the bias, were observed. The CoM along the object's force (gravity, in a static pose) is
// seen only as far as that force turns in the sensor frame: in a window where it does not (a static
// pose, a load being changed) that component is not estimated but held where a turning window last
// saw it (see Solve).
//
// Changes of load. Each new sample's force is compared with the current fit (its innovation):
// - A sample far off the fit (above change.force_threshold) is quarantined: it stays out of the
//   window and the estimate is held. Only if the samples stay off the fit for change.confirm_time
//   is it a change of load, and the window restarts on them; if they come back sooner it was a
//   transient (a knock on the basket, a spike) and they are dropped. A step of load is therefore
//   followed after confirm_time, and a bump shorter than that never reaches the fit.
// - An object put in or taken out over a fraction of a second never jumps away from the fit: it
//   drifts. A mean innovation over the last change.track_window samples above
//   change.drift_threshold says the load is changing; the window then shrinks to those samples and
//   slides with the load, so the estimate follows it continuously, about half that window behind,
//   until the innovations settle and the window grows again. (The old detector restarted the window
//   whenever the residual stayed high for a few samples: on such a load it restarted every 0.1 s,
//   each time holding a stale estimate and then jumping, which the balance controller felt.)
#include <ceres/ceres.h>

#include <cmath>
#include <deque>

#include "core/model/payload_math.h"
#include "core/framework/registry.h"

namespace counterpoise {
namespace {

struct ChangeDetectorConfig {
  double force_threshold = 3.0;
  double confirm_time = 0.1;
  double drift_threshold = 0.5;
  int track_window = 25;

  template <class A>
  void Visit(A& a) {
    a("force_threshold", force_threshold,
      Doc("a sample whose force is further than this from the current fit is quarantined: kept out of "
          "the window, the estimate held [N]").Greater(0));
    a("confirm_time", confirm_time,
      Doc("quarantined samples that last this long are a change of load and restart the window; "
          "shorter runs are transients (a bump, a spike) and are dropped [s]").Min(0));
    a("drift_threshold", drift_threshold,
      Doc("a mean force residual (along the direction a change of mass moves the force) over the last "
          "track_window samples above this is a load changing gradually: the window shrinks to "
          "track_window and follows it, until the mean stays under half of this for as long [N]").Greater(0));
    a("track_window", track_window, Doc("samples in the window while the load changes").Min(1));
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
  double observable_angle = 0.005;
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
    a("observable_angle", observable_angle,
      Doc("the CoM along the object's force (g − a) counts as observable only in a window over which "
          "that direction turns by at least this RMS angle in the sensor frame; otherwise it is held "
          "where it was [rad]").Min(0));
    a("bias_mass_std", bias_mass_std,
      Doc("with estimate_bias, the mass counts as separated from the bias when its posterior std is "
          "below this [kg]").Greater(0));
    a("tool", tool, Doc("the known hand and basket beyond the sensor"));
    a("change", change, Doc("load-change detector"));
    a.Check(change.track_window >= min_samples && change.track_window <= window, "change",
            "a track_window between min_samples and window");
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

// The parameters (m, c) with the CoM's component along a unit direction d (the load axis) held:
// the tangent space is the mass and the plane perpendicular to d.
class HeldAxisManifold final : public ceres::Manifold {
 public:
  explicit HeldAxisManifold(const Eigen::Vector3d& d) {
    b1_ = d.unitOrthogonal();
    b2_ = d.cross(b1_);
  }
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    x_plus_delta[0] = x[0] + delta[0];
    for (int i = 0; i < 3; ++i) x_plus_delta[1 + i] = x[1 + i] + b1_[i] * delta[1] + b2_[i] * delta[2];
    return true;
  }
  bool PlusJacobian(const double* /*x*/, double* jacobian) const override {  // 4 × 3, row-major
    std::fill(jacobian, jacobian + 12, 0.0);
    jacobian[0] = 1.0;
    for (int i = 0; i < 3; ++i) {
      jacobian[3 * (1 + i) + 1] = b1_[i];
      jacobian[3 * (1 + i) + 2] = b2_[i];
    }
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    const Eigen::Vector3d dc(y[1] - x[1], y[2] - x[2], y[3] - x[3]);
    y_minus_x[0] = y[0] - x[0];
    y_minus_x[1] = b1_.dot(dc);
    y_minus_x[2] = b2_.dot(dc);
    return true;
  }
  bool MinusJacobian(const double* /*x*/, double* jacobian) const override {  // 3 × 4, row-major
    std::fill(jacobian, jacobian + 12, 0.0);
    jacobian[0] = 1.0;
    for (int i = 0; i < 3; ++i) {
      jacobian[4 + 1 + i] = b1_[i];
      jacobian[8 + 1 + i] = b2_[i];
    }
    return true;
  }

 private:
  Eigen::Vector3d b1_, b2_;
};

class CeresInertialEstimator final : public PayloadEstimator {
 public:
  using Config = CeresInertialConfig;

  CeresInertialEstimator(const Config& config, const BuildContext& context)
      : config_(config), tools_(ResolveTools(config.tool, context.plant)) {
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
    // Centre of the weak CoM prior: the last solution, also across a change of load (the new
    // object goes into the same basket), unless that load was too light to have a CoM worth
    // keeping; then com_prior.
    Eigen::Vector3d com_anchor = Eigen::Vector3d::Zero();
    double anchor_mass = 0.0;
    bool anchored = false;
    double last_solve_t = -1e300;
    std::vector<WristSample> quarantine;  // samples far off the fit, not (yet) in the window
    std::deque<double> innovations;  // force residuals along g − a − K·c of the last samples that entered
    double innovation_sum = 0.0;
    bool tracking = false;  // the load is changing: the window is change.track_window long
    int settled = 0;        // samples since the innovations fell back under drift_threshold / 2
    bool gravity_observed = false;  // the last window turned enough to see the CoM along load_axis
    Eigen::Vector3d load_axis = Eigen::Vector3d::UnitZ();  // the last window's mean g − a direction
    // Where the CoM along the load axis is held while no window turns (see Solve): where a
    // turning window last saw it, com_prior until one has.
    Eigen::Vector3d com_held = Eigen::Vector3d::Zero();
    long solves = 0, restarts = 0, transients = 0;
    int iterations = 0;
    bool bias_separable = true;
    Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();  // of (m, c), from the last fit
    RigidBodyInertia tool;  // the known part beyond this state's wrist sensor
    TareState tare;
    PayloadEstimate estimate;
  };

  Needs needs() const override {
    Needs n;
    n.motion = true;
    return n;
  }

  std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const override {
    auto state = std::make_unique<State>();
    state->tool = tools_.at(static_cast<std::size_t>(run.wrist));
    state->com_held = config_.com_prior;
    return state;
  }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState& base) const override {
    State& st = base.As<State>();
    WristSample s = input.sample;
    if (st.tare.Feed(s.t, CompensateTool(s, st.tool, Wrench{}), config_.tool.tare_duration)) return st.estimate;
    s.wrench = CompensateTool(s, st.tool, st.tare.bias);

    bool solve_now = false;
    if (st.has_solution) {
      Eigen::Matrix<double, 6, 4> d_mass_com;
      const Eigen::Vector3d innovation =
          CalcNewtonEulerWrench(Parameters(st), s, &d_mass_com, nullptr).head<3>() - s.wrench.force;
      // The direction a change of mass moves the force in: g − a − K·c.
      const Eigen::Vector3d u = d_mass_com.col(0).head<3>();
      const Eigen::Vector3d along = u.norm() > 1e-9 ? Eigen::Vector3d(u.normalized()) : Eigen::Vector3d::Zero();
      // Far off the fit, or, while the load changes, off the trend it follows.
      const Eigen::Vector3d trend = st.tracking && !st.innovations.empty()
                                        ? Eigen::Vector3d(along * st.innovation_sum / static_cast<double>(st.innovations.size()))
                                        : Eigen::Vector3d::Zero();
      if ((innovation - trend).norm() > config_.change.force_threshold) {
        st.quarantine.push_back(s);
        if (s.t - st.quarantine.front().t < config_.change.confirm_time - 1e-9) return st.estimate;
        RestartOnQuarantine(st);
        if (static_cast<int>(st.window.size()) >= config_.min_samples) {
          Solve(st);
          st.last_solve_t = s.t;
        }
        return st.estimate;
      }
      if (!st.quarantine.empty()) {
        // Back on the fit before confirm_time: a transient, whose samples never enter the window.
        st.quarantine.clear();
        ++st.transients;
      }
      solve_now = TrackDrift(st, along.dot(innovation));
    }
    st.window.push_back(s);
    const std::size_t length = static_cast<std::size_t>(st.tracking ? config_.change.track_window : config_.window);
    while (st.window.size() > length) st.window.pop_front();

    const bool due = solve_now || !st.has_solution || config_.solve_rate <= 0 ||
                     s.t - st.last_solve_t >= 1.0 / config_.solve_rate - 1e-9;
    if (static_cast<int>(st.window.size()) >= config_.min_samples && due) {
      Solve(st);
      st.last_solve_t = s.t;
    }
    return st.estimate;
  }

  std::vector<std::string> TraceColumns() const override {
    return {"window", "restarts", "transients", "tracking", "iterations", "bias_separable"};
  }
  void AppendTrace(const ComponentState& base, std::vector<double>* row) const override {
    const State& st = base.As<State>();
    row->push_back(static_cast<double>(st.window.size()));
    row->push_back(static_cast<double>(st.restarts));
    row->push_back(static_cast<double>(st.transients));
    row->push_back(st.tracking ? 1.0 : 0.0);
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
    const Eigen::Vector3d center = PriorCentre(st);
    problem.AddResidualBlock(new PriorCost(4, 1, center, Eigen::Vector3d::Constant(1.0 / config_.com_prior_sigma)),
                             nullptr, st.mass_com);
    // The CoM along the object's force is seen only as far as that force turns in the sensor frame
    // (the hand turning relative to gravity, or swinging). Without that — a static pose, the short
    // window of a changing load — the wrist's small accelerations still pretend to tell it: the
    // rotational terms α×c and ω×(ω×c) are tiny, and whatever the samples get wrong about a jolt
    // of the arm moves that axis by decimetres with a posterior std of millimetres (and the
    // controller's model CoM height, and its height loop, with it). That axis is then not
    // estimated but held where a turning window last saw it (com_prior until then); the axes
    // perpendicular to it, which every sample's torque pins, are fitted.
    const auto [axis, turn] = LoadAxis(st.window);
    st.load_axis = axis;
    st.gravity_observed = !st.tracking && turn >= config_.observable_angle;
    if (!st.gravity_observed) {
      Eigen::Map<Eigen::Vector3d> c(st.mass_com + 1);
      c += axis * axis.dot(st.com_held - c);
      problem.SetManifold(st.mass_com, new HeldAxisManifold(axis));
    }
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
      return;
    }
    FillEstimate(st);
    st.com_anchor = st.estimate.com;
    st.anchor_mass = st.estimate.mass;
    st.anchored = true;
    if (st.gravity_observed) {
      const Eigen::Vector3d& d = st.load_axis;
      const double along_std = std::sqrt(std::max(0.0, d.dot(st.covariance.bottomRightCorner<3, 3>() * d)));
      if (along_std < config_.observable_std) st.com_held = st.estimate.com;
    }
  }

 private:
  // A change of load confirmed: the window restarts on the newest quarantined samples (the load
  // may still be changing) and the fit starts afresh from them.
  void RestartOnQuarantine(State& st) const {
    st.window.clear();
    const std::size_t keep = std::min(st.quarantine.size(), static_cast<std::size_t>(config_.change.track_window));
    st.window.insert(st.window.end(), st.quarantine.end() - static_cast<std::ptrdiff_t>(keep), st.quarantine.end());
    st.quarantine.clear();
    st.innovations.clear();
    st.innovation_sum = 0.0;
    st.tracking = true;
    st.settled = 0;
    st.has_solution = false;
    ++st.restarts;
    if (static_cast<int>(st.window.size()) < config_.min_samples) {
      st.estimate.valid = false;
    }
  }

  // The mean innovation along the direction a change of mass moves the force in, over the last
  // track_window samples: above drift_threshold the load is changing and the window shrinks to
  // follow it (true: solve now, on the short window); under half of it for another track_window
  // samples, the change is over and the window grows again. Only that component: what a CoM the
  // fit has not yet got right does to a shaken object's force (α×c) is perpendicular to it.
  bool TrackDrift(State& st, double innovation) const {
    const auto n = static_cast<std::size_t>(config_.change.track_window);
    st.innovations.push_back(innovation);
    st.innovation_sum += innovation;
    if (st.innovations.size() > n) {
      st.innovation_sum -= st.innovations.front();
      st.innovations.pop_front();
    }
    if (st.innovations.size() < n) return false;
    const double drift = std::abs(st.innovation_sum) / static_cast<double>(n);
    if (!st.tracking && drift > config_.change.drift_threshold) {
      st.tracking = true;
      st.settled = 0;
      return true;
    }
    // Settled once the innovations have stayed under half the threshold for a whole track_window.
    st.settled = st.tracking && drift < 0.5 * config_.change.drift_threshold ? st.settled + 1 : 0;
    if (st.settled >= config_.change.track_window) st.tracking = false;
    return false;
  }

  // Centre of the CoM prior: the last solution, unless that load was too light to have a CoM worth
  // keeping (its weight under what the change detector sees), then com_prior.
  Eigen::Vector3d PriorCentre(const State& st) const {
    const double g = st.window.empty() ? 9.81 : st.window.back().gravity.norm();
    const bool keep = st.anchored && st.anchor_mass * g >= config_.change.force_threshold;
    return keep ? st.com_anchor : config_.com_prior;
  }

  // Over the window, the mean direction of g − a (what the object's force per kilogram points
  // along, up to the small rotational terms) and the RMS angle of each sample's g − a from it: the
  // CoM along that direction is seen only as far as it turns.
  static std::pair<Eigen::Vector3d, double> LoadAxis(const std::deque<WristSample>& window) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const WristSample& s : window) sum += (s.gravity - s.accel).stableNormalized();
    if (sum.norm() < 1e-9) return {Eigen::Vector3d::UnitZ(), 0.0};  // free fall: no axis at all
    const Eigen::Vector3d axis = sum.normalized();
    double sq = 0.0;
    for (const WristSample& s : window) sq += (s.gravity - s.accel).stableNormalized().cross(axis).squaredNorm();
    return {axis, std::sqrt(sq / static_cast<double>(window.size()))};
  }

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
    const Eigen::Vector3d c = st.mass_com[0] > 0.05 ? CalcStaticCom(mean, st.com_held) : PriorCentre(st);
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
    st.covariance = cov.topLeftCorner<4, 4>();
    e.has_inertia = config_.estimate_inertia;
    e.inertia = config_.estimate_inertia ? InertiaFromVector(p.inertia) : Eigen::Matrix3d::Zero();
    // The covariance is the data's and the weak prior's; an axis held along the load axis is not
    // observed whatever it says.
    const Eigen::Vector3d& down = st.load_axis;
    for (int i = 0; i < 3; ++i) {
      e.com_observed[i] = std::sqrt(std::max(0.0, cov(1 + i, 1 + i))) < config_.observable_std &&
                          (st.gravity_observed || std::abs(down[i]) < 0.1);
    }
    st.bias_separable = !config_.estimate_bias || std::sqrt(std::max(0.0, cov(0, 0))) < config_.bias_mass_std;
    e.valid = st.bias_separable;
  }

  Config config_;
  std::vector<RigidBodyInertia> tools_;  // one per wrist sensor
  Vector6 weight_;
  std::shared_ptr<ceres::LossFunction> loss_;
};

COUNTERPOISE_REGISTER_ESTIMATOR(CeresInertialEstimator, "ceres_inertial",
                                "sliding-window Ceres fit of the Newton-Euler model (mass, CoM, optionally "
                                "inertia and sensor bias), robust, with a load-change detector");

}  // namespace
}  // namespace counterpoise
