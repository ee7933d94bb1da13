// `pole`: a pole on a servoed pin to the ground, in Simbody. The smallest plant plugin: one joint,
// its encoder and its servo, ground truth for the trace; no feet, so no measured ZMP.
#include <Simbody.h>

#include <algorithm>

#include "core/framework/registry.h"

namespace {

using counterpoise::Doc;
using SimTK::Vec3;

struct PoleConfig {
  double mass = 5.0;         // [kg]
  double com_height = 0.5;   // above the pin [m]
  double initial_angle = 0.1;
  double kp = 400.0;         // [N·m/rad]
  double kd = 20.0;          // [N·m·s/rad]

  template <class A>
  void Visit(A& a) {
    a("mass", mass, Doc("[kg]").Greater(0));
    a("com_height", com_height, Doc("mass centre above the pin [m]").Greater(0));
    a("initial_angle", initial_angle, Doc("pin angle at the start [rad]").Min(-1).Max(1));
    a("kp", kp, Doc("servo stiffness [N·m/rad]").Min(0));
    a("kd", kd, Doc("servo damping [N·m·s/rad]").Min(0));
  }
};

// Servo torque from the command held in a discrete variable of the state.
class Servo : public SimTK::Force::Custom::Implementation {
 public:
  Servo(const SimTK::MobilizedBody& pin, const SimTK::Measure_<SimTK::Vector>::Variable& command, double kp,
        double kd)
      : pin_(pin), command_(command), kp_(kp), kd_(kd) {}
  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>&, SimTK::Vector_<Vec3>&,
                 SimTK::Vector& mobility_forces) const override {
    const SimTK::Vector& cmd = command_.getValue(state);
    pin_.applyOneMobilityForce(
        state, 0, kp_ * (cmd[0] - pin_.getOneQ(state, 0)) + kd_ * (cmd[1] - pin_.getOneU(state, 0)),
        mobility_forces);
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State&) const override { return 0; }

 private:
  SimTK::MobilizedBody pin_;
  SimTK::Measure_<SimTK::Vector>::Variable command_;
  double kp_, kd_;
};

class PolePlant;

class PoleSimulation final : public counterpoise::PlantSimulation {
 public:
  explicit PoleSimulation(const PolePlant& plant);
  double time() const override { return integrator_.getTime(); }
  counterpoise::PlantStatus AdvanceTo(double t) override;
  counterpoise::SensorSnapshot Sense() override;
  void Command(const counterpoise::JointCommand& command) override;
  counterpoise::GroundTruth Truth() override;
  void AppendTrace(std::vector<double>* row) override;

 private:
  const PolePlant& plant_;
  SimTK::RungeKuttaMersonIntegrator integrator_;
};

class PolePlant final : public counterpoise::Plant {
 public:
  using Config = PoleConfig;

  explicit PolePlant(const Config& config) : config_(config), matter_(system_), forces_(system_) {
    SimTK::Force::Gravity(forces_, matter_, -SimTK::ZAxis, 9.81);
    // A pin about the world y axis, the pole along z above it.
    const SimTK::Rotation pin_axis(-SimTK::Pi / 2, SimTK::XAxis);
    const Vec3 com(0, 0, config.com_height);
    SimTK::Body::Rigid body(SimTK::MassProperties(
        config.mass, com, config.mass * SimTK::UnitInertia::cylinderAlongZ(0.05, 0.1).shiftFromCentroid(-com)));
    pin_ = SimTK::MobilizedBody::Pin(matter_.Ground(), SimTK::Transform(pin_axis), body,
                                     SimTK::Transform(pin_axis));
    command_ = SimTK::Measure_<SimTK::Vector>::Variable(forces_, SimTK::Stage::Dynamics, SimTK::Vector(2, 0.0));
    SimTK::Force::Custom(forces_, new Servo(pin_, command_, config.kp, config.kd));
    system_.realizeTopology();
    info_.joint_names = {"pin"};
    info_.initial_q = Eigen::VectorXd::Constant(1, config.initial_angle);
  }

  const counterpoise::PlantInfo& info() const override { return info_; }
  std::vector<std::string> TraceColumns() const override { return {"true_com_x", "true_com_z"}; }
  std::unique_ptr<counterpoise::PlantSimulation> AllocateState(const counterpoise::RunContext&) const override {
    return std::make_unique<PoleSimulation>(*this);
  }

  const Config& config() const { return config_; }
  const SimTK::MultibodySystem& system() const { return system_; }
  const SimTK::SimbodyMatterSubsystem& matter() const { return matter_; }
  const SimTK::MobilizedBody& pin() const { return pin_; }
  const SimTK::Measure_<SimTK::Vector>::Variable& command() const { return command_; }

 private:
  Config config_;
  SimTK::MultibodySystem system_;
  SimTK::SimbodyMatterSubsystem matter_;
  SimTK::GeneralForceSubsystem forces_;
  SimTK::MobilizedBody pin_;
  SimTK::Measure_<SimTK::Vector>::Variable command_;
  counterpoise::PlantInfo info_;
};

PoleSimulation::PoleSimulation(const PolePlant& plant) : plant_(plant), integrator_(plant.system()) {
  SimTK::State state = plant.system().getDefaultState();
  plant.pin().setOneQ(state, 0, plant.config().initial_angle);
  SimTK::Vector command(2, 0.0);
  command[0] = plant.config().initial_angle;
  plant.command().setValue(state, command);
  integrator_.setAccuracy(1e-5);
  integrator_.initialize(state);
}

counterpoise::PlantStatus PoleSimulation::AdvanceTo(double t) {
  try {
    while (integrator_.getTime() < t) integrator_.stepTo(t);
  } catch (const std::exception& e) {
    return {counterpoise::Outcome::kIntegratorFailed, integrator_.getTime(), e.what()};
  }
  return {counterpoise::Outcome::kCompleted, integrator_.getTime(), {}};
}

counterpoise::SensorSnapshot PoleSimulation::Sense() {
  const SimTK::State& state = integrator_.getState();
  counterpoise::SensorSnapshot s;
  s.t = state.getTime();
  s.joints.q = Eigen::VectorXd::Constant(1, plant_.pin().getOneQ(state, 0));
  s.joints.qd = Eigen::VectorXd::Constant(1, plant_.pin().getOneU(state, 0));
  return s;
}

void PoleSimulation::Command(const counterpoise::JointCommand& command) {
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

counterpoise::GroundTruth PoleSimulation::Truth() {
  const SimTK::State& state = integrator_.getState();
  plant_.system().realize(state, SimTK::Stage::Position);
  const Vec3 com = plant_.matter().calcSystemMassCenterLocationInGround(state);
  counterpoise::GroundTruth truth;
  truth.com = Eigen::Vector3d(com[0], com[1], com[2]);
  return truth;
}

void PoleSimulation::AppendTrace(std::vector<double>* row) {
  const counterpoise::GroundTruth truth = Truth();
  row->insert(row->end(), {truth.com.x(), truth.com.z()});
}

COUNTERPOISE_REGISTER_PLANT(PolePlant, "pole", "a pole on a servoed pin to the ground (Simbody), out of tree");

}  // namespace
