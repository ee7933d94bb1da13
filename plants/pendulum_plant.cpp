// `pendulum`: a planar inverted pendulum standing on a foot with two compliant contact points.
//
// The smallest real plant: Simbody multibody dynamics, Hunt–Crossley contact at heel and toe, a
// position servo at the ankle, load cells under heel and toe (the measured ZMP), a pole IMU, and a
// horizontal push on the pole. It drives the runner end to end before the humanoid exists and
// keeps the example experiment fast enough for the test suite.
#include <Simbody.h>

#include <cmath>
#include <optional>

#include "core/framework/registry.h"
#include "core/framework/sensor_noise.h"
#include "plants/timed_force.h"

namespace counterpoise {
namespace {

using SimTK::Vec3;

struct ContactConfig {
  double stiffness = 2e6;
  double dissipation = 1.0;
  double static_friction = 0.9;
  double dynamic_friction = 0.8;
  double transition_velocity = 0.01;
  double sphere_radius = 0.02;

  template <class A>
  void Visit(A& a) {
    a("stiffness", stiffness, Doc("Hunt–Crossley stiffness of each contact sphere [Pa]").Greater(0));
    a("dissipation", dissipation, Doc("Hunt–Crossley dissipation [s/m]").Min(0));
    a("static_friction", static_friction, Doc("static friction coefficient").Min(0));
    a("dynamic_friction", dynamic_friction, Doc("dynamic friction coefficient").Min(0));
    a("transition_velocity", transition_velocity,
      Doc("slip speed of the regularised friction law [m/s]").Greater(0));
    a("sphere_radius", sphere_radius, Doc("radius of the heel and toe spheres [m]").Greater(0));
    a.Check(dynamic_friction <= static_friction, "dynamic_friction", "at most static_friction");
  }
};

struct PushConfig {
  double start = 2.0;
  double duration = 0.2;
  double force = 0.0;

  template <class A>
  void Visit(A& a) {
    a("start", start, Doc("time the push begins [s]").Min(0));
    a("duration", duration, Doc("how long it lasts [s]").Min(0));
    a("force", force, Doc("horizontal force on the pole's mass centre, +x [N]"));
  }
};

struct PendulumConfig {
  double foot_length = 0.24;
  double foot_mass = 2.0;
  double ankle_height = 0.08;
  double pole_mass = 30.0;
  double pole_com_height = 0.7;  // above the ankle
  double initial_angle = 0.02;
  double kp = 3000.0;
  double kd = 60.0;
  double torque_limit = 400.0;
  double accuracy = 1e-4;
  double fall_angle = 0.8;
  ContactConfig contact;
  PushConfig push;
  NoiseConfig load_cell_noise;
  NoiseConfig encoder_noise;

  template <class A>
  void Visit(A& a) {
    a("foot_length", foot_length, Doc("heel-to-toe distance [m]").Greater(0));
    a("foot_mass", foot_mass, Doc("[kg]").Greater(0));
    a("ankle_height", ankle_height, Doc("ankle axis above the sole [m]").Greater(0));
    a("pole_mass", pole_mass, Doc("[kg]").Greater(0));
    a("pole_com_height", pole_com_height, Doc("pole mass centre above the ankle [m]").Greater(0));
    a("initial_angle", initial_angle, Doc("ankle angle of the initial posture, +x lean [rad]").Min(-1).Max(1));
    a("kp", kp, Doc("ankle servo stiffness [N·m/rad]").Min(0));
    a("kd", kd, Doc("ankle servo damping [N·m·s/rad]").Min(0));
    a("torque_limit", torque_limit, Doc("ankle servo torque limit [N·m]").Greater(0));
    a("accuracy", accuracy, Doc("integrator accuracy (relative tolerance)").Greater(0).Max(0.1));
    a("fall_angle", fall_angle, Doc("pole tilt from vertical that counts as a fall [rad]").Greater(0));
    a("contact", contact, Doc("foot contact"));
    a("push", push, Doc("a horizontal push on the pole"));
    a("load_cell_noise", load_cell_noise, Doc("noise of the heel and toe load cells [N]"));
    a("encoder_noise", encoder_noise, Doc("noise of the ankle encoder [rad]"));
  }
};

// Ankle position servo. The command lives in the State (a Measure variable), so the system stays
// immutable and every run carries its own.
class AnkleServo : public SimTK::Force::Custom::Implementation {
 public:
  AnkleServo(const SimTK::MobilizedBody& ankle, const SimTK::Measure_<SimTK::Vector>::Variable& command,
             double kp, double kd, double limit)
      : ankle_(ankle), command_(command), kp_(kp), kd_(kd), limit_(limit) {}

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    ankle_.applyOneMobilityForce(state, 0, Torque(state), mobility_forces);
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }

  double Torque(const SimTK::State& state) const {
    const SimTK::Vector& cmd = command_.getValue(state);
    const double tau = kp_ * (cmd[0] - ankle_.getOneQ(state, 0)) + kd_ * (cmd[1] - ankle_.getOneU(state, 0));
    return std::clamp(tau, -limit_, limit_);
  }

 private:
  SimTK::MobilizedBody ankle_;
  SimTK::Measure_<SimTK::Vector>::Variable command_;
  double kp_, kd_, limit_;
};

class PendulumPlant;

class PendulumSimulation final : public PlantSimulation {
 public:
  PendulumSimulation(const PendulumPlant& plant, const RandomStreams& random);

  double time() const override { return integrator_.getTime(); }
  PlantStatus AdvanceTo(double t) override;
  SensorSnapshot Sense() override;
  void Command(const JointCommand& command) override;
  GroundTruth Truth() override;
  void AppendTrace(std::vector<double>* row) override;

 private:
  struct Contacts {
    double heel = 0, toe = 0;  // normal forces [N]
    double zmp_x = 0;          // world
  };
  Contacts CalcContacts(const SimTK::State& state) const;
  std::optional<PlantStatus> CheckFall(const SimTK::State& state);

  const PendulumPlant& plant_;
  SimTK::RungeKuttaMersonIntegrator integrator_;
  NoiseSource heel_noise_, toe_noise_, encoder_noise_;
  double outside_since_ = -1.0;  // time the CoM left the support, or -1
  double unloaded_since_ = -1.0;
};

class PendulumPlant final : public Plant {
 public:
  using Config = PendulumConfig;

  explicit PendulumPlant(const Config& config)
      : config_(config), matter_(system_), forces_(system_), tracker_(system_),
        contact_(system_, tracker_) {
    system_.setUseUniformBackground(true);
    forces_gravity_ = SimTK::Force::Gravity(forces_, matter_, -SimTK::ZAxis, kGravity);

    contact_.setTransitionVelocity(config.contact.transition_velocity);
    const SimTK::ContactMaterial material(config.contact.stiffness, config.contact.dissipation,
                                          config.contact.static_friction,
                                          config.contact.dynamic_friction, 0.0);
    // A HalfSpace fills x > 0 of its frame; this rotation puts its solid below z = 0.
    matter_.Ground().updBody().addContactSurface(
        SimTK::Transform(SimTK::Rotation(SimTK::Pi / 2, SimTK::YAxis)),
        SimTK::ContactSurface(SimTK::ContactGeometry::HalfSpace(), material));

    // The foot moves in the world x–z plane: a Planar mobilizer whose plane is turned upright.
    const SimTK::Rotation upright(SimTK::Pi / 2, SimTK::XAxis);
    const double half = config.foot_length / 2;
    SimTK::Body::Rigid foot_body(SimTK::MassProperties(
        config.foot_mass, Vec3(0, 0, config.ankle_height / 2),
        config.foot_mass * SimTK::UnitInertia::brick(half, 0.05, config.ankle_height / 2)
                               .shiftFromCentroid(Vec3(0, 0, -config.ankle_height / 2))));
    const double r = config.contact.sphere_radius;
    for (double x : {-half, half}) {
      foot_body.addContactSurface(SimTK::Transform(Vec3(x, 0, r)),
                                  SimTK::ContactSurface(SimTK::ContactGeometry::Sphere(r), material));
    }
    foot_ = SimTK::MobilizedBody::Planar(matter_.Ground(), SimTK::Transform(upright), foot_body,
                                         SimTK::Transform(upright));

    // Ankle: a pin about the world y axis.
    const SimTK::Rotation pin_axis(-SimTK::Pi / 2, SimTK::XAxis);
    const Vec3 com(0, 0, config.pole_com_height);
    SimTK::Body::Rigid pole_body(SimTK::MassProperties(
        config.pole_mass, com,
        config.pole_mass * SimTK::UnitInertia::cylinderAlongZ(0.1, 0.1).shiftFromCentroid(-com)));
    pole_ = SimTK::MobilizedBody::Pin(foot_, SimTK::Transform(pin_axis, Vec3(0, 0, config.ankle_height)),
                                      pole_body, SimTK::Transform(pin_axis));

    command_ = SimTK::Measure_<SimTK::Vector>::Variable(forces_, SimTK::Stage::Dynamics,
                                                        SimTK::Vector(2, 0.0));
    auto* servo = new AnkleServo(pole_, command_, config.kp, config.kd, config.torque_limit);
    servo_ = servo;
    SimTK::Force::Custom(forces_, servo);
    if (config.push.force != 0) {
      SimTK::Force::Custom(forces_, new TimedForce(pole_, {config.push.start, config.push.duration, 0.0,
                                                           Vec3(config.push.force, 0, 0), com}));
    }
    system_.realizeTopology();

    info_.joint_names = {"ankle"};
    info_.force_torque_sensors = {"heel_load_cell", "toe_load_cell"};
    // The load cells sit at heel and toe of a foot that stays on the floor at the origin.
    info_.force_plates = {{"heel_load_cell", Eigen::Matrix3d::Identity(), Eigen::Vector3d(-half, 0, 0)},
                          {"toe_load_cell", Eigen::Matrix3d::Identity(), Eigen::Vector3d(half, 0, 0)}};
    info_.initial_q = Eigen::VectorXd::Constant(1, config.initial_angle);
    info_.gravity = kGravity;
  }

  const PlantInfo& info() const override { return info_; }

  std::vector<std::string> TraceColumns() const override {
    return {"true_com_x", "true_com_y", "true_com_z", "true_zmp_x", "true_zmp_y",
            "true_base_x", "true_base_z", "true_ankle_torque"};
  }

  std::unique_ptr<PlantSimulation> AllocateState(const RunContext& run) const override {
    CP_CHECK(run.random != nullptr, "a plant's run draws its sensor noise from the run's random streams");
    return std::make_unique<PendulumSimulation>(*this, *run.random);
  }

  static constexpr double kGravity = 9.81;

  const Config& config() const { return config_; }
  const SimTK::MultibodySystem& system() const { return system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return matter_; }
  const SimTK::CompliantContactSubsystem& contact() const { return contact_; }
  const SimTK::MobilizedBody& foot() const { return foot_; }
  const SimTK::MobilizedBody& pole() const { return pole_; }
  const SimTK::Measure_<SimTK::Vector>::Variable& command() const { return command_; }
  const AnkleServo& servo() const { return *servo_; }

 private:
  Config config_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::ContactTrackerSubsystem tracker_;
  SimTK::CompliantContactSubsystem contact_;
  SimTK::Force::Gravity forces_gravity_;
  SimTK::MobilizedBody foot_, pole_;
  SimTK::Measure_<SimTK::Vector>::Variable command_;
  const AnkleServo* servo_ = nullptr;  // owned by the force subsystem
  PlantInfo info_;
};

PendulumSimulation::PendulumSimulation(const PendulumPlant& plant, const RandomStreams& random)
    : plant_(plant),
      integrator_(plant.system()),
      heel_noise_(plant.config().load_cell_noise, random.Stream("load_cell.heel")),
      toe_noise_(plant.config().load_cell_noise, random.Stream("load_cell.toe")),
      encoder_noise_(plant.config().encoder_noise, random.Stream("encoder.ankle")) {
  const auto& c = plant.config();
  SimTK::State state = plant.system().getDefaultState();
  // The spheres rest on the floor; the pole leans by the initial angle, its servo holding it.
  plant.foot().setQToFitTranslation(state, Vec3(0, 0, 0));
  plant.pole().setOneQ(state, 0, c.initial_angle);
  SimTK::Vector command(2, 0.0);
  command[0] = c.initial_angle;
  plant.command().setValue(state, command);
  integrator_.setAccuracy(c.accuracy);
  integrator_.setReturnEveryInternalStep(false);
  integrator_.initialize(state);
}

PlantStatus PendulumSimulation::AdvanceTo(double t) {
  try {
    while (integrator_.getTime() < t) {
      integrator_.stepTo(t);
    }
  } catch (const std::exception& e) {
    return {Outcome::kIntegratorFailed, integrator_.getTime(), e.what()};
  }
  if (auto fall = CheckFall(integrator_.getState())) return *fall;
  return {Outcome::kCompleted, integrator_.getTime(), {}};
}

PendulumSimulation::Contacts PendulumSimulation::CalcContacts(const SimTK::State& state) const {
  plant_.system().realize(state, SimTK::Stage::Dynamics);
  Contacts contacts;
  const auto& foot = plant_.foot();
  double moment = 0.0, total = 0.0;
  for (int i = 0; i < plant_.contact().getNumContactForces(state); ++i) {
    const SimTK::ContactForce& force = plant_.contact().getContactForce(state, i);
    // Surface 2 is the foot (the ground's surface was added first); the force on it is upward.
    const Vec3 point = force.getContactPoint();
    const double fz = std::abs(force.getForceOnSurface2()[1][2]);
    const Vec3 local = foot.findStationAtGroundPoint(state, point);
    (local[0] < 0 ? contacts.heel : contacts.toe) += fz;
    moment += point[0] * fz;
    total += fz;
  }
  contacts.zmp_x = total > 0 ? moment / total : foot.getBodyOriginLocation(state)[0];
  return contacts;
}

std::optional<PlantStatus> PendulumSimulation::CheckFall(const SimTK::State& state) {
  const auto& c = plant_.config();
  const double t = state.getTime();
  plant_.system().realize(state, SimTK::Stage::Position);
  const double tilt = plant_.pole().getBodyRotation(state).convertRotationToBodyFixedXYZ()[1];
  if (std::abs(tilt) > c.fall_angle) {
    return PlantStatus{Outcome::kFell, t, "the pole tilted beyond fall_angle"};
  }
  const Contacts contacts = CalcContacts(state);
  const Vec3 com = plant_.matter().calcSystemMassCenterLocationInGround(state);
  const double foot_x = plant_.foot().getBodyOriginLocation(state)[0];
  const bool outside = std::abs(com[0] - foot_x) > c.foot_length / 2;
  const double weight = (c.foot_mass + c.pole_mass) * PendulumPlant::kGravity;
  const bool unloaded = contacts.heel + contacts.toe < 0.01 * weight;
  outside_since_ = outside ? (outside_since_ < 0 ? t : outside_since_) : -1.0;
  unloaded_since_ = unloaded ? (unloaded_since_ < 0 ? t : unloaded_since_) : -1.0;
  if (outside_since_ >= 0 && t - outside_since_ > 0.2) {
    return PlantStatus{Outcome::kFell, t, "the CoM stayed outside the foot for 0.2 s"};
  }
  if (unloaded_since_ >= 0 && t - unloaded_since_ > 0.2) {
    return PlantStatus{Outcome::kFell, t, "the foot lost all contact for 0.2 s"};
  }
  return std::nullopt;
}

SensorSnapshot PendulumSimulation::Sense() {
  const SimTK::State& state = integrator_.getState();
  plant_.system().realize(state, SimTK::Stage::Acceleration);
  const auto& c = plant_.config();
  SensorSnapshot s;
  s.t = state.getTime();
  s.joints.q = Eigen::VectorXd::Constant(1, encoder_noise_.Apply(plant_.pole().getOneQ(state, 0)));
  s.joints.qd = Eigen::VectorXd::Constant(1, plant_.pole().getOneU(state, 0));

  const Contacts contacts = CalcContacts(state);
  const double heel = heel_noise_.Apply(contacts.heel);
  const double toe = toe_noise_.Apply(contacts.toe);
  // Load cells read the floor's push on the foot (the host's ZMP: PlantInfo::force_plates).
  for (auto [name, f] : {std::pair{"heel_load_cell", heel}, std::pair{"toe_load_cell", toe}}) {
    ForceTorqueSample sample;
    sample.sensor = name;
    sample.wrench.force = Eigen::Vector3d(0, 0, f);
    sample.stamp = s.t;
    s.force_torque.push_back(sample);
  }

  const SimTK::MobilizedBody& pole = plant_.pole();
  const SimTK::Rotation R = pole.getBodyRotation(state);
  const SimTK::Quaternion q = R.convertRotationToQuaternion();
  s.imu.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  const Vec3 w = ~R * pole.getBodyAngularVelocity(state);
  s.imu.angular_velocity = Eigen::Vector3d(w[0], w[1], w[2]);
  const Vec3 imu_station(0, 0, c.pole_com_height);
  const Vec3 a = ~R * (pole.findStationAccelerationInGround(state, imu_station) -
                       Vec3(0, 0, -PendulumPlant::kGravity));
  s.imu.specific_force = Eigen::Vector3d(a[0], a[1], a[2]);
  return s;
}

void PendulumSimulation::Command(const JointCommand& command) {
  SimTK::State& state = integrator_.updAdvancedState();
  SimTK::Vector value(2);
  value[0] = command.q[0];
  value[1] = command.qd.size() > 0 ? command.qd[0] : 0.0;
  const SimTK::Vector& current = plant_.command().getValue(state);
  if (value[0] == current[0] && value[1] == current[1]) return;
  plant_.command().setValue(state, value);
  // The servo torque jumps: the integrator must not reuse derivatives from before the change.
  integrator_.reinitialize(SimTK::Stage::Dynamics, false);
}

GroundTruth PendulumSimulation::Truth() {
  const SimTK::State& state = integrator_.getState();
  plant_.system().realize(state, SimTK::Stage::Dynamics);
  GroundTruth truth;
  const Vec3 com = plant_.matter().calcSystemMassCenterLocationInGround(state);
  truth.com = Eigen::Vector3d(com[0], com[1], com[2]);
  truth.zmp = Eigen::Vector2d(CalcContacts(state).zmp_x, 0);
  const Vec3 base = plant_.foot().getBodyOriginLocation(state);
  truth.base_position = Eigen::Vector3d(base[0], base[1], base[2]);
  return truth;
}

void PendulumSimulation::AppendTrace(std::vector<double>* row) {
  const GroundTruth truth = Truth();
  const SimTK::State& state = integrator_.getState();
  row->insert(row->end(), {truth.com.x(), truth.com.y(), truth.com.z(), truth.zmp.x(), truth.zmp.y(),
                           truth.base_position.x(), truth.base_position.z(),
                           plant_.servo().Torque(state)});
}

COUNTERPOISE_REGISTER_PLANT(PendulumPlant, "pendulum",
                            "planar inverted pendulum on a two-point compliant foot (Simbody)");

}  // namespace
}  // namespace counterpoise
