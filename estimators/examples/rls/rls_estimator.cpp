// `rls`: recursive least squares on the linear-in-parameters wrench model, O(1) per sample.
//
// With h = m·c the object's force is linear in θ = (m, h):
//   f = m·(g − a) − ([α]× + [ω]×[ω]×)·h,   n ≈ h × (g − a) = −[g − a]×·h,
// the torque dropping the object's own rotational inertia (a point mass). Each of the six rows is
// one scalar RLS update of a 4×4 covariance, weighted by the sensor noise, with exponential
// forgetting; a force innovation above a threshold for a few samples resets the covariance so a
// new load is picked up at once. The tool beyond each wrist sensor is taken out with the shared
// core/model/payload_math.h functions, like the built-in estimators; a static log (no motion columns)
// serves too, so it declares no needs.
#include <cmath>

#include "core/model/payload_math.h"
#include "core/framework/registry.h"
#include "core/model/spatial.h"

namespace {

using counterpoise::Doc;
using counterpoise::Skew;

struct RlsConfig {
  double forgetting = 0.999;
  double force_sigma = 0.1;
  double torque_sigma = 0.005;
  double initial_std = 10.0;
  double reset_threshold = 3.0;
  int reset_samples = 5;
  int min_samples = 20;
  double min_mass = 0.05;
  counterpoise::ToolConfig tool;

  template <class A>
  void Visit(A& a) {
    a("forgetting", forgetting, Doc("forgetting factor per sample").Greater(0).Max(1));
    a("force_sigma", force_sigma, Doc("force noise [N]").Greater(0));
    a("torque_sigma", torque_sigma, Doc("torque noise [N·m]").Greater(0));
    a("initial_std", initial_std, Doc("prior std of m [kg] and h [kg·m] after a reset").Greater(0));
    a("reset_threshold", reset_threshold, Doc("force innovation that counts as a load change [N]").Greater(0));
    a("reset_samples", reset_samples, Doc("consecutive samples above it that reset the fit").Min(1));
    a("min_samples", min_samples, Doc("samples after a reset before the estimate is valid").Min(1));
    a("min_mass", min_mass, Doc("below this mass the CoM is not computed [kg]").Min(0));
    a("tool", tool, Doc("the known hand and basket beyond the sensor"));
  }
};

class RlsEstimator final : public counterpoise::PayloadEstimator {
 public:
  using Config = RlsConfig;

  RlsEstimator(const Config& config, const counterpoise::BuildContext& context)
      : config_(config), tools_(counterpoise::ResolveTools(config.tool, context.plant)) {}

  struct State : counterpoise::ComponentState {
    Eigen::Vector4d theta = Eigen::Vector4d::Zero();
    Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
    int samples = 0, above = 0;
    counterpoise::RigidBodyInertia tool;  // the known part beyond this state's wrist sensor
    counterpoise::TareState tare;
    counterpoise::PayloadEstimate estimate;
  };

  std::unique_ptr<counterpoise::ComponentState> AllocateState(const counterpoise::RunContext& run) const override {
    auto state = std::make_unique<State>();
    state->tool = tools_.at(static_cast<std::size_t>(run.wrist));
    Reset(*state);
    return state;
  }

  counterpoise::PayloadEstimate Update(const counterpoise::EstimatorInput& input,
                                       counterpoise::ComponentState& base) const override {
    State& st = base.As<State>();
    const counterpoise::WristSample& s = input.sample;
    if (st.tare.Feed(s.t, counterpoise::CompensateTool(s, st.tool, {}), config_.tool.tare_duration)) return st.estimate;
    const counterpoise::Wrench w = counterpoise::CompensateTool(s, st.tool, st.tare.bias);

    const Eigen::Vector3d u = s.gravity - (s.has_motion ? s.accel : Eigen::Vector3d::Zero());
    const Eigen::Matrix3d W = Skew(s.omega);
    const Eigen::Matrix3d K = s.has_motion ? Eigen::Matrix3d(Skew(s.alpha) + W * W) : Eigen::Matrix3d::Zero();
    Eigen::Matrix<double, 6, 4> A;
    A << u, -K, Eigen::Vector3d::Zero(), -Skew(u);
    Eigen::Matrix<double, 6, 1> y;
    y << w.force, w.torque;

    const double innovation = (A.topRows<3>() * st.theta - w.force).norm();
    st.above = st.samples >= config_.min_samples && innovation > config_.reset_threshold ? st.above + 1 : 0;
    if (st.above >= config_.reset_samples) Reset(st);

    st.P /= config_.forgetting;
    for (int r = 0; r < 6; ++r) {
      const double sigma = r < 3 ? config_.force_sigma : config_.torque_sigma;
      const Eigen::Vector4d phi = A.row(r).transpose();
      const Eigen::Vector4d Pphi = st.P * phi;
      const double denom = sigma * sigma + phi.dot(Pphi);
      const Eigen::Vector4d gain = Pphi / denom;
      st.theta += gain * (y[r] - phi.dot(st.theta));
      st.P -= gain * Pphi.transpose();
    }
    ++st.samples;

    counterpoise::PayloadEstimate& e = st.estimate;
    e.mass = std::max(0.0, st.theta[0]);
    e.com = e.mass >= config_.min_mass ? Eigen::Vector3d(st.theta.tail<3>() / st.theta[0]) : Eigen::Vector3d::Zero();
    e.valid = st.samples >= config_.min_samples;
    const Eigen::Vector3d down = u.normalized();
    for (int i = 0; i < 3; ++i) e.com_observed[i] = e.mass >= config_.min_mass && std::abs(down[i]) < 0.1;
    return e;
  }

 private:
  void Reset(State& st) const {
    st.P = Eigen::Matrix4d::Identity() * config_.initial_std * config_.initial_std;
    st.theta.setZero();
    st.samples = 0;
    st.above = 0;
  }

  Config config_;
  std::vector<counterpoise::RigidBodyInertia> tools_;  // one per wrist sensor
};

COUNTERPOISE_REGISTER_ESTIMATOR(RlsEstimator, "rls", "recursive least squares, O(1) a sample (example plugin)");

}  // namespace
