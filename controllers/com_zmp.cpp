// `com_zmp`: the paper's balance controller. A CoM–ZMP law (eq. 5) gives the CoM velocity; a
// resolver turns it into joint velocities of the whole body — the MECoM resolution (eq. 3–4,
// Choi, Kim, Oh, You, IEEE T-RO 23(6), 2007) or, for ablation, a plain whole-body damped
// pseudo-inverse. With augmentation (eq. 8–9) the object estimated in each payload hand joins that
// hand as a point mass, so the model CoM is the CoM of robot and objects, and the references never
// change. A change of an estimate is partly fed forward (eq. 5 alone takes a load back only at
// the rate K_G − K_z), with the acceleration bounded by ZMP budgets. The host's estimate gate decides
// when a hand's estimate is given up (core/sensing/host_sensing.h); the base pose is the host's
// floating-base estimate.
// Derivation in the code's notation: docs/mecom.md.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <type_traits>
#include <utility>

#include "core/model/kinematics.h"
#include "core/model/model_description.h"
#include "core/framework/registry.h"
#include "core/model/spatial.h"

namespace counterpoise {
namespace {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct ComZmpConfig {
  double k_com = 1.0;
  double k_zmp = 0.3;
  double k_height = 2.0;
  double k_orientation = 5.0;
  double k_posture = 1.0;
  bool augmentation = true;
  std::string resolver = "mecom";
  std::string support_leg = "right_leg";
  std::vector<std::string> cartesian_arms;
  double start_time = 1.0;
  double reference_window = 0.5;
  double damping = 1e-3;
  double max_joint_speed = 3.0;
  std::string reference = "fixed";
  double k_shift = 0.5;
  double augmentation_time_constant = 0.0;
  double augmentation_feedforward = 0.2;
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
      Doc("share of the horizontal CoM shift a change of the estimate causes that the body takes back "
          "by itself, as fast as the two feed-forward budgets allow, on top of eq. 5 (0: eq. 5 alone; "
          "docs/mecom.md)").Min(0).Max(1));
    a("feedforward_zmp_budget", feedforward_zmp_budget,
      Doc("the feed-forward speeds the body up no harder than would move the ZMP this far "
          "(linear inverted pendulum: acceleration / ω²), however fast the estimate changes [m]").Greater(0));
    a("feedforward_braking_budget", feedforward_braking_budget,
      Doc("the feed-forward slows down no harder than would move the ZMP this far; braking a body that "
          "moves away from the load moves the ZMP away from the load too, back toward its reference [m]").Greater(0));
    a("feedforward_time_constant", feedforward_time_constant,
      Doc("the feed-forward moves no faster than what is pending over this time, so that the small "
          "changes of a noisy estimate do not shake the body [s]").Greater(0));
    a("resolver", resolver, Doc("MECoM (eq. 3–4) or the whole-body pseudo-inverse baseline").OneOf({"mecom", "whole_body"}));
    a("support_leg", support_leg, Doc("the base section of the MECoM resolution (a leg section)"));
    a("cartesian_arms", cartesian_arms,
      Doc("arm sections that hold their hand still in the world (embedded Cartesian motion); the "
          "others hold their joints"));
    a("start_time", start_time, Doc("the controller holds the posture until then [s]").Min(0));
    a("reference_window", reference_window,
      Doc("the CoM and ZMP references are the means over the last this long before start_time [s]").Greater(0));
    a.Check(reference_window <= start_time || start_time == 0, "reference_window", "at most start_time");
    a("damping", damping, Doc("damping λ of the damped least-squares solves").Greater(0));
    a("max_joint_speed", max_joint_speed, Doc("joint speed limit; faster commands are scaled down [rad/s]").Greater(0));
    a("reference", reference,
      Doc("fixed: the references never change (the paper); shift: the previous approach, the "
          "measured ZMP deviation slowly shifts the CoM reference").OneOf({"fixed", "shift"}));
    a("k_shift", k_shift, Doc("rate of the reference shift [1/s]").Min(0));
  }
};

// Twist transform from the pelvis to a point r away: [v; ω] at the point = X·[v_o; ω_o].
Matrix6d TwistTransform(const Eigen::Vector3d& r) {
  Matrix6d X = Matrix6d::Identity();
  X.topRightCorner<3, 3>() = -Skew(r);
  return X;
}

// The control tick allocates nothing once a run's state exists: every matrix the resolvers need
// is preallocated in ComZmpController::State, products are assigned with noalias() and
// decompositions compute() into storage sized up front. Each step below is written so that Eigen
// evaluates it exactly as the plain expression it replaces would (same kernels, same temporary
// types, same order of operations), so results are bit-for-bit those of the allocating code:
// where Eigen would have made a temporary, the temporary is named and kept in the state.

// Storage of a damped least-squares solve or pseudo-inverse for an A of fixed dimensions.
struct DampedWork {
  DampedWork(Eigen::Index rows, Eigen::Index cols)
      : normal(rows, rows), llt(rows), inverse(rows, rows), pinv(cols, rows) {}
  Eigen::MatrixXd normal;          // AAᵀ + λ²I (or AᵀA + λ²I for a solve)
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::MatrixXd inverse;         // (AAᵀ + λ²I)⁻¹
  Eigen::MatrixXd pinv;            // A⁺
};

// x = (AᵀA + λ²I)⁻¹ Aᵀ b for the 6 × 6 system of eq. 4 (work: 6 × 6).
void DampedSolve(const Matrix6d& A, const Vector6d& b, double lambda, DampedWork* work, Eigen::VectorXd* x) {
  work->normal.noalias() = A.transpose() * A;
  work->normal.diagonal().array() += lambda * lambda;
  work->llt.compute(work->normal);
  *x = work->llt.solve(A.transpose() * b);
}

// A⁺ = Aᵀ(AAᵀ + λ²I)⁻¹ for a wide A, into work->pinv.
void DampedPseudoInverse(const Eigen::MatrixXd& A, double lambda, DampedWork* work) {
  work->normal.noalias() = A * A.transpose();
  work->normal.diagonal().array() += lambda * lambda;
  work->llt.compute(work->normal);
  work->inverse = work->llt.solve(Eigen::MatrixXd::Identity(A.rows(), A.rows()));
  work->pinv.noalias() = A.transpose() * work->inverse;
}

// The type Eigen evaluates −J⁺·X into when it is the left factor of a product (kept so that the
// product after it runs the same fixed-inner-size kernel as the single expression −J⁺·X·B did).
using PinvTimesTwist = Eigen::Matrix<double, Eigen::Dynamic, 6>;
static_assert(std::is_same_v<PinvTimesTwist,
                             Eigen::internal::plain_object_eval<decltype(-std::declval<const Eigen::MatrixXd&>() *
                                                                         std::declval<const Matrix6d&>())>::type>,
              "the temporary Eigen would evaluate -J+ X into");

// Work space of one section with an embedded Cartesian motion (m joints): J_i, J_i⁺, D_i, k_i
// and the CoM terms of eq. 4.
struct CartesianWork {
  CartesianWork(int section, Eigen::Index m)
      : section(section), Ji(6, m), pinv(6, m), neg_pinv(m, 6), pinv_twist(m, 6), D(m, 6), k(m), posture(m),
        projector(m, m), JGi(3, m), JGi_D(3, 6), JGi_k(3), qi(m) {}
  int section;
  Eigen::MatrixXd Ji;
  DampedWork pinv;
  Eigen::MatrixXd neg_pinv;    // −J_i⁺
  PinvTimesTwist pinv_twist;   // −J_i⁺·X_i
  Eigen::MatrixXd D;           // D_i = −J_i⁺·X_i·B
  Eigen::VectorXd k, posture;  // k_i and the posture velocity it projects
  Eigen::MatrixXd projector;   // I − J_i⁺·J_i
  Eigen::MatrixXd JGi, JGi_D;  // J_G,i and J_G,i·D_i
  Eigen::VectorXd JGi_k;       // J_G,i·k_i
  Eigen::VectorXd qi;          // q̇_i
};

struct Section {
  std::string name, kind;
  std::vector<int> joints;  // actuated indices
  int end_link = -1;
  bool cartesian = false;
};

class ComZmpController final : public BalanceController {
 public:
  using Config = ComZmpConfig;

  // A payload hand, named by its wrist sensor.
  struct Hand {
    std::string name;  // its wrist sensor
    int link = -1;     // the sensor's link, which the held object rides on
    Pose sensor_in_link;
  };

  ComZmpController(const Config& config, const BuildContext& context)
      : config_(config), info_(*context.plant) {
    if (context.robot_model == nullptr) {
      throw InputError("controller com_zmp needs a plant with a robot model (e.g. simbody_humanoid)");
    }
    robot_ = context.robot_model;
    model_ = std::make_unique<KinematicModel>(robot_->robot);
    const RobotDescription& robot = robot_->robot;
    const ModelDescription& desc = robot_->description;
    for (const auto& s : desc.sections) {
      Section section;
      section.name = s.name;
      section.kind = s.kind;
      section.end_link = s.end_link.empty() ? -1 : robot.FindLink(s.end_link);
      for (const auto& j : s.joints) section.joints.push_back(robot.FindActuated(j));
      section.cartesian = std::find(config.cartesian_arms.begin(), config.cartesian_arms.end(), s.name) !=
                          config.cartesian_arms.end();
      if (section.cartesian && s.kind != "arm") {
        const auto at = std::find(config.cartesian_arms.begin(), config.cartesian_arms.end(), s.name);
        context.Fail("cartesian_arms[" + std::to_string(at - config.cartesian_arms.begin()) + "]", "an arm section",
                     "'" + s.name + "', a " + s.kind + " section");
      }
      sections_.push_back(section);
    }
    for (std::size_t i = 0; i < config.cartesian_arms.size(); ++i) {
      if (FindSection(config.cartesian_arms[i]) < 0) {
        context.Fail("cartesian_arms[" + std::to_string(i) + "]", "a section of the model",
                     "'" + config.cartesian_arms[i] + "'");
      }
    }
    base_ = FindSection(config.support_leg);
    if (base_ < 0 || sections_[base_].kind != "leg") {
      context.Fail("support_leg", "a leg section of the model", "'" + config.support_leg + "'");
    }
    for (std::size_t i = 0; i < sections_.size(); ++i) {
      if (sections_[i].kind == "leg" && static_cast<int>(i) != base_) other_leg_ = static_cast<int>(i);
    }
    if (other_leg_ < 0) throw InputError("controller com_zmp: the model has no second leg section");
    for (const Section* leg : {&sections_[base_], &sections_[other_leg_]}) {
      if (leg->joints.size() != 6 || leg->end_link < 0) {
        throw InputError("controller com_zmp: leg section '" + leg->name + "' needs 6 joints and an end link");
      }
    }
    root_ = robot.root_link;
    // Each held object rides on its hand's sensor link (the hands in the plant's wrist order).
    for (const auto& name : info_.wrist_sensors) {
      Hand hand;
      hand.name = name;
      for (const auto& s : desc.sensors) {
        if (s.name == name) {
          hand.link = robot.FindLink(s.link);
          hand.sensor_in_link = Pose::FromXyzRpy(s.position, s.rpy);
        }
      }
      if (hand.link < 0) throw InputError("controller com_zmp: the model has no sensor named '" + name + "'");
      hands_.push_back(hand);
    }
    // The sections with an embedded Cartesian motion, in section order (the order eq. 4 sums them).
    for (std::size_t i = 0; i < sections_.size(); ++i) {
      if (static_cast<int>(i) == base_) continue;
      if (static_cast<int>(i) == other_leg_ || sections_[i].cartesian) cartesian_.push_back(static_cast<int>(i));
    }
    resolve_ = config.resolver == "mecom" ? &ComZmpController::ResolveMecom : &ComZmpController::ResolveWholeBody;
    lower_.resize(model_->num_joints());
    upper_.resize(model_->num_joints());
    for (int j = 0; j < model_->num_joints(); ++j) {
      lower_[j] = robot.joints[robot.actuated[j]].lower;
      upper_[j] = robot.joints[robot.actuated[j]].upper;
    }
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
    explicit State(const KinematicModel& model)
        : data(model),
          point_jacobian(6, model.num_joints()),
          resolved(model.num_joints()),
          JG1(3, 6), JGM(3, 6), base_solve(6, 6), qd1(6),
          A(18, 6 + model.num_joints()), b(18), whole_body(18, 6 + model.num_joints()),
          posture(6 + model.num_joints()), A_posture(18), x(6 + model.num_joints()) {}
    KinematicData data;  // world kinematics at the host's base estimate
    Eigen::VectorXd q0, q_cmd, qd;
    // Resolver work space (allocated once, see DampedWork).
    Matrix6Xd point_jacobian;
    Eigen::VectorXd resolved;  // the resolver's joint velocities, before limits
    Eigen::MatrixXd JG1, JGM;  // MECoM: the base section's CoM columns and J_G,M
    std::vector<CartesianWork> cartesian;
    DampedWork base_solve;
    Eigen::VectorXd qd1;
    Eigen::MatrixXd A;         // whole body: constraints and tasks over [ẋ_o; q̇]
    Eigen::VectorXd b;
    DampedWork whole_body;
    Eigen::VectorXd posture, A_posture, x;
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
    int saturated = 0;
    double last_time = 0.0;
    std::vector<HandState> hands;  // one per payload hand, the plant's wrist order
    std::vector<PointMass> extra;
  };

  std::unique_ptr<ComponentState> AllocateState(const RunContext&) const override {
    auto state = std::make_unique<State>(*model_);
    state->q0 = info_.initial_q;
    state->q_cmd = info_.initial_q;
    state->qd = Eigen::VectorXd::Zero(info_.initial_q.size());
    for (int i : cartesian_) state->cartesian.emplace_back(i, static_cast<Eigen::Index>(sections_[i].joints.size()));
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
    }

    // Eq. 5, horizontally, errors desired − actual; the CoM height is held.
    Eigen::Vector2d com_ref = st.com_ref.head<2>();
    if (config_.reference == "shift") {
      // The previous approach: the reference CoM is moved away from the ZMP deviation for as
      // long as there is one (integral action), until the measured ZMP is back at its reference.
      // It converges for K_G > K_z, with time constant (K_G − K_z)/(k_shift·K_G) (docs/mecom.md).
      st.shift += dt * config_.k_shift * ((s.zmp.valid ? s.zmp.position : st.zmp_ref) - st.zmp_ref);
      com_ref -= st.shift;
    }
    const Eigen::Vector2d zmp = s.zmp.valid ? s.zmp.position : st.zmp_ref;
    Eigen::Vector3d com_velocity;
    com_velocity.head<2>() = config_.k_com * (com_ref - st.com.head<2>()) - config_.k_zmp * (st.zmp_ref - zmp);
    com_velocity.z() = config_.k_height * (st.com_ref.z() - st.com.z());
    // The feed-forward of estimate changes: the body takes back what is pending as fast as the
    // ZMP budgets allow, braking so as to arrive at rest, and eq. 5 corrects the rest. Speeding
    // up away from the load pushes the ZMP toward it, on top of the load itself, so that is held
    // to the tight budget; braking pulls the ZMP back, so it may be harder, which lets the body
    // run faster for the same distance (docs/mecom.md, "Choosing the gains").
    if (dt > 0) {
      // ω² = g / CoM height above the support foot.
      const double foot_z = st.data.pose[sections_[base_].end_link].translation.z();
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
    const Eigen::Matrix3d R = st.data.pose[root_].rotation;
    const Eigen::AngleAxisd error(st.base_rotation0 * R.transpose());
    const Eigen::Vector3d omega = config_.k_orientation * error.angle() * error.axis();

    (this->*resolve_)(st, com_velocity, omega);
    const Eigen::VectorXd& qd = st.resolved;
    // Speed limit (scaled as a whole, so the motion keeps its direction), then joint limits.
    const double fastest = qd.cwiseAbs().maxCoeff();
    const double scale = fastest > config_.max_joint_speed ? config_.max_joint_speed / fastest : 1.0;
    st.qd = scale * qd;
    st.saturated = scale < 1.0 ? 1 : 0;
    for (int j = 0; j < st.q_cmd.size(); ++j) {
      const double next = st.q_cmd[j] + dt * st.qd[j];
      const double clamped = std::clamp(next, lower_[j], upper_[j]);
      if (clamped != next) {
        ++st.saturated;
        st.qd[j] = 0.0;
      }
      st.q_cmd[j] = clamped;
    }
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
    const Eigen::Vector2d shift = config_.reference == "shift" ? st.shift : Eigen::Vector2d::Zero();
    row->insert(row->end(), {st.com.x(), st.com.y(), st.com.z(), st.com_ref.x() - shift.x(),
                             st.com_ref.y() - shift.y(), st.zmp_ref.x(), st.zmp_ref.y(),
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

  int FindSection(const std::string& name) const {
    for (std::size_t i = 0; i < sections_.size(); ++i) {
      if (sections_[i].name == name) return static_cast<int>(i);
    }
    return -1;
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
    if (config_.augmentation && config_.augmentation_feedforward > 0) {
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

  // MECoM (eq. 3–4): the support leg fixes the pelvis motion, the other foot and any Cartesian arm
  // embed their motions, joint sections hold; solve for the support leg, then the rest. Writes
  // st.resolved.
  void ResolveMecom(State& st, const Eigen::Vector3d& com_velocity, const Eigen::Vector3d& omega) const {
    const KinematicData& d = st.data;
    const Eigen::Vector3d p_o = d.pose[root_].translation;
    Matrix6Xd& J = st.point_jacobian;
    // J_i: the section's columns of the end frame's point Jacobian; J_G,i: its CoM columns.
    auto section_jacobian = [&](const Section& sec, auto* Ji) {
      CalcPointJacobian(*model_, d, sec.end_link, Eigen::Vector3d::Zero(), &J);
      for (std::size_t k = 0; k < sec.joints.size(); ++k) Ji->col(k) = J.col(sec.joints[k]);
    };
    auto com_columns = [&](const Section& sec, Eigen::MatrixXd* JG) {
      for (std::size_t k = 0; k < sec.joints.size(); ++k) JG->col(k) = d.com_jacobian.col(sec.joints[k]);
    };

    const Section& leg1 = sections_[base_];
    Matrix6d J1;
    section_jacobian(leg1, &J1);
    const Matrix6d X1 = TwistTransform(d.pose[leg1.end_link].translation - p_o);
    // Support foot still: X1·ẋ_o + J1·q̇1 = 0  →  ẋ_o = B·q̇1.
    const Matrix6d B = -X1.inverse() * J1;

    com_columns(leg1, &st.JG1);
    st.JGM = d.com_base_jacobian * B + st.JG1;
    Eigen::Vector3d known = Eigen::Vector3d::Zero();
    // Embedded Cartesian motions: q̇_i = J_i⁺(ẋ_di − X_i·B·q̇1) (+ a posture task in J_i's null
    // space) = D_i·q̇1 + k_i. A held joint section adds nothing: q̇_di = 0.
    for (CartesianWork& w : st.cartesian) {
      const Section& sec = sections_[w.section];
      section_jacobian(sec, &w.Ji);
      const Matrix6d Xi = TwistTransform(d.pose[sec.end_link].translation - p_o);
      DampedPseudoInverse(w.Ji, config_.damping, &w.pinv);
      const Eigen::MatrixXd& Ji_pinv = w.pinv.pinv;
      // Eigen evaluates the negated factor into a matrix of its own before the lazy product.
      w.neg_pinv = -Ji_pinv;
      w.pinv_twist.noalias() = w.neg_pinv * Xi;
      w.D.noalias() = w.pinv_twist * B;
      w.k.setZero();
      if (sec.joints.size() > 6) {
        for (std::size_t m = 0; m < sec.joints.size(); ++m) {
          w.posture[m] = config_.k_posture * (st.q0[sec.joints[m]] - st.q_cmd[sec.joints[m]]);
        }
        w.projector = Eigen::MatrixXd::Identity(w.Ji.cols(), w.Ji.cols());
        w.projector.noalias() -= Ji_pinv * w.Ji;
        w.k.noalias() = w.projector * w.posture;
      }
      com_columns(sec, &w.JGi);
      w.JGi_D.noalias() = w.JGi * w.D;
      st.JGM += w.JGi_D;
      w.JGi_k.noalias() = w.JGi * w.k;
      known += w.JGi_k;
    }
    Matrix6d A;
    A.topRows<3>() = st.JGM;
    A.bottomRows<3>() = B.bottomRows<3>();  // ω_o = [0 I]·B·q̇1
    Vector6d b;
    b.head<3>() = com_velocity - known;
    b.tail<3>() = omega;
    DampedSolve(A, b, config_.damping, &st.base_solve, &st.qd1);
    const Eigen::VectorXd& qd1 = st.qd1;

    Eigen::VectorXd& qd = st.resolved;
    qd.setZero();
    for (std::size_t k = 0; k < leg1.joints.size(); ++k) qd[leg1.joints[k]] = qd1[k];
    for (CartesianWork& w : st.cartesian) {
      const Section& sec = sections_[w.section];
      w.qi.noalias() = w.D * qd1;
      w.qi += w.k;
      for (std::size_t k = 0; k < sec.joints.size(); ++k) qd[sec.joints[k]] = w.qi[k];
    }
  }

  // The baseline: one damped pseudo-inverse over the pelvis twist and every joint, the feet held
  // still, the CoM velocity and the pelvis orientation as the task, the posture in its null space.
  // Writes st.resolved.
  void ResolveWholeBody(State& st, const Eigen::Vector3d& com_velocity, const Eigen::Vector3d& omega) const {
    const KinematicData& d = st.data;
    const int n = model_->num_joints();
    const Eigen::Vector3d p_o = d.pose[root_].translation;
    Eigen::MatrixXd& A = st.A;
    Eigen::VectorXd& b = st.b;
    A.setZero();
    b.setZero();
    Matrix6Xd& J = st.point_jacobian;
    int row = 0;
    for (int leg : {base_, other_leg_}) {
      const int foot = sections_[leg].end_link;
      CalcPointJacobian(*model_, d, foot, Eigen::Vector3d::Zero(), &J);
      A.block<6, 6>(row, 0) = TwistTransform(d.pose[foot].translation - p_o);
      A.block(row, 6, 6, n) = J;
      row += 6;
    }
    A.block<3, 6>(row, 0) = d.com_base_jacobian;
    A.block(row, 6, 3, n) = d.com_jacobian;
    b.segment<3>(row) = com_velocity;
    row += 3;
    A.block<3, 3>(row, 3) = Eigen::Matrix3d::Identity();
    b.segment<3>(row) = omega;
    DampedPseudoInverse(A, config_.damping, &st.whole_body);
    const Eigen::MatrixXd& A_pinv = st.whole_body.pinv;
    st.posture.setZero();
    st.posture.tail(n) = config_.k_posture * (st.q0 - st.q_cmd);
    // x = A⁺b + posture − A⁺(A·posture), in the order Eigen evaluates that expression.
    st.x.noalias() = A_pinv * b;
    st.x += st.posture;
    st.A_posture.noalias() = A * st.posture;
    st.x.noalias() -= A_pinv * st.A_posture;
    st.resolved = st.x.tail(n);
  }

  Config config_;
  PlantInfo info_;
  const RobotModel* robot_ = nullptr;
  std::unique_ptr<KinematicModel> model_;
  std::vector<Section> sections_;
  std::vector<int> cartesian_;  // sections with an embedded Cartesian motion (the other leg, Cartesian arms)
  int base_ = -1, other_leg_ = -1, root_ = -1;
  std::vector<Hand> hands_;  // the plant's wrist sensors, in order
  Eigen::VectorXd lower_, upper_;
  // The resolver, chosen once by config.resolver: it turns the CoM velocity and the pelvis
  // angular velocity into joint velocities (st.resolved), in the state's work space.
  using Resolve = void (ComZmpController::*)(State&, const Eigen::Vector3d&, const Eigen::Vector3d&) const;
  Resolve resolve_ = nullptr;
};

COUNTERPOISE_REGISTER_CONTROLLER(ComZmpController, "com_zmp",
                                 "CoM-ZMP control (eq. 5) resolved by MECoM (eq. 3-4) or a whole-body "
                                 "pseudo-inverse, with optional mass augmentation (eq. 8-9)");

}  // namespace
}  // namespace counterpoise
