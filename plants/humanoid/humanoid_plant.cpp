// `simbody_humanoid`: a position-controlled humanoid from a URDF, standing on compliant soles
// that really stick, with 6-axis F/T sensors at wrists and ankles, a pelvis IMU, and payloads
// put into and taken out of the basket at run time — the simulated world of the paper's
// experiment (section IV).
#include <Simbody.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "core/model/model_description.h"
#include "core/framework/registry.h"
#include "core/sensing/sensor_faults.h"
#include "core/framework/sensor_noise.h"
#include "core/model/zmp.h"
#include "core/model/kinematics.h"
#include "plants/humanoid/stiction_contact.h"
#include "plants/humanoid/time_stepper.h"
#include "plants/timed_force.h"

namespace counterpoise {
namespace {

using SimTK::Transform;
using SimTK::Vec3;

// --- Config --------------------------------------------------------------------------------------

struct PayloadEventConfig {
  double time = 0.0;
  std::string name;
  double mass = 0.5;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::string action = "load";
  double duration = 0.5;
  std::string hand;

  template <class A>
  void Visit(A& a) {
    a("time", time, Doc("when the hand starts to put the object in (or lift it out) [s]").Min(0).Required());
    a("name", name, Doc("the object; an unload names an object loaded before").Required());
    a("mass", mass, Doc("[kg]").Greater(0));
    a("position", position, Doc("where it sits, relative to the basket point [m, basket link axes]"));
    a("action", action, Doc("put in or take out").OneOf({"load", "unload"}).Required());
    a("duration", duration,
      Doc("how long its weight takes to pass between the placing hand and the basket; 0: at once [s]").Min(0));
    a("hand", hand, Doc("the payload hand it goes into, by wrist sensor (empty: the first of hands)"));
  }
};

// Empty when the schedule is consistent, else what is wrong with it.
std::string CheckSchedule(const std::vector<PayloadEventConfig>& events) {
  std::map<std::string, double> held_since;  // name -> end of its load
  double last = -1.0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto& e = events[i];
    const std::string where = "event " + std::to_string(i) + " ('" + e.name + "')";
    if (e.time < last) return "events in time order, but " + where + " comes before the one above it";
    last = e.time;
    const bool held = held_since.count(e.name) > 0;
    if (e.action == "load" && held) return "each object loaded once before it is unloaded; " + where + " is already held";
    if (e.action == "unload" && !held) return "an unload of an object that is held; " + where + " is not";
    if (e.action == "unload" && e.time < held_since[e.name]) {
      return "an unload after its load has finished; " + where + " starts before that";
    }
    if (e.action == "load") held_since[e.name] = e.time + e.duration;
    else held_since.erase(e.name);
  }
  return {};
}

struct PushConfig {
  double start = 0.0;
  double duration = 0.0;
  double ramp = 0.0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();

  template <class A>
  void Visit(A& a) {
    a("start", start, Doc("when the push on the pelvis begins [s]").Min(0));
    a("duration", duration, Doc("how long it lasts [s]").Min(0));
    a("ramp", ramp, Doc("time the force takes to grow to full strength, smoothly; 0: a step [s]").Min(0));
    a("force", force, Doc("force at the pelvis origin, world axes [N]"));
  }
};

struct HumanoidNoiseConfig {
  NoiseConfig ft_force, ft_torque, encoder, encoder_velocity, gyro, accelerometer;

  template <class A>
  void Visit(A& a) {
    a("ft_force", ft_force, Doc("every F/T sensor's force axes [N]"));
    a("ft_torque", ft_torque, Doc("every F/T sensor's torque axes [N·m]"));
    a("encoder", encoder, Doc("joint positions [rad]"));
    a("encoder_velocity", encoder_velocity, Doc("joint velocities [rad/s]"));
    a("gyro", gyro, Doc("IMU angular velocity [rad/s]"));
    a("accelerometer", accelerometer, Doc("IMU specific force [m/s²]"));
  }
};

struct FallConfig {
  double outside_time = 0.2;
  double lost_contact_time = 0.2;
  double lift_height = 0.02;
  double pelvis_drop = 0.25;

  template <class A>
  void Visit(A& a) {
    a("outside_time", outside_time,
      Doc("the CoM's ground projection outside the support polygon this long is a fall [s]").Greater(0));
    a("lost_contact_time", lost_contact_time,
      Doc("no sole touching the floor for this long is a fall (one foot lifted is not) [s]").Greater(0));
    a("lift_height", lift_height,
      Doc("a foot whose lowest sole point is higher than this no longer counts in the support polygon [m]").Greater(0));
    a("pelvis_drop", pelvis_drop, Doc("the pelvis this far below its initial height is a fall [m]").Greater(0));
  }
};

// Feet on a hard floor: with E = 1e9 and 1 cm spheres a standing robot sinks well under a
// millimetre (a soft 2e6 floor lets it sink by centimetres and rock on it).
StictionContactConfig HardFloor() {
  StictionContactConfig c;
  c.stiffness = 1e9;
  return c;
}

struct HumanoidConfig {
  std::string model = "mahru";
  std::string integrator = "cvode_bdf";
  std::string command_interpolation = "first_order_hold";
  double accuracy = 1e-4;
  double max_step = 0.0;
  int max_steps = 0;
  double sphere_radius = 0.01;
  StictionContactConfig contact = HardFloor();
  std::vector<ServoGains> servos;
  std::vector<std::string> hands;
  std::vector<PayloadEventConfig> payloads;
  PushConfig push;
  HumanoidNoiseConfig noise;
  SensorFaultsConfig faults;
  FallConfig fall;

  template <class A>
  void Visit(A& a) {
    a("model", model, Doc("a built-in model name (mahru, jvrc1) or a .urdf/.yaml path").NameOrPath());
    a("integrator", integrator,
      Doc("time integrator: SUNDIALS CVODE (BDF, Newton, dense) or one of Simbody's (docs/integrators.md)")
          .OneOf(TimeStepperNames()));
    a("command_interpolation", command_interpolation,
      Doc("how servo targets follow the commands: ramp over one control period (applied one tick "
          "late, continuous in time) or step at once").OneOf({"first_order_hold", "zero_order_hold"}));
    a("accuracy", accuracy, Doc("integrator accuracy (relative tolerance)").Greater(0).Max(0.1));
    a("max_step", max_step, Doc("largest integrator step; 0: no limit [s]").Min(0));
    a("max_steps", max_steps,
      Doc("most internal integrator steps to reach the next control tick or event; beyond it the "
          "run ends as integrator_failed; 0: the integrator's default").Min(0));
    a("sphere_radius", sphere_radius, Doc("radius of the contact spheres at the sole points [m]").Greater(0));
    a("contact", contact, Doc("sole contact with stiction (docs/contact.md)"));
    a("servos", servos, Doc("servo gains that take precedence over the model's, by joint-name pattern"));
    a("hands", hands,
      Doc("the model's payload hands in use, by wrist sensor: each has its own wrist log and estimate, "
          "and its place in the augmented CoM (empty: the model's first payload hand)"));
    a("payloads", payloads, Doc("objects put into and taken out of the baskets"));
    a.Check(CheckSchedule(payloads).empty(), "payloads", CheckSchedule(payloads));
    a("push", push, Doc("an external force on the pelvis"));
    a("noise", noise, Doc("sensor noise"));
    a("faults", faults, Doc("sensor faults and bumps injected into the run, seeded (docs/faults.md)"));
    a("fall", fall, Doc("what counts as a fall"));
  }
};

// --- Small helpers -------------------------------------------------------------------------------

Vec3 ToSimTK(const Eigen::Vector3d& v) { return Vec3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

Transform ToSimTK(const Pose& pose) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = pose.rotation(r, c);
  return Transform(SimTK::Rotation(m, true), ToSimTK(pose.translation));
}

Pose ToPose(const Transform& X) {
  Pose pose;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) pose.rotation(r, c) = X.R()[r][c];
  pose.translation = ToEigen(X.p());
  return pose;
}

double SmoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

// Andrew's monotone chain; returns the hull counter-clockwise.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  if (p.size() < 3) return p;
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

bool InsideConvexPolygon(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q) {
  if (hull.size() < 3) return false;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % hull.size()];
    if ((b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x()) < 0) return false;
  }
  return true;
}

// --- Force elements ------------------------------------------------------------------------------

struct ServoJoint {
  SimTK::MobilizedBody mobilizer;
  double kp = 0, kd = 0, limit = 0;
};

// PD position servos on every actuated joint. The command lives in the State (a Measure
// variable) so the system stays immutable and each run carries its own. Its layout: targets
// ramp linearly from (q_from, qd_from) at t_start to (q_to, qd_to) at t_start + ramp, so that a
// command can be made continuous in time (a first-order hold); ramp 0 is a step.
struct CommandLayout {
  int n;
  int q_from() const { return 0; }
  int q_to() const { return n; }
  int qd_from() const { return 2 * n; }
  int qd_to() const { return 3 * n; }
  int t_start() const { return 4 * n; }
  int ramp() const { return 4 * n + 1; }
  int size() const { return 4 * n + 2; }

  // How far the targets have ramped at time t, in [0, 1].
  double Progress(const SimTK::Vector& cmd, double t) const {
    const double r = cmd[ramp()];
    return r > 0 ? std::clamp((t - cmd[t_start()]) / r, 0.0, 1.0) : 1.0;
  }
  // Joint i's position and velocity targets at ramp progress s.
  double Q(const SimTK::Vector& cmd, int i, double s) const { return cmd[q_from() + i] + s * (cmd[q_to() + i] - cmd[q_from() + i]); }
  double Qd(const SimTK::Vector& cmd, int i, double s) const {
    return cmd[qd_from() + i] + s * (cmd[qd_to() + i] - cmd[qd_from() + i]);
  }
};

class ServoForce : public SimTK::Force::Custom::Implementation {
 public:
  ServoForce(std::vector<ServoJoint> joints, const SimTK::Measure_<SimTK::Vector>::Variable& command)
      : joints_(std::move(joints)), command_(command) {}

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    const SimTK::Vector& cmd = command_.getValue(state);
    const int n = static_cast<int>(joints_.size());
    const CommandLayout at{n};
    const double s = at.Progress(cmd, state.getTime());
    for (int i = 0; i < n; ++i) {
      const ServoJoint& j = joints_[i];
      const double q = at.Q(cmd, i, s), qd = at.Qd(cmd, i, s);
      const double tau = j.kp * (q - j.mobilizer.getOneQ(state, 0)) + j.kd * (qd - j.mobilizer.getOneU(state, 0));
      j.mobilizer.applyOneMobilityForce(state, 0, std::clamp(tau, -j.limit, j.limit), mobility_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  std::vector<ServoJoint> joints_;
  SimTK::Measure_<SimTK::Vector>::Variable command_;
};

struct PayloadTimeline {
  double time = 0, duration = 0;
  bool load = true;
};

struct PayloadBody {
  std::string name;
  std::size_t hand = 0;  // index into the plant's hands
  double mass = 0;
  Vec3 station{0};  // in the basket link's frame
  // A Free mobilizer on the basket link, so that an object in the basket is part of the tree
  // rather than a constraint: locked, it rides rigidly in the basket; unlocked and excluded from
  // gravity, nothing acts on it and it floats off without acting on the robot (a free child
  // passes no force to its parent), which is how an object out of the basket is modelled.
  SimTK::MobilizedBody body;
  std::vector<PayloadTimeline> timeline;

  bool Held(const SimTK::State& state) const { return body.isLocked(state); }

  // Fraction of the weight a placing (or lifting) hand carries at t: 1 → 0 while loading,
  // 0 → 1 while unloading, 0 otherwise.
  double Support(double t) const {
    for (const auto& e : timeline) {
      if (e.duration <= 0 || t < e.time || t >= e.time + e.duration) continue;
      const double s = SmoothStep((t - e.time) / e.duration);
      return e.load ? 1.0 - s : s;
    }
    return 0.0;
  }
};

// The hand that places or lifts an object: an upward force on the payload that fades.
class SupportForce : public SimTK::Force::Custom::Implementation {
 public:
  SupportForce(const std::vector<PayloadBody>* payloads, double gravity)
      : payloads_(payloads), gravity_(gravity) {}
  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<Vec3>&, SimTK::Vector&) const override {
    for (const auto& p : *payloads_) {
      const double support = p.Support(state.getTime());
      if (support <= 0 || !p.Held(state)) continue;
      p.body.applyBodyForce(state, SimTK::SpatialVec(Vec3(0), Vec3(0, 0, support * p.mass * gravity_)),
                            body_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  const std::vector<PayloadBody>* payloads_;  // owned by the plant, which outlives its system
  double gravity_;
};

// --- The plant -----------------------------------------------------------------------------------

struct Sensor {
  std::string name;
  int link = -1;
  SimTK::MobilizedBody body;  // the distal link's body (the weld's child)
  Transform X_BS;             // sensor frame in that body
};

// A payload hand in use: its wrist sensor and where its payloads sit.
struct PayloadHand {
  int sensor = -1;  // index into sensors_
  SimTK::MobilizedBody basket_body;
  Vec3 basket_point{0};  // in the basket link's frame
};

struct Foot {
  int link = -1;
  int sensor = -1;            // index into sensors_
  std::vector<int> spheres;   // indices into the contact element
  SimTK::MobilizedBody body;
};

class HumanoidPlant;

class HumanoidSimulation final : public PlantSimulation {
 public:
  HumanoidSimulation(const HumanoidPlant& plant, const RandomStreams& random);

  double time() const override { return stepper_->time(); }
  PlantStatus AdvanceTo(double t) override;
  SensorSnapshot Sense() override;
  void Command(const JointCommand& command) override;
  GroundTruth Truth() override;
  void AppendTrace(std::vector<double>* row) override;

 private:
  void ApplySwitch(std::size_t payload, bool load);
  std::optional<PlantStatus> CheckFall(const SimTK::State& state);
  std::optional<PlantStatus> CheckFinite(const SimTK::State& state) const;

  const HumanoidPlant& plant_;
  std::unique_ptr<TimeStepper> stepper_;
  struct Switch {
    double time;
    std::size_t payload;
    bool load;
  };
  std::vector<Switch> switches_;
  std::size_t next_switch_ = 0;
  std::vector<NoiseSource> ft_force_noise_, ft_torque_noise_;
  NoiseSource encoder_noise_, velocity_noise_, gyro_noise_, accel_noise_;
  SensorFaults::Run faults_;
  std::string bad_command_;  // the first non-finite servo target handed to Command()
  std::vector<double> delivered_stamp_;  // per F/T sensor: the time stamp of the last reading
  double outside_since_ = -1.0;
  double lost_since_ = -1.0;
  double initial_pelvis_z_ = 0.0;
  SimTK::Vector command_;
  double last_command_time_ = -1.0;
  SimTK::Vector_<SimTK::SpatialVec> reactions_;
  Eigen::Vector3d initial_feet_[2];
};

class HumanoidPlant final : public Plant {
 public:
  using Config = HumanoidConfig;

  HumanoidPlant(const Config& config, const BuildContext& context)
      : config_(config), model_(LoadRobotModel(config.model)), matter_(system_), forces_(system_) {
    const RobotDescription& robot = model_.robot;
    const ModelDescription& desc = model_.description;
    system_.setUseUniformBackground(true);
    gravity_ = SimTK::Force::Gravity(forces_, matter_, -SimTK::ZAxis, kGravity);

    // Sensors by distal link.
    std::map<int, Transform> sensor_mounts;
    for (const auto& s : desc.sensors) {
      Sensor sensor;
      sensor.name = s.name;
      sensor.link = robot.FindLink(s.link);
      sensor.X_BS = ToSimTK(Pose::FromXyzRpy(s.position, s.rpy));
      sensor_mounts[sensor.link] = sensor.X_BS;
      sensors_.push_back(sensor);
    }

    // The tree, root first: the URDF's joints in an order where every parent comes first.
    link_body_.resize(robot.links.size());
    link_body_[robot.root_link] =
        SimTK::MobilizedBody::Free(matter_.Ground(), Transform(), MakeBody(robot.root_link), Transform());
    std::vector<int> stack = {robot.root_link};
    std::vector<SimTK::MobilizedBody> joint_mobilizer(robot.joints.size());
    while (!stack.empty()) {
      const int link = stack.back();
      stack.pop_back();
      for (auto it = robot.links[link].child_joints.rbegin(); it != robot.links[link].child_joints.rend(); ++it) {
        const JointDescription& joint = robot.joints[*it];
        joint_mobilizer[*it] = AddJoint(joint, sensor_mounts);
        stack.push_back(joint.child_link);
      }
    }
    for (auto& sensor : sensors_) sensor.body = link_body_[sensor.link];

    // Servos, in the order of the actuated joints.
    std::vector<ServoJoint> servo_joints;
    for (int j : robot.actuated) {
      const std::string& name = robot.joints[j].name;
      const ServoGains* gains = nullptr;
      for (const auto& g : config.servos) {
        if (MatchesGlob(g.pattern, name)) {
          gains = &g;
          break;
        }
      }
      if (gains == nullptr) gains = FindServoGains(desc, name);
      CP_CHECK(gains != nullptr, "model loading guarantees servo gains for " + name);
      servo_joints.push_back({joint_mobilizer[j], gains->kp, gains->kd, gains->torque_limit});
      actuated_mobilizers_.push_back(joint_mobilizer[j]);
    }
    const int n = static_cast<int>(robot.actuated.size());
    command_ = SimTK::Measure_<SimTK::Vector>::Variable(forces_, SimTK::Stage::Dynamics,
                                                        SimTK::Vector(CommandLayout{n}.size(), 0.0));
    SimTK::Force::Custom(forces_, new ServoForce(servo_joints, command_));
    pelvis_ = link_body_[robot.FindLink(desc.pelvis_link)];
    imu_link_ = robot.FindLink(desc.imu_link.empty() ? desc.pelvis_link : desc.imu_link);
    imu_ = link_body_[imu_link_];
    if (config.push.duration > 0) {
      SimTK::Force::Custom(forces_, new TimedForce(pelvis_, {config.push.start, config.push.duration,
                                                             config.push.ramp, ToSimTK(config.push.force), Vec3(0)}));
    }

    // Feet and their contact spheres.
    std::vector<ContactSphere> spheres;
    for (const auto& f : desc.feet) {
      Foot foot;
      foot.link = robot.FindLink(f.link);
      foot.body = link_body_[foot.link];
      for (std::size_t s = 0; s < sensors_.size(); ++s) {
        if (sensors_[s].link == foot.link) foot.sensor = static_cast<int>(s);
      }
      for (const auto& p : f.sole_points) {
        foot.spheres.push_back(static_cast<int>(spheres.size()));
        spheres.push_back({foot.body.getMobilizedBodyIndex(), ToSimTK(p) + Vec3(0, 0, config.sphere_radius),
                           config.sphere_radius});
      }
      feet_.push_back(foot);
    }
    contact_ = std::make_unique<StictionContact>(system_, spheres, config.contact);

    AddPayloads(config, context);
    SimTK::Force::Custom(forces_, new SupportForce(&payloads_, kGravity));
    for (std::size_t i = 0; i < config.faults.bump.size(); ++i) AddBump(config.faults.bump[i], i, context);

    system_.realizeTopology();

    // The default state: standing in the initial posture, the soles on the floor.
    initial_q_ = InitialPosture(model_);
    SimTK::State& state = system_.updDefaultState();
    // The spheres' lowest points are the sole points, so standing the soles on the floor makes
    // every sphere just touch it.
    link_body_[robot.root_link].setQToFitTransform(state, ToSimTK(CalcStandingRootPose(model_, initial_q_)));
    for (int i = 0; i < n; ++i) actuated_mobilizers_[i].setOneQ(state, 0, initial_q_[i]);
    SimTK::Vector cmd(CommandLayout{n}.size(), 0.0);
    for (int i = 0; i < n; ++i) cmd[CommandLayout{n}.q_from() + i] = cmd[CommandLayout{n}.q_to() + i] = initial_q_[i];
    system_.realize(state, SimTK::Stage::Model);
    command_.setValue(state, cmd);
    system_.realize(state, SimTK::Stage::Position);
    contact_->ResetAnchors(state);
    for (int b = 0; b < matter_.getNumBodies(); ++b) body_names_.push_back("mobilized body " + std::to_string(b));
    for (std::size_t l = 0; l < link_body_.size(); ++l) {
      if (link_body_[l].isInSubsystem()) body_names_[link_body_[l].getMobilizedBodyIndex()] = "link " + robot.links[l].name;
    }
    for (const auto& p : payloads_) body_names_[p.body.getMobilizedBodyIndex()] = "payload " + p.name;
    // A joint's coordinate belongs to its mobilizer (for a link with a sensor, the mount before it).
    for (std::size_t i = 0; i < robot.actuated.size(); ++i) {
      body_names_[actuated_mobilizers_[i].getMobilizedBodyIndex()] = "joint " + robot.joints[robot.actuated[i]].name;
    }

    for (int j : robot.actuated) info_.joint_names.push_back(robot.joints[j].name);
    for (const auto& s : sensors_) info_.force_torque_sensors.push_back(s.name);
    faults_.emplace(config.faults, FaultSignals(), "plant.simbody_humanoid.faults");
    info_.initial_q = initial_q_;
    info_.gravity = kGravity;
    for (const PayloadHand& hand : hands_) {
      const Sensor& sensor = sensors_[hand.sensor];
      info_.wrist_sensors.push_back(sensor.name);
      const RigidBodyInertia tool = CalcDistalInertia(robot, sensor.link, ToPose(sensor.X_BS), initial_q_);
      info_.wrist_tool_mass.push_back(tool.mass);
      info_.wrist_tool_com.push_back(tool.com);
      info_.wrist_tool_inertia.push_back(tool.inertia);
    }
  }

  const PlantInfo& info() const override { return info_; }
  const RobotModel* robot_model() const override { return &model_; }

  std::vector<std::string> TraceColumns() const override {
    std::vector<std::string> columns = {"true_com_x",          "true_com_y",          "true_com_z",        "true_zmp_x",
            "true_zmp_y",          "true_pelvis_x",       "true_pelvis_y",     "true_pelvis_z",
            "true_payload_mass",   "true_payload_com_x",  "true_payload_com_y", "true_payload_com_z",
            "true_basket_x",       "true_basket_y",       "true_foot_left_x",  "true_foot_left_y",
            "true_foot_right_x",   "true_foot_right_y",   "ankle_fz_sum",      "true_contact_points", "integrator_steps",
            "integrator_rhs_evaluations", "integrator_recoveries"};
    // The first hand's columns above keep their plain names; each further hand's are suffixed.
    for (std::size_t h = 1; h < hands_.size(); ++h) {
      for (const char* name : {"true_payload_mass", "true_payload_com_x", "true_payload_com_y", "true_payload_com_z",
                               "true_basket_x", "true_basket_y"}) {
        columns.push_back(std::string(name) + "_" + info_.wrist_sensors[h]);
      }
    }
    return columns;
  }

  std::unique_ptr<PlantSimulation> AllocateState(const RunContext& run) const override {
    CP_CHECK(run.random != nullptr, "a plant's run draws its sensor noise from the run's random streams");
    return std::make_unique<HumanoidSimulation>(*this, *run.random);
  }

  static constexpr double kGravity = 9.81;

  const Config& config() const { return config_; }
  const RobotModel& model() const { return model_; }
  const SimTK::MultibodySystem& system() const { return system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return matter_; }
  const StictionContact& contact() const { return *contact_; }
  const std::vector<Sensor>& sensors() const { return sensors_; }
  const std::vector<Foot>& feet() const { return feet_; }
  const std::vector<PayloadBody>& payloads() const { return payloads_; }
  const std::vector<SimTK::MobilizedBody>& actuated() const { return actuated_mobilizers_; }
  const std::vector<SimTK::MobilizedBody>& link_bodies() const { return link_body_; }
  const SimTK::MobilizedBody& pelvis() const { return pelvis_; }
  const SimTK::MobilizedBody& imu() const { return imu_; }
  const std::vector<PayloadHand>& hands() const { return hands_; }
  int imu_link() const { return imu_link_; }
  const SimTK::Measure_<SimTK::Vector>::Variable& command() const { return command_; }
  const SimTK::Force::Gravity& gravity() const { return gravity_; }
  const SensorFaults& faults() const { return *faults_; }
  /// What a mobilized body is, for messages: "link NAME" or "payload NAME".
  const std::string& body_name(SimTK::MobilizedBodyIndex b) const { return body_names_[b]; }

  /// The signals faults can act on, in the order Sense() indexes them.
  std::vector<SignalSpec> FaultSignals() const {
    const std::vector<std::string> xyz = {"x", "y", "z"};
    std::vector<SignalSpec> signals;
    for (const auto& s : sensors_) {
      signals.push_back({s.name + ".force", xyz});
      signals.push_back({s.name + ".torque", xyz});
    }
    signals.push_back({"encoder", info_.joint_names});
    signals.push_back({"encoder_velocity", info_.joint_names});
    signals.push_back({"gyro", xyz});
    signals.push_back({"accelerometer", xyz});
    return signals;
  }
  int encoder_signal() const { return 2 * static_cast<int>(sensors_.size()); }

 private:
  SimTK::Body::Rigid MakeBody(int link) const {
    const auto& inertial = model_.robot.links[link].inertial;
    if (!inertial || inertial->mass <= 0) return SimTK::Body::Rigid(SimTK::MassProperties(0, Vec3(0), SimTK::Inertia(0)));
    SimTK::Mat33 I;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) I(r, c) = inertial->inertia(r, c);
    const Vec3 com = ToSimTK(inertial->com);
    return SimTK::Body::Rigid(SimTK::MassProperties(
        inertial->mass, com, SimTK::Inertia(I).shiftFromMassCenter(com, inertial->mass)));
  }

  // Adds the mobilizer of `joint`. For a link with an F/T sensor on its inboard joint the joint
  // moves a massless mount, and the link is welded to the mount at the sensor frame: the weld's
  // reaction is what the sensor measures.
  SimTK::MobilizedBody AddJoint(const JointDescription& joint, const std::map<int, Transform>& sensor_mounts) {
    SimTK::MobilizedBody& parent = link_body_[joint.parent_link];
    const Transform X_PJ = ToSimTK(joint.origin);
    const auto mount = sensor_mounts.find(joint.child_link);
    const bool has_sensor = mount != sensor_mounts.end();
    SimTK::Body child_body = has_sensor ? SimTK::Body(SimTK::Body::Massless()) : SimTK::Body(MakeBody(joint.child_link));
    SimTK::MobilizedBody moved;
    const SimTK::UnitVec3 axis(ToSimTK(joint.axis));
    switch (joint.type) {
      case JointType::kRevolute:
      case JointType::kContinuous: {
        const Transform X_axis(SimTK::Rotation(axis, SimTK::ZAxis));
        moved = SimTK::MobilizedBody::Pin(parent, X_PJ * X_axis, child_body, X_axis);
        break;
      }
      case JointType::kPrismatic: {
        const Transform X_axis(SimTK::Rotation(axis, SimTK::XAxis));
        moved = SimTK::MobilizedBody::Slider(parent, X_PJ * X_axis, child_body, X_axis);
        break;
      }
      case JointType::kFixed:
        moved = SimTK::MobilizedBody::Weld(parent, X_PJ, child_body, Transform());
        break;
    }
    if (has_sensor) {
      link_body_[joint.child_link] =
          SimTK::MobilizedBody::Weld(moved, mount->second, MakeBody(joint.child_link), mount->second);
    } else {
      link_body_[joint.child_link] = moved;
    }
    return moved;
  }

  // The payload hands in use (config.hands, or the model's first) and the payload bodies of their
  // schedule, out of the basket (floating, weightless) until an event puts them in.
  void AddPayloads(const Config& config, const BuildContext& context) {
    const std::vector<HandDescription>& described = model_.description.payload_hands;
    std::vector<std::string> names = config.hands;
    if (names.empty() && !described.empty()) names.push_back(described.front().sensor);
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto hand = std::find_if(described.begin(), described.end(),
                                     [&](const HandDescription& h) { return h.sensor == names[i]; });
      std::string known;
      for (const auto& h : described) known += (known.empty() ? "" : ", ") + h.sensor;
      if (hand == described.end()) {
        context.Fail("hands[" + std::to_string(i) + "]", "a payload hand of the model (" + (known.empty() ? "none" : known) + ")",
                     "'" + names[i] + "'");
      }
      if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(i), names[i]) != names.begin() + static_cast<std::ptrdiff_t>(i)) {
        context.Fail("hands[" + std::to_string(i) + "]", "each hand once", "'" + names[i] + "' again");
      }
      PayloadHand h;
      for (std::size_t s = 0; s < sensors_.size(); ++s) {
        if (sensors_[s].name == hand->sensor) h.sensor = static_cast<int>(s);
      }
      h.basket_body = link_body_[model_.robot.FindLink(hand->link)];
      h.basket_point = ToSimTK(hand->basket);
      hands_.push_back(h);
    }
    for (std::size_t i = 0; i < config.payloads.size(); ++i) {
      const PayloadEventConfig& e = config.payloads[i];
      const std::string where = "payloads[" + std::to_string(i) + "].hand";
      const auto named = e.hand.empty() ? names.begin() : std::find(names.begin(), names.end(), e.hand);
      if (named == names.end()) {
        std::string in_use;
        for (const auto& n : names) in_use += (in_use.empty() ? "" : ", ") + n;
        context.Fail(where, "one of the hands in use (" + (in_use.empty() ? "none" : in_use) + ")", "'" + e.hand + "'");
      }
      const std::size_t hand = static_cast<std::size_t>(named - names.begin());
      auto it = std::find_if(payloads_.begin(), payloads_.end(), [&](const PayloadBody& p) { return p.name == e.name; });
      if (it == payloads_.end()) {
        PayloadBody p;
        p.name = e.name;
        p.hand = hand;
        p.mass = e.mass;
        p.station = hands_[hand].basket_point + ToSimTK(e.position);
        const double r = 0.04;  // a small solid ball: its own inertia hardly matters
        SimTK::Body::Rigid body(SimTK::MassProperties(e.mass, Vec3(0), e.mass * SimTK::UnitInertia::sphere(r)));
        p.body = SimTK::MobilizedBody::Free(hands_[hand].basket_body, Transform(p.station), body, Transform());
        gravity_.setDefaultBodyIsExcluded(p.body.getMobilizedBodyIndex(), true);
        payloads_.push_back(p);
        it = payloads_.end() - 1;
      } else if (it->hand != hand) {
        context.Fail(where, "'" + names[it->hand] + "', the hand that holds '" + e.name + "'", "'" + names[hand] + "'");
      }
      it->timeline.push_back({e.time, e.duration, e.action == "load"});
      info_.payload_events.push_back({e.name, static_cast<int>(hand), e.time, e.duration, it->mass, e.action == "load"});
    }
  }

  void AddBump(const BumpFault& bump, std::size_t index, const BuildContext& context) {
    const std::string where = "faults.bump[" + std::to_string(index) + "].link";
    int link = -1;
    if (bump.link.empty()) {
      if (hands_.empty()) context.Fail(where, "a link name, as the model has no payload hand", "none");
      link = sensors_[hands_.front().sensor].link;
    } else {
      link = model_.robot.FindLink(bump.link);
      if (link < 0) context.Fail(where, "a link of the model", "'" + bump.link + "'");
    }
    SimTK::Force::Custom(forces_, new TimedForce(link_body_[link], {bump.start, bump.duration, 0.0,
                                                                    ToSimTK(bump.force), Vec3(0)}));
  }

  Config config_;
  RobotModel model_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::Force::Gravity gravity_;
  std::unique_ptr<StictionContact> contact_;
  std::vector<SimTK::MobilizedBody> link_body_;
  std::vector<SimTK::MobilizedBody> actuated_mobilizers_;
  std::vector<Sensor> sensors_;
  std::vector<Foot> feet_;
  std::vector<PayloadBody> payloads_;
  SimTK::MobilizedBody pelvis_, imu_;
  std::vector<PayloadHand> hands_;
  int imu_link_ = -1;
  SimTK::Measure_<SimTK::Vector>::Variable command_;
  Eigen::VectorXd initial_q_;
  PlantInfo info_;
  std::optional<SensorFaults> faults_;
  std::vector<std::string> body_names_;  // by mobilized body index
};

// --- The run -------------------------------------------------------------------------------------

TimeStepperOptions StepperOptions(const HumanoidPlant& plant) {
  const HumanoidConfig& c = plant.config();
  TimeStepperOptions o;
  // A payload is either locked in the basket or free and weightless: never a force on the robot.
  for (const auto& p : plant.payloads()) o.decoupled_bodies.push_back(p.body.getMobilizedBodyIndex());
  o.integrator = c.integrator;
  o.accuracy = c.accuracy;
  o.max_step = c.max_step;
  o.max_steps = c.max_steps;
  return o;
}

HumanoidSimulation::HumanoidSimulation(const HumanoidPlant& plant, const RandomStreams& random)
    : plant_(plant),
      stepper_(MakeTimeStepper(plant.system(), plant.system().getDefaultState(), StepperOptions(plant))),
      encoder_noise_(plant.config().noise.encoder, random.Stream("encoder")),
      velocity_noise_(plant.config().noise.encoder_velocity, random.Stream("encoder_velocity")),
      gyro_noise_(plant.config().noise.gyro, random.Stream("imu.gyro")),
      accel_noise_(plant.config().noise.accelerometer, random.Stream("imu.accelerometer")),
      faults_(plant.faults().Start(random)),
      delivered_stamp_(plant.sensors().size(), 0.0) {
  for (const auto& s : plant.sensors()) {
    ft_force_noise_.emplace_back(plant.config().noise.ft_force, random.Stream("ft." + s.name + ".force"));
    ft_torque_noise_.emplace_back(plant.config().noise.ft_torque, random.Stream("ft." + s.name + ".torque"));
  }
  for (std::size_t i = 0; i < plant.payloads().size(); ++i) {
    for (const auto& e : plant.payloads()[i].timeline) {
      switches_.push_back({e.load ? e.time : e.time + e.duration, i, e.load});
    }
  }
  std::stable_sort(switches_.begin(), switches_.end(), [](const Switch& a, const Switch& b) { return a.time < b.time; });

  const SimTK::State& s = stepper_->state();
  plant.system().realize(s, SimTK::Stage::Position);
  initial_pelvis_z_ = plant.pelvis().getBodyOriginLocation(s)[2];
  for (std::size_t f = 0; f < plant.feet().size() && f < 2; ++f) {
    initial_feet_[f] = ToEigen(plant.feet()[f].body.getBodyOriginLocation(s));
  }
  command_ = plant.command().getValue(s);
}

void HumanoidSimulation::ApplySwitch(std::size_t index, bool load) {
  const PayloadBody& p = plant_.payloads()[index];
  SimTK::State& state = stepper_->UpdState();
  plant_.system().realize(state, SimTK::Stage::Model);
  if (load) {
    // Into the basket: at its place there, moving with it (locking zeroes the relative speed).
    p.body.setQToFitTransform(state, Transform());
    p.body.lock(state, SimTK::Motion::Position);
  } else {
    // Out of it: unlocked it keeps the basket's velocity of this instant and floats off.
    p.body.unlock(state);
  }
  plant_.gravity().setBodyIsExcluded(state, p.body.getMobilizedBodyIndex(), !load);
  plant_.system().realize(state, SimTK::Stage::Instance);
  plant_.system().project(state, plant_.config().accuracy / 10);
  stepper_->Restart(SimTK::Stage::Instance);
}

PlantStatus HumanoidSimulation::AdvanceTo(double t) {
  if (!bad_command_.empty()) return {Outcome::kNumericalFailure, stepper_->time(), bad_command_};
  try {
    while (true) {
      const bool switch_due = next_switch_ < switches_.size() && switches_[next_switch_].time <= t;
      const double target = switch_due ? switches_[next_switch_].time : t;
      stepper_->StepTo(target);
      if (!switch_due) break;
      ApplySwitch(switches_[next_switch_].payload, switches_[next_switch_].load);
      ++next_switch_;
    }
  } catch (const IntegratorFailure& e) {
    return {Outcome::kIntegratorFailed, e.time(), plant_.config().integrator + " failed " + e.what()};
  } catch (const std::exception& e) {
    return {Outcome::kIntegratorFailed, stepper_->time(), plant_.config().integrator + " failed: " + e.what()};
  }
  if (auto bad = CheckFinite(stepper_->state())) return *bad;
  if (auto fall = CheckFall(stepper_->state())) return *fall;
  return {Outcome::kCompleted, stepper_->time(), {}};
}

// The first coordinate or speed of the state that is NaN or infinite, by body.
std::optional<PlantStatus> HumanoidSimulation::CheckFinite(const SimTK::State& state) const {
  const SimTK::Vector& q = state.getQ();
  const SimTK::Vector& u = state.getU();
  bool finite = true;
  for (int i = 0; i < q.size() && finite; ++i) finite = std::isfinite(q[i]);
  for (int i = 0; i < u.size() && finite; ++i) finite = std::isfinite(u[i]);
  if (finite) return std::nullopt;
  const auto& matter = plant_.matter();
  for (SimTK::MobilizedBodyIndex b(1); b < matter.getNumBodies(); ++b) {
    const SimTK::MobilizedBody& body = matter.getMobilizedBody(b);
    const int nq = body.getNumQ(state), nu = body.getNumU(state);
    for (int k = 0; k < nq; ++k) {
      if (!std::isfinite(body.getOneQ(state, k))) {
        return PlantStatus{Outcome::kNumericalFailure, state.getTime(),
                           "non-finite plant state: coordinate " + std::to_string(k) + " of " + plant_.body_name(b)};
      }
    }
    for (int k = 0; k < nu; ++k) {
      if (!std::isfinite(body.getOneU(state, k))) {
        return PlantStatus{Outcome::kNumericalFailure, state.getTime(),
                           "non-finite plant state: speed " + std::to_string(k) + " of " + plant_.body_name(b)};
      }
    }
  }
  return PlantStatus{Outcome::kNumericalFailure, state.getTime(), "non-finite plant state"};
}

std::optional<PlantStatus> HumanoidSimulation::CheckFall(const SimTK::State& state) {
  const auto& fall = plant_.config().fall;
  const double t = state.getTime();
  plant_.system().realize(state, SimTK::Stage::Dynamics);
  const double pelvis_z = plant_.pelvis().getBodyOriginLocation(state)[2];
  if (pelvis_z < initial_pelvis_z_ - fall.pelvis_drop) {
    return PlantStatus{Outcome::kFell, t, "the pelvis dropped more than fall.pelvis_drop"};
  }
  // Support polygon: the sole points of every foot that is on the floor or hardly above it. A foot
  // lifted by a few millimetres while the robot leans on the other one (a sideways push) still
  // bounds where the robot can roll back to; a foot well off the floor does not.
  const auto& forces = plant_.contact().GetPointForces(state);
  std::vector<Eigen::Vector2d> support;
  bool any_contact = false;
  for (const Foot& foot : plant_.feet()) {
    double lowest = 1e9;
    for (int s : foot.spheres) {
      any_contact |= forces[s].touching;
      lowest = std::min(lowest, -forces[s].penetration);
    }
    if (lowest > fall.lift_height) continue;
    for (int s : foot.spheres) support.emplace_back(forces[s].point[0], forces[s].point[1]);
  }
  lost_since_ = any_contact ? -1.0 : (lost_since_ < 0 ? t : lost_since_);
  if (lost_since_ >= 0 && t - lost_since_ > fall.lost_contact_time) {
    return PlantStatus{Outcome::kFell, t, "the soles lost all contact with the floor"};
  }
  const Eigen::Vector3d com = Truth().com;
  const bool outside = !InsideConvexPolygon(ConvexHull(support), com.head<2>());
  outside_since_ = outside ? (outside_since_ < 0 ? t : outside_since_) : -1.0;
  if (outside_since_ >= 0 && t - outside_since_ > fall.outside_time) {
    return PlantStatus{Outcome::kFell, t, "the CoM's ground projection stayed outside the support polygon"};
  }
  return std::nullopt;
}

SensorSnapshot HumanoidSimulation::Sense() {
  const SimTK::State& state = stepper_->state();
  const auto& system = plant_.system();
  system.realize(state, SimTK::Stage::Acceleration);
  plant_.matter().calcMobilizerReactionForces(state, reactions_);
  SensorSnapshot s;
  s.t = state.getTime();
  const auto& actuated = plant_.actuated();
  const int n = static_cast<int>(actuated.size());
  s.joints.q.resize(n);
  s.joints.qd.resize(n);
  for (int i = 0; i < n; ++i) {
    s.joints.q[i] = encoder_noise_.Apply(actuated[i].getOneQ(state, 0));
    s.joints.qd[i] = velocity_noise_.Apply(actuated[i].getOneU(state, 0));
  }
  const int encoders = plant_.encoder_signal();
  faults_.Apply(encoders, s.t, s.joints.q.data());
  faults_.Apply(encoders + 1, s.t, s.joints.qd.data());

  // F/T sensors: the weld's reaction is what the parent applies to the distal link; the sensor
  // reports the opposite, the distal side's wrench on it, in its own axes.
  for (std::size_t i = 0; i < plant_.sensors().size(); ++i) {
    const Sensor& sensor = plant_.sensors()[i];
    const SimTK::SpatialVec& reaction = reactions_[sensor.body.getMobilizedBodyIndex()];
    const Transform X_GS = sensor.body.getBodyTransform(state) * sensor.X_BS;
    const Vec3 force = ~X_GS.R() * (-reaction[1]);
    const Vec3 torque = ~X_GS.R() * (-reaction[0]);
    ForceTorqueSample sample;
    sample.sensor = sensor.name;
    for (int k = 0; k < 3; ++k) {
      sample.wrench.force[k] = ft_force_noise_[i].Apply(force[k]);
      sample.wrench.torque[k] = ft_torque_noise_[i].Apply(torque[k]);
    }
    const int signal = 2 * static_cast<int>(i);
    const SensorFaults::Run::Flags force_flags = faults_.Apply(signal, s.t, sample.wrench.force.data());
    const SensorFaults::Run::Flags torque_flags = faults_.Apply(signal + 1, s.t, sample.wrench.torque.data());
    sample.saturated = force_flags.saturated || torque_flags.saturated;
    // A reading delivered again carries the time it was first measured, as a sensor's sequence
    // number would tell (partly stale counts as stale).
    sample.stamp = force_flags.stale || torque_flags.stale ? delivered_stamp_[i] : s.t;
    delivered_stamp_[i] = sample.stamp;
    s.force_torque.push_back(sample);
  }

  // Pelvis IMU.
  const SimTK::MobilizedBody& imu = plant_.imu();
  const SimTK::Rotation& R = imu.getBodyRotation(state);
  const SimTK::Quaternion quat = R.convertRotationToQuaternion();
  s.imu.orientation = Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]);
  const Vec3 w = ~R * imu.getBodyAngularVelocity(state);
  const Vec3 a = ~R * (imu.getBodyOriginAcceleration(state) - Vec3(0, 0, -HumanoidPlant::kGravity));
  for (int k = 0; k < 3; ++k) {
    s.imu.angular_velocity[k] = gyro_noise_.Apply(w[k]);
    s.imu.specific_force[k] = accel_noise_.Apply(a[k]);
  }
  faults_.Apply(encoders + 2, s.t, s.imu.angular_velocity.data());
  faults_.Apply(encoders + 3, s.t, s.imu.specific_force.data());

  return s;
}

void HumanoidSimulation::Command(const JointCommand& command) {
  const int n = static_cast<int>(plant_.actuated().size());
  // A servo target that is no number must never reach the servo: the next AdvanceTo() ends the
  // run naming it instead.
  for (int i = 0; i < n && bad_command_.empty(); ++i) {
    const bool q_bad = i < command.q.size() && !std::isfinite(command.q[i]);
    const bool qd_bad = i < command.qd.size() && !std::isfinite(command.qd[i]);
    if (q_bad || qd_bad) {
      bad_command_ = std::string("non-finite servo target ") + (q_bad ? "q" : "qd") + " of joint " +
                     plant_.info().joint_names[i];
    }
  }
  if (!bad_command_.empty()) return;
  const CommandLayout at{n};
  const double t = stepper_->time();
  bool changed = false;
  for (int i = 0; i < n; ++i) {
    const double qd = command.qd.size() == n ? command.qd[i] : 0.0;
    changed |= command_[at.q_to() + i] != command.q[i] || command_[at.qd_to() + i] != qd;
  }
  if (!changed) return;
  const bool hold = plant_.config().command_interpolation == "first_order_hold" && last_command_time_ >= 0;
  // A first-order hold ramps from where the targets are now to the new command over one control
  // period: the targets stay continuous in time (no restart of the integrator), and the command
  // is fully applied one tick late, like a real robot's computation delay.
  const double ramp = hold ? t - last_command_time_ : 0.0;
  const double s = at.Progress(command_, t);
  for (int i = 0; i < n; ++i) {
    const double q_now = at.Q(command_, i, s), qd_now = at.Qd(command_, i, s);
    command_[at.q_from() + i] = hold ? q_now : command.q[i];
    command_[at.qd_from() + i] = hold ? qd_now : (command.qd.size() == n ? command.qd[i] : 0.0);
    command_[at.q_to() + i] = command.q[i];
    command_[at.qd_to() + i] = command.qd.size() == n ? command.qd[i] : 0.0;
  }
  command_[at.t_start()] = t;
  command_[at.ramp()] = ramp;
  last_command_time_ = t;
  SimTK::State& state = stepper_->UpdState();
  plant_.command().setValue(state, command_);
  // A step in the servo targets is a discontinuity: the integrator must not reuse derivatives
  // from before it. A ramp is continuous and needs no restart.
  if (!hold) stepper_->Restart(SimTK::Stage::Dynamics);
}

GroundTruth HumanoidSimulation::Truth() {
  const SimTK::State& state = stepper_->state();
  plant_.system().realize(state, SimTK::Stage::Dynamics);
  GroundTruth truth;
  // Whole-body CoM over the robot's own bodies and the payloads actually held (a payload out of
  // the basket is a body of the system too, floating weightless).
  double mass = 0;
  Vec3 moment(0);
  for (const auto& body : plant_.link_bodies()) {
    const double m = body.getBodyMass(state);
    mass += m;
    moment += m * body.findMassCenterLocationInGround(state);
  }
  // A payload counts with the part of its weight the basket carries: while a hand places it
  // (or lifts it out) the rest is that hand's, as the wrist sensor and the feet see it.
  double payload_mass = 0;
  Vec3 payload_moment(0);
  const std::size_t hands = plant_.hands().size();
  std::vector<double> hand_mass(hands, 0.0);
  std::vector<Vec3> hand_moment(hands, Vec3(0));
  for (const auto& p : plant_.payloads()) {
    if (!p.Held(state)) continue;
    const double carried = p.mass * (1.0 - p.Support(state.getTime()));
    payload_mass += carried;
    payload_moment += carried * p.body.getBodyOriginLocation(state);
    hand_mass[p.hand] += carried;
    hand_moment[p.hand] += carried * p.body.getBodyOriginLocation(state);
  }
  const Vec3 com = (moment + payload_moment) / (mass + payload_mass);
  truth.com = ToEigen(com);

  Vec3 force(0), zmp_moment(0);
  for (const auto& f : plant_.contact().GetPointForces(state)) {
    force += f.force;
    zmp_moment += f.point % f.force;
  }
  if (force[2] > 1e-6) truth.zmp = Eigen::Vector2d(-zmp_moment[1] / force[2], zmp_moment[0] / force[2]);
  truth.base_position = ToEigen(plant_.pelvis().getBodyOriginLocation(state));
  truth.hands.resize(hands);
  for (std::size_t h = 0; h < hands; ++h) {
    const PayloadHand& hand = plant_.hands()[h];
    HandTruth& held = truth.hands[h];
    held.payload_mass = hand_mass[h];
    if (hand_mass[h] > 0) {
      const Sensor& sensor = plant_.sensors()[hand.sensor];
      const Transform X_GS = sensor.body.getBodyTransform(state) * sensor.X_BS;
      held.payload_com = ToEigen(~X_GS * (hand_moment[h] / hand_mass[h]));
    }
    held.basket = ToEigen(hand.basket_body.findStationLocationInGround(state, hand.basket_point));
  }
  return truth;
}

void HumanoidSimulation::AppendTrace(std::vector<double>* row) {
  const GroundTruth truth = Truth();
  const SimTK::State& state = stepper_->state();
  const HandTruth first = truth.hands.empty() ? HandTruth() : truth.hands.front();
  Eigen::Vector2d feet[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (std::size_t f = 0; f < plant_.feet().size() && f < 2; ++f) {
    feet[f] = ToEigen(plant_.feet()[f].body.getBodyOriginLocation(state)).head<2>();
  }
  // The sum of the ankle sensors' vertical forces, world axes.
  plant_.system().realize(state, SimTK::Stage::Acceleration);
  plant_.matter().calcMobilizerReactionForces(state, reactions_);
  double fz = 0;
  for (const Foot& foot : plant_.feet()) {
    if (foot.sensor >= 0) fz -= reactions_[plant_.sensors()[foot.sensor].body.getMobilizedBodyIndex()][1][2];
  }
  int touching = 0;
  for (const auto& f : plant_.contact().GetPointForces(state)) touching += f.touching;
  row->insert(row->end(), {truth.com.x(), truth.com.y(), truth.com.z(), truth.zmp.x(), truth.zmp.y(),
                           truth.base_position.x(), truth.base_position.y(), truth.base_position.z(),
                           first.payload_mass, first.payload_com.x(), first.payload_com.y(),
                           first.payload_com.z(), first.basket.x(), first.basket.y(), feet[0].x(), feet[0].y(),
                           feet[1].x(), feet[1].y(), fz, static_cast<double>(touching),
                           static_cast<double>(stepper_->steps()),
                           static_cast<double>(stepper_->rhs_evaluations()),
                           static_cast<double>(stepper_->recoveries())});
  for (std::size_t h = 1; h < truth.hands.size(); ++h) {
    const HandTruth& held = truth.hands[h];
    row->insert(row->end(), {held.payload_mass, held.payload_com.x(), held.payload_com.y(), held.payload_com.z(),
                             held.basket.x(), held.basket.y()});
  }
}

COUNTERPOISE_REGISTER_PLANT(HumanoidPlant, "simbody_humanoid",
                            "humanoid from a URDF on sticking compliant soles, with F/T sensors, IMU "
                            "and payloads loaded at run time (Simbody)");

}  // namespace
}  // namespace counterpoise
