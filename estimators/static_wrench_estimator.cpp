// `static_wrench`: the paper's eq. 6 and 7 on the wrist wrench, the known tool taken out first.
//
// From one static pose only the CoM component perpendicular to gravity is observable (eq. 7 gives
// exactly that part); the component along gravity comes from a configured prior. A moving average
// filters the wrench; while the wrist moves, eq. 6 uses g − a (the rotational terms are ignored).
#include <cmath>
#include <vector>

#include "core/model/payload_math.h"
#include "core/framework/registry.h"

namespace counterpoise {
namespace {

struct StaticWrenchConfig {
  int filter_window = 50;
  bool use_acceleration = true;
  Eigen::Vector3d com_prior = Eigen::Vector3d::Zero();
  double min_mass = 0.05;
  std::string mass_form = "unsigned";
  ToolConfig tool;

  template <class A>
  void Visit(A& a) {
    a("filter_window", filter_window,
      Doc("moving average over this many samples of the compensated wrench; 1: no filter").Min(1));
    a("use_acceleration", use_acceleration,
      Doc("eq. 6 with the total acceleration g − a when the sample has motion (else g alone)"));
    a("com_prior", com_prior,
      Doc("CoM assumed where a static pose cannot see it: its component along gravity is taken "
          "from here [m, sensor frame]"));
    a("min_mass", min_mass, Doc("below this mass the CoM is not computed (reported as the prior) [kg]").Min(0));
    a("mass_form", mass_form,
      Doc("eq. 6 as the paper has it, unsigned: m = |f| / |g − a| (an empty hand reads the noise's "
          "magnitude); or signed: the projection m = fᵀ(g − a) / |g − a|², zero-mean on an empty hand")
          .OneOf({"unsigned", "signed"}));
    a("tool", tool, Doc("the known hand and basket beyond the sensor"));
  }
};

class StaticWrenchEstimator final : public PayloadEstimator {
 public:
  using Config = StaticWrenchConfig;

  StaticWrenchEstimator(const Config& config, const BuildContext& context)
      : config_(config), tools_(ResolveTools(config.tool, context.plant)), mass_form_signed_(config.mass_form == "signed") {}

  struct State : ComponentState {
    std::vector<Eigen::Matrix<double, 9, 1>> ring;  // wrench (6) and total acceleration (3)
    Eigen::Matrix<double, 9, 1> sum = Eigen::Matrix<double, 9, 1>::Zero();
    std::size_t next = 0, count = 0;
    long updates = 0;
    RigidBodyInertia tool;  // the known part beyond this state's wrist sensor
    TareState tare;
    PayloadEstimate last;
  };

  std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const override {
    auto state = std::make_unique<State>();
    state->tool = tools_.at(static_cast<std::size_t>(run.wrist));
    state->ring.assign(static_cast<std::size_t>(config_.filter_window), Eigen::Matrix<double, 9, 1>::Zero());
    return state;
  }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState& base) const override {
    State& st = base.As<State>();
    const WristSample& s = input.sample;
    if (st.tare.Feed(s.t, CompensateTool(s, st.tool, Wrench{}), config_.tool.tare_duration)) return st.last;
    const Wrench w = CompensateTool(s, st.tool, st.tare.bias);
    const bool motion = s.has_motion && config_.use_acceleration;
    Eigen::Matrix<double, 9, 1> x;
    x << w.force, w.torque, motion ? Eigen::Vector3d(s.gravity - s.accel) : s.gravity;

    // Running sum over the ring; recomputed now and then so rounding cannot accumulate.
    std::vector<Eigen::Matrix<double, 9, 1>>& ring = st.ring;
    if (st.count == ring.size()) st.sum -= ring[st.next];
    ring[st.next] = x;
    st.sum += x;
    st.next = (st.next + 1) % ring.size();
    st.count = std::min(st.count + 1, ring.size());
    if (++st.updates % 100000 == 0) {
      st.sum.setZero();
      for (std::size_t i = 0; i < st.count; ++i) st.sum += ring[i];
    }
    const Eigen::Matrix<double, 9, 1> mean = st.sum / static_cast<double>(st.count);

    PayloadEstimate e;
    Wrench mean_wrench;
    mean_wrench.force = mean.head<3>();
    mean_wrench.torque = mean.segment<3>(3);
    const Eigen::Vector3d total = mean.tail<3>();
    e.mass = mass_form_signed_ ? std::max(0.0, CalcSignedStaticMass(mean_wrench.force, total))
                               : CalcStaticMass(mean_wrench.force, total);
    const Eigen::Vector3d down = total.normalized();
    if (e.mass >= config_.min_mass) {
      // Eq. 7 gives the part perpendicular to the force; the part along it comes from the prior.
      e.com = CalcStaticCom(mean_wrench, config_.com_prior);
      for (int i = 0; i < 3; ++i) e.com_observed[i] = std::abs(down[i]) < 0.1 ? 1 : 0;
    } else {
      e.com = config_.com_prior;
    }
    // In free fall (the first instant of a drop, or a log's gap) the wrench says nothing about
    // the mass: eq. 6 would divide by a vanishing acceleration.
    const bool falling = total.norm() < 1.0;
    if (falling) e.mass = 0.0;
    e.valid = st.count == ring.size() && !falling;
    st.last = e;
    return e;
  }

 private:
  Config config_;
  std::vector<RigidBodyInertia> tools_;  // one per wrist sensor
  bool mass_form_signed_;
};

COUNTERPOISE_REGISTER_ESTIMATOR(StaticWrenchEstimator, "static_wrench",
                                "eq. 6-7 of the paper on the filtered wrist wrench, tool compensated");

}  // namespace
}  // namespace counterpoise
