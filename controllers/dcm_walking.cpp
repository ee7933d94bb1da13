// `dcm_walking`: walking by the DCM law of `dcm_stabilizer` (controllers/dcm_law.h) with
// references that move. A walking pattern (core/model/walking_pattern.h) is planned once, for the
// nominal robot, from the initial stance; the stabiliser regulates the model CoM, augmented with
// the held objects when `augmentation` is on, onto the pattern's DCM:
//
//   e = ξ − ξ_d(t),  z_d = p_d(t) + (1 + k_ξ/ω) e + (k_i/ω) ∫e,  Δ̇ = k_Δ (z − z_d),
//   u̇ = ω² (c − z_d + Δ)
//
// which, tracking exactly (e = Δ = 0), is the pattern's own pendulum c̈_d = ω²(c_d − p_d). The
// gains are those of dcm_stabilizer (docs/dcm.md). Walking, Δ is off by default (zmp_feedback):
// the measured ZMP swings with every step, and Δ, following it a quarter period late, amplified
// the swings. The multibody correction (MultibodyOffsets, below) shifts the pendulum's references
// by the ZMP offset the whole-body motion adds. The MECoM resolution takes the support leg as
// its base section and the swing leg as an embedded Cartesian motion (Choi, Kim, Oh, You, T-RO
// 2007): one resolver per support leg, chosen at each phase. The base switches to a foot when it
// lands. docs/walking.md.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "controllers/body_resolver.h"
#include "controllers/dcm_law.h"
#include "core/framework/registry.h"
#include "core/model/kinematics.h"
#include "core/model/model_description.h"
#include "core/model/walking_pattern.h"

namespace counterpoise {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct DcmWalkingConfig {
  bool augmentation = true;
  std::string resolver = "mecom";
  std::vector<std::string> cartesian_arms;
  double start_time = 1.0;
  double reference_window = 0.5;
  double damping = 1e-3;
  double max_joint_speed = 3.0;
  double k_height = 2.0;
  double k_orientation = 5.0;
  double k_posture = 1.0;
  double k_foot = 20.0;
  bool deflection_compensation = true;
  std::string multibody_correction = "pendulum_and_deflection";
  bool zmp_feedback = false;
  WalkingPlanConfig walk;

  template <class A>
  void Visit(A& a) {
    a("augmentation", augmentation, Doc("add the estimated object to the model CoM (eq. 8–9)"));
    a("resolver", resolver, Doc("MECoM (eq. 3–4) or the whole-body pseudo-inverse baseline").OneOf({"mecom", "whole_body"}));
    a("cartesian_arms", cartesian_arms,
      Doc("arm sections that hold their hand still in the world (embedded Cartesian motion); the "
          "others hold their joints"));
    a("start_time", start_time, Doc("the controller holds the posture until then, and the pattern starts [s]").Min(0));
    a("reference_window", reference_window,
      Doc("the model CoM's offset from the measured ZMP is their means over the last this long before "
          "start_time [s]").Greater(0));
    a.Check(reference_window <= start_time || start_time == 0, "reference_window", "at most start_time");
    a("damping", damping, Doc("damping λ of the damped least-squares solves").Greater(0));
    a("max_joint_speed", max_joint_speed, Doc("joint speed limit; faster commands are scaled down [rad/s]").Greater(0));
    a("k_height", k_height, Doc("gain holding the CoM height [1/s]").Min(0));
    a("k_orientation", k_orientation, Doc("gain holding the pelvis orientation, which turns with the feet [1/s]").Min(0));
    a("k_posture", k_posture, Doc("gain of the posture task in null spaces [1/s]").Min(0));
    a("k_foot", k_foot, Doc("gain pulling the swing foot onto its reference [1/s]").Min(0));
    a("deflection_compensation", deflection_compensation,
      Doc("add to each leg joint's command the deflection its servo stiffness gives under the planned "
          "floor reaction, so the legs reach the resolved posture under load (docs/walking.md)"));
    a("multibody_correction", multibody_correction,
      Doc("correct the pendulum's ZMP, DCM and CoM references by the ZMP offset that the nominal "
          "robot's whole-body motion along the pattern adds to its pendulum's, predicted once before "
          "the run; with _and_deflection the deflection compensation also takes the floor reaction "
          "at the ZMP so predicted (docs/walking.md)")
          .OneOf({"none", "pendulum", "pendulum_and_deflection"}));
    a("zmp_feedback", zmp_feedback,
      Doc("integrate the measured ZMP's deviation from the desired one into the pendulum (the law's Δ, "
          "docs/dcm.md); off for walking, where Δ follows the swing's periodic ZMP excursions a quarter "
          "period late and so amplifies them (docs/walking.md)"));
    a("walk", walk, Doc("the footstep plan and its timing (docs/walking.md)"));
  }
};

double MeanHeading(double a, double b) { return std::atan2(std::sin(a) + std::sin(b), std::cos(a) + std::cos(b)); }

// The foot of one side: its link, its leg section and its sole centre in the link frame.
struct SideFoot {
  int link = -1;
  int index = -1;  // in the model description's feet, as the plant's ground truth numbers them
  std::string leg;
  Eigen::Vector3d sole_centre = Eigen::Vector3d::Zero();
  std::vector<int> joints;  // the leg's actuated joints
};

// The multibody correction (docs/walking.md). The pattern's pendulum has all the mass at the CoM;
// the robot's ZMP differs from the pendulum's ZMP c − c̈/ω² by what its limbs' motion about the
// CoM adds, mostly the swing leg's. For the nominal robot moving along the pattern the offset δp
// is known before the run: the controller's own resolution is rolled out on its kinematic model
// (the robot moving exactly as commanded), and the point-mass ZMP of that motion, minus the
// pendulum ZMP of its CoM, is δp(t). The pendulum is then asked for the ZMP p_d − δp, so that the
// robot's lands on p_d; its DCM and CoM references follow from the pendulum with that ZMP:
// ξ̇ = ω(ξ − p_d + δp) gives ξ_d + η with η̇ = ω(η + δp), solved backward from η = 0 after the
// pattern's end, and ċ = ω(ξ − c) gives c_d + γ with γ̇ = ω(η − γ), forward from γ = 0.
struct MultibodyOffsets {
  struct Sample {
    Eigen::Vector2d zmp = Eigen::Vector2d::Zero();  // δp
    Eigen::Vector2d dcm = Eigen::Vector2d::Zero();  // η
    Eigen::Vector2d com = Eigen::Vector2d::Zero();  // γ
  };
  double step = 0.0;  // sampling interval [s]
  std::vector<Sample> samples;  // at t = k·step of the pattern's time

  /// Linear between samples; zero before the pattern and after its end.
  Sample At(double t) const {
    Sample out;
    if (samples.size() < 2 || t <= 0.0) return out;
    const double u = t / step;
    const std::size_t k = static_cast<std::size_t>(u);
    if (k + 1 >= samples.size()) return out;
    const double a = u - static_cast<double>(k);
    const Sample &s0 = samples[k], &s1 = samples[k + 1];
    out.zmp = (1 - a) * s0.zmp + a * s1.zmp;
    out.dcm = (1 - a) * s0.dcm + a * s1.dcm;
    out.com = (1 - a) * s0.com + a * s1.com;
    return out;
  }
};

class DcmWalking final : public BalanceController {
 public:
  using Config = DcmWalkingConfig;

  DcmWalking(const Config& config, const BuildContext& context) : config_(config), info_(*context.plant) {
    if (context.robot_model == nullptr) {
      throw InputError("controller dcm_walking needs a plant with a robot model (e.g. simbody_humanoid)");
    }
    robot_ = context.robot_model;
    model_ = std::make_unique<KinematicModel>(robot_->robot);
    const ModelDescription& description = robot_->description;
    for (FootSide side : {FootSide::kLeft, FootSide::kRight}) {
      SideFoot& foot = feet_[static_cast<int>(side)];
      for (std::size_t i = 0; i < description.feet.size(); ++i) {
        const FootDescription& f = description.feet[i];
        if (f.name != FootName(side)) continue;
        foot.index = static_cast<int>(i);
        foot.link = robot_->robot.FindLink(f.link);
        for (const Eigen::Vector3d& p : f.sole_points) foot.sole_centre += p / static_cast<double>(f.sole_points.size());
        for (const SectionDescription& s : description.sections) {
          if (s.kind == "leg" && s.end_link == f.link) foot.leg = s.name;
        }
      }
      if (foot.link < 0 || foot.leg.empty()) {
        throw InputError(context.key + ": dcm_walking needs a foot named '" + FootName(side) +
                         "' in the model description, with a leg section ending at its link");
      }
      BodyResolverOptions options{config.resolver, foot.leg, config.cartesian_arms, config.damping, config.k_posture};
      resolvers_[static_cast<int>(side)] = std::make_unique<BodyResolver>(*robot_, *model_, options, context);
    }
    hands_ = FindPayloadHands(*robot_, info_.wrist_sensors, "dcm_walking");
    ActuatedJointLimits(robot_->robot, &lower_, &upper_);
    deflection_offset_ = config.multibody_correction == "pendulum_and_deflection";
    const RobotDescription& urdf = robot_->robot;
    stiffness_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(urdf.actuated.size()));
    for (std::size_t j = 0; j < urdf.actuated.size(); ++j) {
      const ServoGains* gains = FindServoGains(description, urdf.joints[urdf.actuated[j]].name);
      if (gains != nullptr) stiffness_[static_cast<Eigen::Index>(j)] = gains->kp;
    }
    for (int side = 0; side < 2; ++side) {
      for (const SectionDescription& s : description.sections) {
        if (s.name != feet_[side].leg) continue;
        for (const std::string& j : s.joints) feet_[side].joints.push_back(urdf.FindActuated(j));
      }
    }
  }

  struct State : ComponentState {
    explicit State(const KinematicModel& model) : data(model) {}
    KinematicData data;
    std::array<BodyResolver::WorkPtr, 2> work;
    Eigen::Matrix<double, 6, Eigen::Dynamic> foot_jacobian;
    Eigen::VectorXd q_out;  // the commands sent: q_cmd plus the deflection compensation
    std::optional<WalkingPattern> pattern;
    Eigen::VectorXd q0, q_cmd, qd;
    std::vector<PayloadEstimate> held;
    std::vector<PointMass> extra;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    bool ticked = false, started = false;
    double last_time = 0.0;
    Eigen::Matrix3d base_rotation0 = Eigen::Matrix3d::Identity();
    std::array<Eigen::Matrix3d, 2> foot_rotation0;
    std::array<Eigen::Vector2d, 2> sole_centre0;  // where the pattern starts the feet, by FootSide
    StandingWindow window;
    double com_height = 0.0;
    double heading0 = 0.0;  // the feet's mean heading at the start
    Eigen::Vector2d model_offset = Eigen::Vector2d::Zero();  // measured ZMP − model CoM, standing
    DcmLaw law;
    WalkingReference reference;
    int support = 0;
    double swing_error = 0.0;
    int saturated = 0;
    double nominal_com_z = 0.0;  // the CoM height without the held objects (UpdateModel)
    Vector6d base_twist = Vector6d::Zero();  // the root's, with the last q̇ (Track)
    MultibodyOffsets offsets;  // empty with multibody_correction none
    MultibodyOffsets::Sample offset;  // this tick's
  };

  std::unique_ptr<ComponentState> AllocateState(const RunContext&) const override {
    auto state = std::make_unique<State>(*model_);
    for (int side = 0; side < 2; ++side) state->work[side] = resolvers_[side]->AllocateWork();
    state->q0 = info_.initial_q;
    state->q_cmd = info_.initial_q;
    state->qd = Eigen::VectorXd::Zero(info_.initial_q.size());
    state->q_out = info_.initial_q;
    state->foot_jacobian.resize(6, model_->num_joints());
    state->held.resize(hands_.size());
    state->extra.reserve(hands_.size());
    // The pattern, for the nominal robot in its initial posture standing on the floor.
    UpdateKinematics(*model_, info_.initial_q, CalcStandingRootPose(*robot_, info_.initial_q), &state->data);
    UpdateCenterOfMass(*model_, {}, &state->data);
    Stance stance;
    for (int side = 0; side < 2; ++side) {
      const Pose& foot = state->data.pose[feet_[side].link];
      stance.sole_centre[side] = foot.translation + foot.rotation * feet_[side].sole_centre;
      stance.yaw[side] = std::atan2(foot.rotation(1, 0), foot.rotation(0, 0));
      state->foot_rotation0[side] = foot.rotation;
      state->sole_centre0[side] = stance.sole_centre[side].head<2>();
    }
    state->heading0 = MeanHeading(stance.yaw[0], stance.yaw[1]);
    state->com_height = state->data.com.z() - 0.5 * (stance.sole_centre[0].z() + stance.sole_centre[1].z());
    state->pattern.emplace(config_.walk, stance, state->com_height, info_.gravity);
    state->support = static_cast<int>(config_.walk.first_swing == "left" ? FootSide::kRight : FootSide::kLeft);
    if (config_.multibody_correction != "none") RollOut(*state);
    return state;
  }

  void Update(const ControllerInput& input, ComponentState& base_state, JointCommand* command) const override {
    State& st = base_state.As<State>();
    const SensorSnapshot& s = input.sensors;
    const double dt = st.ticked ? s.t - st.last_time : 0.0;
    UpdateModel(s, input.payloads, &st);
    st.last_time = s.t;
    if (s.t < config_.start_time) {
      if (s.t >= config_.start_time - config_.reference_window) st.window.Add(st.com, s.zmp);
      st.q_out = st.q_cmd;
      if (config_.deflection_compensation) CompensateDeflection(-1, &st);
      command->q = st.q_out;
      command->qd.setZero();
      return;
    }
    if (!st.started) {
      st.started = true;
      if (st.window.ready()) st.model_offset = st.window.zmp() - st.window.com().head<2>();
    }
    const WalkingPattern& pattern = *st.pattern;
    const WalkingReference& ref = st.reference = pattern.Evaluate(s.t - config_.start_time);

    // The DCM law (header), on the model CoM corrected by its standing offset from the ZMP, with
    // the pendulum's references corrected by the multibody offset (MultibodyOffsets): the
    // measured ZMP, less the offset the motion is predicted to add, is the pendulum's.
    st.offset = st.offsets.At(s.t - config_.start_time);
    // Without zmp_feedback the law has no measured ZMP, and Δ stays zero.
    Zmp pendulum_zmp = s.zmp;
    pendulum_zmp.position -= st.offset.zmp;
    pendulum_zmp.valid = pendulum_zmp.valid && config_.zmp_feedback;
    st.law.Step(pattern.omega(), dt, st.com.head<2>() + st.model_offset, ref.dcm + st.offset.dcm,
                ref.zmp - st.offset.zmp, pendulum_zmp);
    const int swing = Track(ref, st.law.velocity, dt, &st);
    st.q_out = st.q_cmd;
    if (config_.deflection_compensation) CompensateDeflection(swing, &st);
    command->q = st.q_out;
    command->qd = st.qd;
  }

  WalkingPlanInfo WalkingPlan(const ComponentState& base_state) const override {
    const State& st = base_state.As<State>();
    const WalkingPattern& pattern = *st.pattern;
    WalkingPlanInfo plan;
    plan.initial_sole_centre.assign(robot_->description.feet.size(), Eigen::Vector2d::Zero());
    for (int side = 0; side < 2; ++side) plan.initial_sole_centre[feet_[side].index] = st.sole_centre0[side];
    const std::vector<Footstep>& steps = pattern.footsteps();
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const double loaded = k + 1 < steps.size() ? steps[k + 1].lift_off : pattern.duration();
      plan.footsteps.push_back(
          {feet_[static_cast<int>(steps[k].foot)].index, steps[k].position.head<2>(), config_.start_time + loaded});
    }
    return plan;
  }

  bool ComReference(const ComponentState& base_state, Eigen::Vector2d* com) const override {
    const State& st = base_state.As<State>();
    if (!st.started) return false;
    // What the corrected model CoM follows, and with it the true CoM, whose standing offset from
    // the model's the correction takes out (Update).
    *com = st.reference.com + st.offset.com;
    return true;
  }

  std::vector<std::string> TraceColumns() const override {
    return {"com_x",         "com_y",         "com_z",        "augment_mass", "dcm_x",        "dcm_y",
            "dcm_ref_x",     "dcm_ref_y",     "com_ref_x",    "com_ref_y",    "zmp_ref_x",    "zmp_ref_y",
            "zmp_desired_x", "zmp_desired_y", "zmp_offset_x", "zmp_offset_y", "support_foot", "step",
            "swing_error",   "saturated",     "zmp_multibody_x", "zmp_multibody_y"};
  }
  void AppendTrace(const ComponentState& base_state, std::vector<double>* row) const override {
    const State& st = base_state.As<State>();
    double mass = 0.0;
    for (const PointMass& p : st.extra) mass += p.mass;
    const WalkingReference& r = st.reference;
    // The pattern's CoM and DCM are where the corrected model CoM goes: shown in model terms.
    // Both as the stabiliser tracks them, with the multibody correction.
    const Eigen::Vector2d com_ref = r.com + st.offset.com - st.model_offset;
    const Eigen::Vector2d dcm_ref = r.dcm + st.offset.dcm - st.model_offset;
    row->insert(row->end(), {st.com.x(), st.com.y(), st.com.z(), mass, st.law.dcm.x(), st.law.dcm.y(), dcm_ref.x(),
                             dcm_ref.y(), com_ref.x(), com_ref.y(), r.zmp.x(), r.zmp.y(), st.law.zmp_desired.x(),
                             st.law.zmp_desired.y(), st.law.offset.x(), st.law.offset.y(), static_cast<double>(st.support),
                             static_cast<double>(r.step), st.swing_error, static_cast<double>(st.saturated),
                             st.offset.zmp.x(), st.offset.zmp.y()});
  }

 private:
  // Support and swing for `ref`, and one tick of the resolution: the CoM moving horizontally with
  // `com_velocity`, held at its height above the support sole, the pelvis upright and turning with
  // the feet, the swing foot on the pattern. Integrates st->q_cmd; returns the swing foot, or −1.
  int Track(const WalkingReference& ref, const Eigen::Vector2d& com_velocity_xy, double dt, State* st_ptr) const {
    State& st = *st_ptr;
    const WalkingPattern& pattern = *st.pattern;
    // Support and swing: the swing foot in single support, else the foot that landed last.
    int swing = -1;
    if (ref.single_support) {
      swing = static_cast<int>(pattern.footsteps()[ref.step - 1].foot);
      st.support = 1 - swing;
    } else if (ref.step > 0) {
      st.support = static_cast<int>(pattern.footsteps()[ref.step - 1].foot);
    }
    Vector6d twist = Vector6d::Zero();
    st.swing_error = 0.0;
    if (swing >= 0) twist = SwingTwist(st, swing, ref.feet[swing]);

    Eigen::Vector3d com_velocity;
    com_velocity.head<2>() = com_velocity_xy;
    com_velocity.z() = config_.k_height * (st.com_height - (st.nominal_com_z - SupportHeight(st)));
    // The pelvis keeps its initial roll and pitch and turns with the feet's mean heading.
    const double heading = MeanHeading(ref.feet[0].yaw, ref.feet[1].yaw) - st.heading0;
    const Eigen::Matrix3d R_des = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix() * st.base_rotation0;
    const Eigen::Matrix3d R = st.data.pose[resolvers_[st.support]->root_link()].rotation;
    const Eigen::AngleAxisd error(R_des * R.transpose());
    const Eigen::Vector3d omega = config_.k_orientation * error.angle() * error.axis();
    const BodyResolver& resolver = *resolvers_[st.support];
    const BodyResolution& res = resolver.Resolve(st.data, com_velocity, omega, st.q0, st.q_cmd, st.work[st.support].get(),
                         swing >= 0 ? &twist : nullptr);
    const Eigen::VectorXd& qd = res.joint_velocity;
    // The base twist that goes with q̇ once the speed limit has scaled it (RollOut).
    const double fastest = qd.cwiseAbs().maxCoeff();
    st.base_twist = (fastest > config_.max_joint_speed ? config_.max_joint_speed / fastest : 1.0) * res.base_twist;
    st.saturated = IntegrateJointVelocities(qd, config_.max_joint_speed, lower_, upper_, dt, &st.q_cmd, &st.qd);
    return swing;
  }

  // MultibodyOffsets (above) for `st`'s pattern: the nominal robot, from its initial posture,
  // commanded by Track along the pattern's own CoM velocity and posed exactly as commanded, its
  // root moving with the resolution's base twist (which keeps the support foot still). Sampled at
  // 1 ms, the control period of the walking experiments; the link masses' accelerations are central
  // differences of their positions.
  void RollOut(State& target) const {
    const WalkingPattern& pattern = *target.pattern;
    const double h = 1e-3, omega = pattern.omega(), g = info_.gravity;
    State st(*model_);
    for (int side = 0; side < 2; ++side) st.work[side] = resolvers_[side]->AllocateWork();
    st.pattern = target.pattern;
    st.q0 = target.q0;
    st.q_cmd = target.q0;
    st.qd = Eigen::VectorXd::Zero(target.q0.size());
    st.foot_rotation0 = target.foot_rotation0;
    st.com_height = target.com_height;
    st.heading0 = target.heading0;
    st.support = target.support;
    Pose root = CalcStandingRootPose(*robot_, target.q0);
    st.base_rotation0 = root.rotation;
    const std::size_t n = static_cast<std::size_t>(std::ceil(pattern.duration() / h)) + 1;
    const int links = model_->num_links();
    std::array<std::vector<Eigen::Vector3d>, 3> p;  // link CoMs at samples k−1, k, k+1
    for (auto& v : p) v.resize(links);
    MultibodyOffsets& out = target.offsets;
    out.step = h;
    out.samples.assign(n, {});
    const std::vector<PointMass> nominal;  // nothing held
    auto pose = [&](std::vector<Eigen::Vector3d>* points) {
      UpdateKinematics(*model_, st.q_cmd, root, &st.data);
      UpdateCenterOfMass(*model_, nominal, &st.data);
      st.com = st.data.com;
      st.nominal_com_z = st.com.z();
      for (int i = 0; i < links; ++i) (*points)[i] = st.data.pose[i] * model_->link(i).com;
    };
    pose(&p[2]);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      // Advance from sample k (posed, in p[2]) to k + 1, the support foot staying where it is.
      std::rotate(p.begin(), p.begin() + 1, p.end());
      const WalkingReference ref = pattern.Evaluate(static_cast<double>(k) * h);
      Track(ref, ref.com_velocity, h, &st);
      root.translation += h * st.base_twist.head<3>();
      const Eigen::Vector3d w = st.base_twist.tail<3>();
      if (w.norm() > 0) root.rotation = Eigen::AngleAxisd(w.norm() * h, w.normalized()).toRotationMatrix() * root.rotation;
      pose(&p[2]);
      if (k == 0) continue;
      // Sample k from k − 1, k, k + 1: the point masses' ZMP, less the pendulum's of their CoM.
      Eigen::Vector2d moment = Eigen::Vector2d::Zero();
      Eigen::Vector3d com = Eigen::Vector3d::Zero(), com_acc = Eigen::Vector3d::Zero();
      double load = 0.0;
      for (int i = 0; i < links; ++i) {
        const double m = model_->link(i).mass;
        if (m == 0.0) continue;
        const Eigen::Vector3d& x = p[1][i];
        const Eigen::Vector3d a = (p[2][i] - 2.0 * x + p[0][i]) / (h * h);
        moment.x() += m * (x.x() * (a.z() + g) - x.z() * a.x());
        moment.y() += m * (x.y() * (a.z() + g) - x.z() * a.y());
        load += m * (a.z() + g);
        com += m * x;
        com_acc += m * a;
      }
      const double mass = model_->mass();
      com /= mass;
      com_acc /= mass;
      out.samples[k].zmp = moment / load - (com.head<2>() - com_acc.head<2>() / (omega * omega));
    }
    // η backward from zero after the end, γ forward from zero, each exact for δp linear over a
    // sample interval's mean.
    const double decay = std::exp(-omega * h);
    for (std::size_t k = n - 1; k-- > 0;) {
      const Eigen::Vector2d mean = 0.5 * (out.samples[k].zmp + out.samples[k + 1].zmp);
      out.samples[k].dcm = decay * out.samples[k + 1].dcm - (1.0 - decay) * mean;
    }
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const Eigen::Vector2d mean = 0.5 * (out.samples[k].dcm + out.samples[k + 1].dcm);
      out.samples[k + 1].com = decay * out.samples[k].com + (1.0 - decay) * mean;
    }
  }

  // A position servo of stiffness k_p holds its joint τ/k_p short of the command under a load τ.
  // Statics give the leg joints' loads: the joints exert on the floor the reaction's opposite, so
  // τ = −J_footᵀ·W with W the floor's wrench on the foot at the foot link's origin (the legs' own
  // weight left out). W is the planned one: the weight M·g at the desired ZMP on the stance foot in
  // single support, shared in double support by where the desired ZMP lies between the sole
  // centres, each share at its sole centre.
  void CompensateDeflection(int swing, State* st) const {
    // Where the floor is expected to push: the desired ZMP, plus, with pendulum_and_deflection,
    // what the motion is predicted to add to it.
    Eigen::Vector2d zmp = st->law.zmp_desired;
    if (deflection_offset_) zmp += st->offset.zmp;
    const double weight = st->data.mass * info_.gravity;
    std::array<double, 2> share{0.0, 0.0};
    std::array<Eigen::Vector3d, 2> centre;
    for (int side = 0; side < 2; ++side) {
      const Pose& foot = st->data.pose[feet_[side].link];
      centre[side] = foot.translation + foot.rotation * feet_[side].sole_centre;
    }
    if (swing >= 0) {
      share[1 - swing] = 1.0;
    } else {
      const Eigen::Vector2d across = (centre[0] - centre[1]).head<2>();
      const double s = across.dot(zmp - centre[1].head<2>()) / across.squaredNorm();
      share[0] = std::clamp(s, 0.0, 1.0);
      share[1] = 1.0 - share[0];
    }
    for (int side = 0; side < 2; ++side) {
      if (share[side] == 0.0) continue;
      const Pose& foot = st->data.pose[feet_[side].link];
      Eigen::Vector3d point = centre[side];
      if (swing >= 0) point.head<2>() = zmp;
      Eigen::Matrix<double, 6, 1> wrench;
      wrench.head<3>() = share[side] * weight * Eigen::Vector3d::UnitZ();
      wrench.tail<3>() = (point - foot.translation).cross(wrench.head<3>());
      CalcPointJacobian(*model_, st->data, feet_[side].link, Eigen::Vector3d::Zero(), &st->foot_jacobian);
      for (int j : feet_[side].joints) {
        if (stiffness_[j] <= 0) continue;
        const double torque = -st->foot_jacobian.col(j).dot(wrench);
        st->q_out[j] += torque / stiffness_[j];
      }
    }
  }

  // The support foot's sole height: the CoM height is held above it.
  double SupportHeight(const State& st) const {
    const Pose& foot = st.data.pose[feet_[st.support].link];
    return (foot.translation + foot.rotation * feet_[st.support].sole_centre).z();
  }

  // The swing foot's twist at its link origin: the pattern's motion, plus a pull onto the pattern
  // of gain k_foot in position and orientation (the foot keeps its initial roll and pitch).
  Vector6d SwingTwist(State& st, int side, const FootReference& ref) const {
    const Pose& foot = st.data.pose[feet_[side].link];
    const double yaw0 = std::atan2(st.foot_rotation0[side](1, 0), st.foot_rotation0[side](0, 0));
    const Eigen::Matrix3d R_des =
        Eigen::AngleAxisd(ref.yaw - yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix() * st.foot_rotation0[side];
    const Eigen::Vector3d lever = -R_des * feet_[side].sole_centre;  // sole centre to link origin
    const Eigen::Vector3d p_des = ref.position + lever;
    const Eigen::Vector3d w_ref = ref.yaw_rate * Eigen::Vector3d::UnitZ();
    const Eigen::AngleAxisd turn(R_des * foot.rotation.transpose());
    Vector6d twist;
    twist.head<3>() = ref.velocity + w_ref.cross(lever) + config_.k_foot * (p_des - foot.translation);
    twist.tail<3>() = w_ref + config_.k_foot * turn.angle() * turn.axis();
    st.swing_error = (p_des - foot.translation).norm();
    return twist;
  }

  void UpdateModel(const SensorSnapshot& s, const std::vector<PayloadEstimate>& estimates, State* st) const {
    if (!st->ticked) {
      st->ticked = true;
      st->base_rotation0 = s.base.rotation;
    }
    UpdateAugmentedModel(*model_, s, estimates, hands_, config_.augmentation, &st->data, &st->held, &st->extra);
    st->com = st->data.com;
    // The CoM height held is the nominal robot's, the augmented CoM less the held objects, as the
    // pattern's is: a load then changes the balance, not the posture, which would otherwise follow
    // the held object's height, the one component of its CoM a static estimate does not see.
    double moment = st->data.mass * st->com.z(), mass = st->data.mass;
    for (const PointMass& p : st->extra) {
      moment -= p.mass * (st->data.pose[p.link] * p.position).z();
      mass -= p.mass;
    }
    st->nominal_com_z = moment / mass;
  }

  Config config_;
  PlantInfo info_;
  const RobotModel* robot_ = nullptr;
  std::unique_ptr<KinematicModel> model_;
  std::array<SideFoot, 2> feet_;
  std::array<std::unique_ptr<BodyResolver>, 2> resolvers_;
  std::vector<PayloadHand> hands_;
  Eigen::VectorXd lower_, upper_;
  bool deflection_offset_ = false;  // multibody_correction pendulum_and_deflection
  Eigen::VectorXd stiffness_;  // each actuated joint's servo k_p from the model description
};

COUNTERPOISE_REGISTER_CONTROLLER(DcmWalking, "dcm_walking",
                                 "walking by a DCM pattern and the DCM stabiliser, resolved by MECoM with the swing "
                                 "leg as an embedded Cartesian motion, with optional mass augmentation");

}  // namespace
}  // namespace counterpoise
