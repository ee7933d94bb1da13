// The `simbody_humanoid` plant's config keys. Separate because the keys change with what a user
// may set, not with how the plant simulates it; every part of the plant reads its section.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/framework/config.h"
#include "core/framework/sensor_noise.h"
#include "core/model/model_description.h"
#include "core/sensing/sensor_faults.h"
#include "plants/humanoid/stiction_contact.h"
#include "plants/humanoid/time_stepper.h"

namespace counterpoise::humanoid {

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

// Empty when the schedule is consistent, else what is wrong with it (payloads.cpp).
std::string CheckSchedule(const std::vector<PayloadEventConfig>& events);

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
  NoiseConfig ft_force, ft_torque, encoder, encoder_velocity, gyro, accelerometer, imu_tilt;

  template <class A>
  void Visit(A& a) {
    a("ft_force", ft_force, Doc("every F/T sensor's force axes [N]"));
    a("ft_torque", ft_torque, Doc("every F/T sensor's torque axes [N·m]"));
    a("encoder", encoder, Doc("joint positions [rad]"));
    a("encoder_velocity", encoder_velocity, Doc("joint velocities [rad/s]"));
    a("gyro", gyro, Doc("IMU angular velocity [rad/s]"));
    a("accelerometer", accelerometer, Doc("IMU specific force [m/s²]"));
    a("imu_tilt", imu_tilt,
      Doc("error of the IMU's orientation about each horizontal world axis, the tilt its attitude "
          "filter gets wrong (docs/faults.md, \"Realism\") [rad]"));
  }
};

struct FallConfig {
  double outside_time = 0.2;
  double lost_contact_time = 0.2;
  double lift_height = 0.02;
  double pelvis_drop = 0.25;
  double max_tilt = 0.5;

  template <class A>
  void Visit(A& a) {
    a("outside_time", outside_time,
      Doc("the CoM's ground projection outside the support polygon this long is a fall; 0: off, for "
          "walking, where the CoM leaves the stance foot by design [s]").Min(0));
    a("lost_contact_time", lost_contact_time,
      Doc("no sole touching the floor for this long is a fall (one foot lifted is not) [s]").Greater(0));
    a("lift_height", lift_height,
      Doc("a foot whose lowest sole point is higher than this no longer counts in the support polygon [m]").Greater(0));
    a("pelvis_drop", pelvis_drop, Doc("the pelvis this far below its initial height is a fall [m]").Greater(0));
    a("max_tilt", max_tilt,
      Doc("the pelvis tilted this far from its initial orientation's vertical is a fall: well past any "
          "lean a standing or walking robot recovers from, so it sets when a fall is declared, not "
          "whether [rad]").Greater(0));
  }
};

// Realism of the drives, by joint-name pattern (docs/faults.md, "Realism"). Each is given relative
// to the joint's servo, so one preset means the same on any humanoid.
struct JointElasticityConfig {
  std::string pattern;
  double stiffness_ratio = 5.0;
  double damping_ratio = 0.05;
  double rotor_frequency = 20.0;
  std::string encoder = "motor";

  template <class A>
  void Visit(A& a) {
    a("pattern", pattern, Doc("joint-name glob; the first matching entry wins").Required());
    a("stiffness_ratio", stiffness_ratio,
      Doc("stiffness of the transmission between motor and link over the servo's position gain kp [-]")
          .Greater(0));
    a("damping_ratio", damping_ratio,
      Doc("damping of the transmission as a fraction of critical damping of the rotor on it [-]").Min(0));
    a("rotor_frequency", rotor_frequency,
      Doc("sets the rotor's reflected inertia B = kp/(2π·rotor_frequency)²: the frequency at which "
          "the rotor would swing on the servo's kp alone [Hz]")
          .Greater(0));
    a("encoder", encoder,
      Doc("where the joint's encoder sits, and so what the servo and the host read: the motor's "
          "side of the spring or the link's").OneOf({"motor", "link"}));
  }
};

struct TorqueLagConfig {
  std::string pattern;
  double time_constant = 0.001;

  template <class A>
  void Visit(A& a) {
    a("pattern", pattern, Doc("joint-name glob; the first matching entry wins").Required());
    a("time_constant", time_constant,
      Doc("the torque the actuator delivers follows the servo's command with this first-order lag [s]")
          .Greater(0));
  }
};

// A compliant layer under every sole, in series with the floor contact (docs/faults.md, "Realism").
struct SoleLayerConfig {
  double compression = 0.0;
  double damping_ratio = 0.1;
  double shear_ratio = 1.0 / 3.0;
  double mass_fraction = 0.1;

  template <class A>
  void Visit(A& a) {
    a("compression", compression,
      Doc("static compression of the layer with the robot's weight shared by both feet; sets its "
          "stiffness; 0: no layer [m]").Min(0).Max(0.05));
    a("damping_ratio", damping_ratio,
      Doc("damping of the robot bouncing, swaying and rocking on its soles, each as a fraction of "
          "critical [-]").Min(0));
    a("shear_ratio", shear_ratio,
      Doc("shear over compression stiffness of the layer (rubber: G/E = 1/3) [-]").Greater(0));
    a("mass_fraction", mass_fraction,
      Doc("part of the foot link's mass that is the sole plate under the layer [-]").Greater(0).Max(0.5));
  }
};

// Feet on a hard floor: with E = 1e9 and 1 cm spheres a standing robot sinks well under a
// millimetre (a soft 2e6 floor lets it sink by centimetres and rock on it).
inline StictionContactConfig HardFloor() {
  StictionContactConfig c;
  c.stiffness = 1e9;
  return c;
}

struct HumanoidConfig {
  std::string model = "mahru";
  std::string integrator = "linearly_implicit_bdf2";
  std::string command_interpolation = "first_order_hold";
  double accuracy = 1e-4;
  double max_step = 0.0;
  int max_steps = 0;
  double sphere_radius = 0.01;
  StictionContactConfig contact = HardFloor();
  double contact_damping_ratio = 1.0;
  std::vector<ServoGains> servos;
  std::vector<std::string> hands;
  std::vector<PayloadEventConfig> payloads;
  PushConfig push;
  HumanoidNoiseConfig noise;
  int latency_ticks = 0;
  std::vector<JointElasticityConfig> joint_elasticity;
  std::vector<TorqueLagConfig> torque_lag;
  SoleLayerConfig sole_layer;
  SensorFaultsConfig faults;
  FallConfig fall;

  template <class A>
  void Visit(A& a) {
    a("model", model, Doc("a built-in model name (mahru, jvrc1) or a .urdf/.yaml path").NameOrPath());
    a("integrator", integrator,
      Doc("time integrator: BDF2 or Euler from a linearly implicit step checked by Newton's iteration, one "
          "step a tick; SUNDIALS CVODE (BDF, Newton, dense); or one of Simbody's (docs/integrators.md)")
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
    a("contact_damping_ratio", contact_damping_ratio,
      Doc("damping ratio of each sole sphere's vertical mode under an equal share of the robot's weight; "
          "sets contact.dissipation to 2·ratio/sqrt(1.5·g·δ0), δ0 that share's penetration, so that a "
          "landing does not rebound (docs/contact.md); 0: contact.dissipation as given").Min(0));
    a.Check(contact_damping_ratio == 0.0 || contact.dissipation == HardFloor().dissipation, "contact_damping_ratio",
            "contact_damping_ratio or contact.dissipation, not both: contact_damping_ratio sets the dissipation "
            "(give contact_damping_ratio: 0 with contact.dissipation)");
    a("servos", servos, Doc("servo gains that take precedence over the model's, by joint-name pattern"));
    a("hands", hands,
      Doc("the model's payload hands in use, by wrist sensor: each has its own wrist log and estimate, "
          "and its place in the augmented CoM (empty: the model's first payload hand)"));
    a("payloads", payloads, Doc("objects put into and taken out of the baskets"));
    a.Check(CheckSchedule(payloads).empty(), "payloads", CheckSchedule(payloads));
    a("push", push, Doc("an external force on the pelvis"));
    a("noise", noise, Doc("sensor noise"));
    a("latency_ticks", latency_ticks,
      Doc("every reading (encoders, IMU, F/T) reaches the host this many control ticks after it was "
          "measured; the F/T stamps keep the time of measurement (docs/faults.md, \"Realism\")").Min(0).Max(1000));
    a("joint_elasticity", joint_elasticity,
      Doc("a spring between motor and link, as in a harmonic drive, by joint-name pattern; joints "
          "matching none are rigid (docs/faults.md, \"Realism\")"));
    a("torque_lag", torque_lag,
      Doc("a first-order lag between the servo's torque command and the torque delivered, by "
          "joint-name pattern; joints matching none have none (docs/faults.md, \"Realism\")"));
    a("sole_layer", sole_layer, Doc("a compliant layer under the soles (docs/faults.md, \"Realism\")"));
    a("faults", faults, Doc("sensor faults and bumps injected into the run, seeded (docs/faults.md)"));
    a("fall", fall, Doc("what counts as a fall"));
  }
};

}  // namespace counterpoise::humanoid
