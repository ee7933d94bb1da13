// What a URDF does not say: feet and soles, sensor frames, the hand that holds the payload and
// where the basket is, body sections, servo gains, the initial posture. One YAML file beside each
// URDF (plants/models/<name>.yaml), read strictly like every config.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/framework/config.h"
#include "core/model/robot_description.h"

namespace counterpoise {

struct FootDescription {
  std::string name;                          ///< "left", "right"
  std::string link;                          ///< the foot link (below the ankle sensor)
  std::vector<Eigen::Vector3d> sole_points;  ///< contact points in the foot link frame [m]

  template <class A>
  void Visit(A& a) {
    a("name", name, Doc("foot name").Required());
    a("link", link, Doc("URDF link of the foot").Required());
    a("sole_points", sole_points, Doc("contact points on the sole, foot link frame [m]").Required());
  }
};

/// A 6-axis F/T sensor, mounted in `link`'s frame; everything beyond it (away from the root) is
/// its distal side.
struct SensorDescription {
  std::string name;   ///< e.g. "wrist_right", "ankle_left"
  std::string link;   ///< the link on whose inboard joint the sensor sits (the distal link)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< sensor origin in the link frame
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();       ///< sensor axes relative to the link

  template <class A>
  void Visit(A& a) {
    a("name", name, Doc("sensor name").Required());
    a("link", link, Doc("URDF link just beyond the sensor").Required());
    a("position", position, Doc("sensor origin in the link frame [m]"));
    a("rpy", rpy, Doc("sensor axes relative to the link (roll, pitch, yaw) [rad]"));
  }
};

/// A body section for the MECoM resolver: a chain of joints from the pelvis (or a carrier).
struct SectionDescription {
  std::string name;                 ///< "left_leg", "right_arm", "waist", "head", ...
  std::string kind;                 ///< "leg", "arm", "waist", "head"
  std::vector<std::string> joints;  ///< joint names, from the carrier outward
  std::string end_link;             ///< the section's end frame (foot, hand)
  std::string carrier;              ///< the section that carries it ("" for the pelvis)

  template <class A>
  void Visit(A& a) {
    a("name", name, Doc("section name").Required());
    a("kind", kind, Doc("what the section is").OneOf({"leg", "arm", "waist", "head"}).Required());
    a("joints", joints, Doc("joint names from the carrier outward").Required());
    a("end_link", end_link, Doc("end frame of the section (foot, hand, ...)"));
    a("carrier", carrier, Doc("section that carries this one (empty: the pelvis)"));
  }
};

struct ServoGains {
  std::string pattern;  ///< joint-name glob ("*knee*", "R_*"); the first matching entry wins
  double kp = 1000.0;
  double kd = 10.0;
  double torque_limit = 300.0;

  template <class A>
  void Visit(A& a) {
    a("pattern", pattern, Doc("joint-name glob; the first match wins").Required());
    a("kp", kp, Doc("stiffness [N·m/rad]").Min(0));
    a("kd", kd, Doc("damping [N·m·s/rad]").Min(0));
    a("torque_limit", torque_limit, Doc("[N·m]").Greater(0));
  }
};

/// A hand that can hold payloads, named by its wrist sensor.
struct HandDescription {
  std::string sensor;  ///< the wrist sensor of the hand
  std::string link;    ///< the link payloads are welded to (hand or basket)
  Eigen::Vector3d basket = Eigen::Vector3d::Zero();  ///< basket centre in `link`'s frame [m]

  template <class A>
  void Visit(A& a) {
    a("sensor", sensor, Doc("wrist sensor of the payload hand (which also names the hand)").Required());
    a("link", link, Doc("link the payloads are held by").Required());
    a("basket", basket, Doc("where a payload sits, in that link's frame [m]"));
  }
};

struct ModelDescription {
  std::string urdf;  ///< path of the URDF, relative to this file
  std::string pelvis_link;
  std::string imu_link;
  std::vector<FootDescription> feet;
  std::vector<SensorDescription> sensors;
  /// The hands that can hold payloads; the first is the default hand. Read from `payload_hands`
  /// and from the single `payload_hand` map (which, when given, comes first).
  std::vector<HandDescription> payload_hands;
  HandDescription payload_hand;  ///< as read; empty after loading (it is payload_hands[0] then)
  std::vector<SectionDescription> sections;
  std::vector<ServoGains> servos;
  std::map<std::string, double> initial_posture;  ///< joint → angle; others at 0
  double initial_height = 0.0;  ///< pelvis height so the soles touch the floor; 0: computed

  template <class A>
  void Visit(A& a) {
    a("urdf", urdf, Doc("the robot's URDF, relative to this file (empty: not shipped, give its path)").Path());
    a("pelvis_link", pelvis_link, Doc("the floating base link").Required());
    a("imu_link", imu_link, Doc("link carrying the IMU (usually the pelvis)"));
    a("feet", feet, Doc("feet and their sole contact points").Required());
    a("sensors", sensors, Doc("6-axis F/T sensors at wrists and ankles").Required());
    a("payload_hand", payload_hand, Doc("one payload hand: the first of payload_hands"));
    a("payload_hands", payload_hands, Doc("the hands that can hold payloads, each with its basket point"));
    a("sections", sections, Doc("body sections for the MECoM resolver"));
    a("servos", servos, Doc("per-joint PD gains by joint-name pattern").Required());
    a("initial_posture", initial_posture, Doc("joint angles of the initial posture [rad]"));
    a("initial_height", initial_height, Doc("initial pelvis height [m]; 0: so the soles touch").Min(0));
  }
};

/// A model: its URDF as a RobotDescription and the description file, cross-checked (every link,
/// joint and sensor named exists; every actuated joint has servo gains).
struct RobotModel {
  RobotDescription robot;
  ModelDescription description;
  std::string description_file;
};

/// Loads a model by built-in name ("mahru" → plants/models/mahru.yaml) or by path: a .yaml
/// description, or a .urdf whose description is the .yaml of the same stem in the same folder or
/// a built-in one of that name. Throws InputError with the file, the key or element, and why.
RobotModel LoadRobotModel(const std::string& name_or_path);

/// The folder of the built-in models (plants/models in the source tree or the install prefix).
std::string BuiltinModelDir();

/// Joint-name glob: `*` matches any run of characters, `?` any one character, the rest itself.
bool MatchesGlob(const std::string& pattern, const std::string& text);

/// The servo gains of a joint: the first entry of `servos` whose pattern matches; nullptr if none.
const ServoGains* FindServoGains(const ModelDescription& description, const std::string& joint);

/// The initial posture as joint positions in the order of `model.robot.actuated` (others 0).
Eigen::VectorXd InitialPosture(const RobotModel& model);

/// The root pose that stands the model in posture `q_actuated`: upright, the root above x = y = 0,
/// and the lowest sole point on the floor z = 0 (or, when `initial_height` > 0, the pelvis at that
/// height).
Pose CalcStandingRootPose(const RobotModel& model, const Eigen::VectorXd& q_actuated);

}  // namespace counterpoise
