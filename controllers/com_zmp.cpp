// `com_zmp`: the paper's balance controller. A CoM–ZMP law (eq. 5) gives the CoM velocity; a
// resolver (controllers/body_resolver.h) turns it into joint velocities of the whole body — the
// MECoM resolution (eq. 3–4, Choi, Kim, Oh, You, IEEE T-RO 23(6), 2007) or, for ablation, a plain
// whole-body damped pseudo-inverse. With augmentation (eq. 8–9) the object estimated in each
// payload hand joins that hand as a point mass, so the model CoM is the CoM of robot and objects,
// and the references never change. Two baselines move the CoM reference instead: `shift`, the
// previous approach the paper criticises, and `wrench_offset`, the measured hand wrench balanced
// about the ZMP reference. An extension beyond the paper, off by default: a change of an estimate
// partly fed forward (eq. 5 alone takes a load back only at the rate K_G − K_z), with the
// acceleration bounded by ZMP budgets. The host's estimate gate decides when a hand's estimate is
// given up (core/sensing/host_sensing.h); the base pose is the host's floating-base estimate.
// Derivation in the code's notation: docs/mecom.md.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "controllers/body_resolver.h"
#include "core/framework/registry.h"
#include "core/model/kinematics.h"
#include "core/model/model_description.h"
#include "core/model/payload_math.h"

namespace counterpoise {
namespace {

struct ComZmpConfig : BodyMotionKeys {
  double k_com = 1.0;
  double k_zmp = 0.3;
  double k_height = 2.0;
  double k_orientation = 5.0;
  double k_posture = 1.0;
  bool augmentation = true;
  std::string reference = "fixed";
  double k_shift = 0.5;
  double augmentation_time_constant = 0.0;
  double augmentation_feedforward = 0.0;
  double feedforward_zmp_budget = 0.005;
  double feedforward_braking_budget = 0.04;
  double feedforward_time_constant = 0.005;

  template <class A>
  void Visit(A& a) {
    a("k_com", k_com, Doc("K_G of eq. 5: CoM error gain [1/s]").Greater(0));
    a("k_zmp", k_zmp, Doc("K_z of eq. 5: ZMP error gain [1/s]").Greater(0));
    a.Check(k_com > k_zmp, "k_zmp",
            "a value below k_com (eq. 5 is stable only for K_G > K_z > 0: docs/mecom.md)");
    a("k_height", k_height, Doc("gain holding the CoM height [1/s]").Min(0));
    a("k_orientation", k_orientation, Doc("gain holding the pelvis orientation [1/s]").Min(0));
    a("k_posture", k_posture, Doc("gain of the posture task in null spaces [1/s]").Min(0));
    a("augmentation", augmentation, Doc("add the estimated object to the model CoM (eq. 8–9)"));
    a("augmentation_time_constant", augmentation_time_constant,
      Doc("the augmented mass follows the estimate through a first-order lag this long, so a "
          "jump of the estimate does not jolt the body (0: none) [s]").Min(0));
    a("augmentation_feedforward", augmentation_feedforward,
      Doc("the feed-forward variant, an extension beyond the paper: share of the horizontal CoM shift a "
          "change of the estimate causes that the body takes back by itself, as fast as the "
          "feedforward_* budgets allow, on top of eq. 5 (0: eq. 5 alone, the paper's method; "
          "docs/mecom.md)").Min(0).Max(1));
    a("feedforward_zmp_budget", feedforward_zmp_budget,
      Doc("feed-forward variant only (inert while augmentation_feedforward is 0): it speeds the body up "
          "no harder than would move the ZMP this far (linear inverted pendulum: acceleration / ω²), "
          "however fast the estimate changes [m]").Greater(0));
    a("feedforward_braking_budget", feedforward_braking_budget,
      Doc("feed-forward variant only (inert while augmentation_feedforward is 0): it slows down no "
          "harder than would move the ZMP this far; braking a body that moves away from the load moves "
          "the ZMP away from the load too, back toward its reference [m]").Greater(0));
    a("feedforward_time_constant", feedforward_time_constant,
      Doc("feed-forward variant only (inert while augmentation_feedforward is 0): it moves no faster "
          "than what is pending over this time, so that the small changes of a noisy estimate do not "
          "shake the body [s]").Greater(0));
    BodyMotionKeys::Visit(a);
    a("reference", reference,
      Doc("fixed: the references never change (the paper); shift: the previous approach, the "
          "measured ZMP deviation slowly shifts the CoM reference; wrench_offset: the measured hand "
          "wrench, the known tool taken out, shifts the CoM reference so that its moment about the "
          "ZMP reference balances (docs/mecom.md)").OneOf({"fixed", "shift", "wrench_offset"}));
    a.Check(reference != "wrench_offset" || !augmentation, "reference",
            "wrench_offset with augmentation: false (with both, the object's weight would count twice)");
    a("k_shift", k_shift, Doc("rate of the reference shift, with reference: shift [1/s]").Min(0));
  }
};

class ComZmpController final : public BalanceController {
 public:
  using Config = ComZmpConfig;

  // A payload hand, named by its wrist sensor.
  struct Hand : PayloadHand {
    RigidBodyInertia tool;  // the known part beyond the sensor (hand, basket): wrench_offset
  };

  ComZmpController(const Config& config, const BuildContext& context)
      : config_(config), info_(*context.plant) {
    if (context.robot_model == nullptr) {
      throw InputError("controller com_zmp needs a plant with a robot model (e.g. simbody_humanoid)");
    }
    robot_ = context.robot_model;
    model_ = std::make_unique<KinematicModel>(robot_->robot);
    resolver_ = std::make_unique<BodyResolver>(*robot_, *model_, config.ResolverOptions(config.k_posture), context);
    reference_ = config.reference == "shift"           ? Reference::kShift
                 : config.reference == "wrench_offset" ? Reference::kWrenchOffset
                                                       : Reference::kFixed;
    feedforward_ = config.augmentation && config.augmentation_feedforward > 0;
    // Each held object rides on its hand's sensor link (the hands in the plant's wrist order).
    for (const PayloadHand& found : FindPayloadHands(*robot_, info_.wrist_sensors, "com_zmp")) {
      Hand hand;
      static_cast<PayloadHand&>(hand) = found;
      hand.tool = ResolveTool(ToolConfig{}, &info_, hands_.size());
      hands_.push_back(hand);
    }
    ActuatedJointLimits(robot_->robot, &lower_, &upper_);
  }

  // What the controller holds of one payload hand's estimate.
  struct HandState {
    PayloadEstimate held;  // last valid estimate
    bool augmenting = false;      // the gate passed a valid estimate this tick
    double augmented_mass = 0.0;  // the estimate's mass through the first-order lag
    int extra = -1;               // its point mass in State::extra; -1: none
    // The estimate the feed-forward last measured the shift of the model CoM against.
    double ff_mass = 0.0;
    Eigen::Vector3d ff_com = Eigen::Vector3d::Zero();
    bool ff_has = false;
  };

  struct State : ComponentState {
    State(const KinematicModel& model, BodyResolver::WorkPtr work) : data(model), work(std::move(work)) {}
    KinematicData data;  // world kinematics at the host's base estimate
    Eigen::VectorXd q0, q_cmd, qd;
    BodyResolver::WorkPtr work;  // the resolver's work space
    bool ticked = false;  // a tick has run (dt is known)
    Eigen::Matrix3d base_rotation0 = Eigen::Matrix3d::Identity();
    Eigen::Vector3d com_ref = Eigen::Vector3d::Zero();
    Eigen::Vector2d zmp_ref = Eigen::Vector2d::Zero();
    Eigen::Vector3d com_sum = Eigen::Vector3d::Zero();
    Eigen::Vector2d zmp_sum = Eigen::Vector2d::Zero();
    int samples = 0;
    bool started = false;
    // Feed-forward of estimate changes (augmentation_feedforward): the shift of the model CoM the
    // body has yet to take back.
    Eigen::Vector2d ff_pending = Eigen::Vector2d::Zero();
    Eigen::Vector2d ff_velocity = Eigen::Vector2d::Zero();
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    Eigen::Vector2d shift = Eigen::Vector2d::Zero();
    // wrench_offset: the hand wrenches' moment about the world origin and their force, summed over
    // the hands (world axes), their means over the reference window, and the offset last applied.
    Eigen::Vector3d hand_moment = Eigen::Vector3d::Zero(), hand_force = Eigen::Vector3d::Zero();
    Eigen::Vector3d hand_moment_sum = Eigen::Vector3d::Zero(), hand_force_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d hand_moment_ref = Eigen::Vector3d::Zero(), hand_force_ref = Eigen::Vector3d::Zero();
    int hand_samples = 0;
    // What the reference mode adds to the CoM reference this tick (horizontal).
    Eigen::Vector2d offset = Eigen::Vector2d::Zero();
    int saturated = 0;
    double last_time = 0.0;
    std::vector<HandState> hands;  // one per payload hand, the plant's wrist order
    std::vector<PointMass> extra;
  };

  std::unique_ptr<ComponentState> AllocateState(const RunContext&) const override {
    auto state = std::make_unique<State>(*model_, resolver_->AllocateWork());
    state->q0 = info_.initial_q;
    state->q_cmd = info_.initial_q;
    state->qd = Eigen::VectorXd::Zero(info_.initial_q.size());
    state->hands.resize(hands_.size());
    state->extra.reserve(hands_.size());  // the held objects, once there are estimates
    return state;
  }

  void Update(const ControllerInput& input, ComponentState& base_state, JointCommand* command) const override {
    State& st = base_state.As<State>();
    const SensorSnapshot& s = input.sensors;
    const double dt = st.ticked ? s.t - last_t(st) : 0.0;
    UpdateModel(s, input.payloads, &st);
    st.last_time = s.t;

    if (s.t < config_.start_time) {
      // Hold the posture and average the references.
      if (s.t >= config_.start_time - config_.reference_window) {
        st.com_sum += st.com;
        if (s.zmp.valid) st.zmp_sum += s.zmp.position;
        ++st.samples;
        if (reference_ == Reference::kWrenchOffset && MeasureHandWrenches(s, &st)) {
          st.hand_moment_sum += st.hand_moment;
          st.hand_force_sum += st.hand_force;
          ++st.hand_samples;
        }
      }
      command->q = st.q_cmd;
      command->qd.setZero();
      return;
    }
    if (!st.started) {
      st.started = true;
      if (st.samples > 0) {
        st.com_ref = st.com_sum / st.samples;
        st.zmp_ref = st.zmp_sum / st.samples;
      } else {
        st.com_ref = st.com;
        st.zmp_ref = s.zmp.position;
      }
      if (st.hand_samples > 0) {
        st.hand_moment_ref = st.hand_moment_sum / st.hand_samples;
        st.hand_force_ref = st.hand_force_sum / st.hand_samples;
      } else if (reference_ == Reference::kWrenchOffset && MeasureHandWrenches(s, &st)) {
        st.hand_moment_ref = st.hand_moment;
        st.hand_force_ref = st.hand_force;
      }
    }

    // Eq. 5, horizontally, errors desired − actual; the CoM height is held.
    if (reference_ == Reference::kShift) {
      // The previous approach: the reference CoM is moved away from the ZMP deviation for as
      // long as there is one (integral action), until the measured ZMP is back at its reference.
      // It converges for K_G > K_z, with time constant (K_G − K_z)/(k_shift·K_G) (docs/mecom.md).
      st.shift += dt * config_.k_shift * ((s.zmp.valid ? s.zmp.position : st.zmp_ref) - st.zmp_ref);
      st.offset = -st.shift;
    } else if (reference_ == Reference::kWrenchOffset && MeasureHandWrenches(s, &st)) {
      // Statics of robot and held objects about the ZMP reference P on the floor: the robot's
      // weight M·g at its CoM balances the change of the hands' moment about P since the
      // reference window, ΔΓ_P = ΔM_O − P × ΔF; so the CoM reference moves by
      // (−ΔΓ_P,y, ΔΓ_P,x) / (M·g) (docs/mecom.md). A sample that is not finite or saturated leaves
      // the last offset in place.
      const Eigen::Vector3d P(st.zmp_ref.x(), st.zmp_ref.y(), 0.0);
      const Eigen::Vector3d moment =
          (st.hand_moment - st.hand_moment_ref) - P.cross(st.hand_force - st.hand_force_ref);
      const double weight = model_->mass() * info_.gravity;
      st.offset = Eigen::Vector2d(-moment.y(), moment.x()) / weight;
    }
    const Eigen::Vector2d com_ref = st.com_ref.head<2>() + st.offset;
    const Eigen::Vector2d zmp = s.zmp.valid ? s.zmp.position : st.zmp_ref;
    Eigen::Vector3d com_velocity;
    com_velocity.head<2>() = config_.k_com * (com_ref - st.com.head<2>()) - config_.k_zmp * (st.zmp_ref - zmp);
    com_velocity.z() = config_.k_height * (st.com_ref.z() - st.com.z());
    // The feed-forward of estimate changes: the body takes back what is pending as fast as the
    // ZMP budgets allow, braking so as to arrive at rest, and eq. 5 corrects the rest. Speeding
    // up away from the load pushes the ZMP toward it, on top of the load itself, so that is held
    // to the tight budget; braking pulls the ZMP back, so it may be harder, which lets the body
    // run faster for the same distance (docs/mecom.md, "Choosing the gains"). The feed-forward
    // variant only: without it nothing is ever pending.
    if (feedforward_ && dt > 0) {
      // ω² = g / CoM height above the support foot.
      const double foot_z = st.data.pose[resolver_->support_foot_link()].translation.z();
      const double omega2 = info_.gravity / std::max(0.1, st.com_ref.z() - foot_z);
      const double a_speed_up = config_.feedforward_zmp_budget * omega2;
      const double a_brake = config_.feedforward_braking_budget * omega2;
      const double pending = st.ff_pending.norm();
      // Near arrival √(2·a·pending) grows without bound per unit pending, and the estimate's noise
      // would shake the body: there the approach is first order instead.
      const double speed = std::min(std::sqrt(2.0 * a_brake * pending), pending / config_.feedforward_time_constant);
      const Eigen::Vector2d wanted = pending > 0 ? Eigen::Vector2d(-st.ff_pending / pending * speed) : Eigen::Vector2d::Zero();
      const double a_max = wanted.norm() > st.ff_velocity.norm() ? a_speed_up : a_brake;
      Eigen::Vector2d change = wanted - st.ff_velocity;
      if (change.norm() > a_max * dt) change *= a_max * dt / change.norm();
      st.ff_velocity += change;
      st.ff_pending += dt * st.ff_velocity;
    }
    com_velocity.head<2>() += st.ff_velocity;
    // Hold the pelvis orientation it had at the start.
    const Eigen::Matrix3d R = st.data.pose[resolver_->root_link()].rotation;
    const Eigen::AngleAxisd error(st.base_rotation0 * R.transpose());
    const Eigen::Vector3d omega = config_.k_orientation * error.angle() * error.axis();

    const Eigen::VectorXd& qd =
        resolver_->Resolve(st.data, com_velocity, omega, st.q0, st.q_cmd, st.work.get()).joint_velocity;
    st.saturated = IntegrateJointVelocities(qd, config_.max_joint_speed, lower_, upper_, dt, &st.q_cmd, &st.qd);
    command->q = st.q_cmd;
    command->qd = st.qd;
  }

  std::vector<std::string> TraceColumns() const override {
    return {"com_x",        "com_y",        "com_z",      "com_ref_x",        "com_ref_y",
            "zmp_ref_x",    "zmp_ref_y",    "augment_mass", "feedforward_x", "feedforward_y",
            "saturated"};
  }
  void AppendTrace(const ComponentState& base_state, std::vector<double>* row) const override {
    const State& st = base_state.As<State>();
    row->insert(row->end(), {st.com.x(), st.com.y(), st.com.z(), st.com_ref.x() + st.offset.x(),
                             st.com_ref.y() + st.offset.y(), st.zmp_ref.x(), st.zmp_ref.y(),
                             AugmentedMass(st), st.ff_velocity.x(), st.ff_velocity.y(),
                             static_cast<double>(st.saturated)});
  }

 private:
  static double last_t(const State& st) { return st.last_time; }

  // The mass the model CoM holds beyond the robot's own, over all hands.
  static double AugmentedMass(const State& st) {
    double mass = 0.0;
    for (const PointMass& p : st.extra) mass += p.mass;
    return mass;
  }

  // The robot as the controller sees it: the encoders at the host's floating-base estimate. Each
  // hand's estimate comes through the host's gate: invalid, it is not augmented.
  void UpdateModel(const SensorSnapshot& s, const std::vector<PayloadEstimate>& estimates, State* st) const {
    CP_CHECK(s.base.valid, "the host gives a floating-base estimate for a plant with a robot model");
    Pose base;
    base.rotation = s.base.rotation;
    base.translation = s.base.position;
    if (!st->ticked) {
      st->ticked = true;
      st->base_rotation0 = base.rotation;
    }
    UpdateKinematics(*model_, s.joints.q, base, &st->data);

    const double dt = s.t - st->last_time;
    const double tau = config_.augmentation_time_constant;
    st->extra.clear();
    for (std::size_t h = 0; h < hands_.size(); ++h) {
      HandState& hs = st->hands[h];
      hs.augmenting = h < estimates.size() && estimates[h].valid;
      if (hs.augmenting) hs.held = estimates[h];
      const double target = hs.augmenting ? hs.held.mass : 0.0;
      hs.augmented_mass = tau > 0 && dt > 0 ? hs.augmented_mass + std::min(1.0, dt / tau) * (target - hs.augmented_mass)
                                            : target;
      hs.extra = -1;
      if (config_.augmentation && hs.held.valid && hs.augmented_mass > 0) {
        hs.extra = static_cast<int>(st->extra.size());
        st->extra.push_back({hands_[h].link, hs.augmented_mass, hands_[h].sensor_in_link * hs.held.com});
      }
    }
    UpdateCenterOfMass(*model_, st->extra, &st->data);
    st->com = st->data.com;

    // Only a change of an estimate itself is a change of the load: switching augmentation off
    // or on (the host's estimate gate) moves the model CoM but not the robot, and is not fed forward.
    if (feedforward_) {
      for (std::size_t h = 0; h < hands_.size(); ++h) {
        HandState& hs = st->hands[h];
        if (hs.augmenting && hs.ff_has && st->started) {
          const Eigen::Vector3d shift = CalcAugmentedCom(*st, h, hs.held.mass, hs.held.com) -
                                        CalcAugmentedCom(*st, h, hs.ff_mass, hs.ff_com);
          st->ff_pending += config_.augmentation_feedforward * shift.head<2>();
        }
        hs.ff_has = hs.augmenting;
        hs.ff_mass = hs.held.mass;
        hs.ff_com = hs.held.com;
      }
    }
  }

  // wrench_offset: the hands' wrenches as the wrist sensors measure them (the host's wrist
  // samples), the known tool's own wrench taken out, in the world at the sensors' poses in the
  // model: their moment about the world origin and their force, summed, into st.hand_moment and
  // st.hand_force. False, leaving them as they were, when a sample is not finite or is saturated.
  bool MeasureHandWrenches(const SensorSnapshot& s, State* st) const {
    Eigen::Vector3d moment = Eigen::Vector3d::Zero(), force = Eigen::Vector3d::Zero();
    for (std::size_t h = 0; h < hands_.size() && h < s.wrists.size(); ++h) {
      const WristSample& sample = s.wrists[h];
      if (sample.saturated || !sample.wrench.force.allFinite() || !sample.wrench.torque.allFinite() ||
          !sample.gravity.allFinite()) {
        return false;
      }
      const Wrench object = CompensateTool(sample, hands_[h].tool, Wrench{});
      const Pose sensor = st->data.pose[hands_[h].link] * hands_[h].sensor_in_link;
      const Eigen::Vector3d f = sensor.rotation * object.force;
      moment += sensor.translation.cross(f) + sensor.rotation * object.torque;
      force += f;
    }
    st->hand_moment = moment;
    st->hand_force = force;
    return true;
  }

  // The model CoM at the current poses with hand h's object taken as (mass, com in the sensor
  // frame) instead of what st.extra holds for it; the other hands' objects as st.extra holds them.
  Eigen::Vector3d CalcAugmentedCom(const State& st, std::size_t h, double mass, const Eigen::Vector3d& com) const {
    const KinematicData& d = st.data;
    Eigen::Vector3d moment = d.mass * d.com;
    double others = 0.0;
    for (std::size_t i = 0; i < st.extra.size(); ++i) {
      const PointMass& p = st.extra[i];
      if (static_cast<int>(i) == st.hands[h].extra) {
        moment -= p.mass * (d.pose[p.link] * p.position);
      } else {
        others += p.mass;
      }
    }
    const Hand& hand = hands_[h];
    moment += mass * (d.pose[hand.link] * (hand.sensor_in_link * com));
    return moment / (model_->mass() + others + mass);
  }

  Config config_;
  PlantInfo info_;
  const RobotModel* robot_ = nullptr;
  std::unique_ptr<KinematicModel> model_;
  // MECoM or the whole-body baseline, chosen once by config.resolver: it turns the CoM velocity and
  // the pelvis angular velocity into joint velocities, in the state's work space.
  std::unique_ptr<BodyResolver> resolver_;
  // config.reference and whether the feed-forward variant is on, decided once.
  enum class Reference { kFixed, kShift, kWrenchOffset };
  Reference reference_ = Reference::kFixed;
  bool feedforward_ = false;
  std::vector<Hand> hands_;  // the plant's wrist sensors, in order
  Eigen::VectorXd lower_, upper_;
};

COUNTERPOISE_REGISTER_CONTROLLER(ComZmpController, "com_zmp",
                                 "CoM-ZMP control (eq. 5) resolved by MECoM (eq. 3-4) or a whole-body "
                                 "pseudo-inverse, with optional mass augmentation (eq. 8-9)");

}  // namespace
}  // namespace counterpoise
