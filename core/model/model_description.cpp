#include "core/model/model_description.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <set>

#include "core/framework/errors.h"
#include "core/framework/install_layout.h"
#include "core/model/kinematics.h"

namespace counterpoise {

namespace fs = std::filesystem;

std::string BuiltinModelDir() {
  // COUNTERPOISE_MODEL_DIR points at another folder of models; without it, the installed (or
  // built) tree's own.
  if (const char* dir = std::getenv("COUNTERPOISE_MODEL_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  return (DataDir() / "models").string();
}

bool MatchesGlob(const std::string& pattern, const std::string& text) {
  // Greedy matching with one backtrack point: the last '*' seen.
  std::size_t p = 0, t = 0, star = std::string::npos, star_text = 0;
  while (t < text.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == text[t])) {
      ++p;
      ++t;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      star_text = t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++star_text;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

const ServoGains* FindServoGains(const ModelDescription& description, const std::string& joint) {
  for (const auto& servo : description.servos) {
    if (MatchesGlob(servo.pattern, joint)) return &servo;
  }
  return nullptr;
}

Eigen::VectorXd InitialPosture(const RobotModel& model) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.robot.actuated.size()));
  for (const auto& [joint, angle] : model.description.initial_posture) {
    const int i = model.robot.FindActuated(joint);
    CP_CHECK(i >= 0, "initial posture joint '" + joint + "' was checked at load");
    q[i] = angle;
  }
  return q;
}

Pose CalcStandingRootPose(const RobotModel& model, const Eigen::VectorXd& q_actuated) {
  const RobotDescription& robot = model.robot;
  const std::vector<Pose> poses = CalcLinkPoses(robot, q_actuated, Pose());
  Pose root;
  if (model.description.initial_height > 0.0) {
    const int pelvis = robot.FindLink(model.description.pelvis_link);
    CP_CHECK(pelvis >= 0, "pelvis link was checked at load");
    root.translation.z() = model.description.initial_height - poses[pelvis].translation.z();
    return root;
  }
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& foot : model.description.feet) {
    const int link = robot.FindLink(foot.link);
    CP_CHECK(link >= 0, "foot link was checked at load");
    for (const auto& point : foot.sole_points) lowest = std::min(lowest, (poses[link] * point).z());
  }
  CP_CHECK(std::isfinite(lowest), "a model has sole points (checked at load)");
  root.translation.z() = -lowest;
  return root;
}

namespace {

std::string Quote(const std::string& s) { return "'" + s + "'"; }

// Cross-checks a description against its URDF. Every failure goes through ConfigReader::Fail so
// the message carries FILE:LINE:COL of the offending value and its key path.
class ModelChecker {
 public:
  ModelChecker(const ConfigSource& source, const YAML::Node& root, const RobotModel& model)
      : root_(root), reader_(source, root, ""), model_(model),
        urdf_name_(fs::path(model.robot.source).filename().string()) {}

  void Run() {
    const ModelDescription& d = model_.description;
    const RobotDescription& robot = model_.robot;

    const int pelvis = RequireLink("pelvis_link", root_["pelvis_link"], d.pelvis_link);
    // The plant floats the root; the pelvis must move with it rigidly.
    for (int l = pelvis; l != robot.root_link;) {
      const JointDescription& joint = robot.joints[robot.links[l].parent_joint];
      if (joint.moves()) {
        reader_.Fail("pelvis_link", root_["pelvis_link"],
                     "the root link " + Quote(robot.links[robot.root_link].name) +
                         " or a link welded to it by fixed joints",
                     Quote(d.pelvis_link) + ", which moves on joint " + Quote(joint.name));
      }
      l = joint.parent_link;
    }
    if (!d.imu_link.empty()) RequireLink("imu_link", root_["imu_link"], d.imu_link);

    std::set<std::string> foot_names;
    for (std::size_t i = 0; i < d.feet.size(); ++i) {
      const std::string key = "feet[" + std::to_string(i) + "]";
      const YAML::Node node = root_["feet"][i];
      if (!foot_names.insert(d.feet[i].name).second) {
        reader_.Fail(key + ".name", node["name"], "a foot name used once", Quote(d.feet[i].name) + " again");
      }
      RequireLink(key + ".link", node["link"], d.feet[i].link);
      if (d.feet[i].sole_points.size() < 3) {
        reader_.Fail(key + ".sole_points", node["sole_points"], "at least 3 contact points",
                     std::to_string(d.feet[i].sole_points.size()));
      }
    }
    if (d.feet.empty()) reader_.Fail("feet", root_["feet"], "at least one foot", "none");

    std::set<std::string> sensor_names;
    for (std::size_t i = 0; i < d.sensors.size(); ++i) {
      const std::string key = "sensors[" + std::to_string(i) + "]";
      const YAML::Node node = root_["sensors"][i];
      if (!sensor_names.insert(d.sensors[i].name).second) {
        reader_.Fail(key + ".name", node["name"], "a sensor name used once", Quote(d.sensors[i].name) + " again");
      }
      const int link = RequireLink(key + ".link", node["link"], d.sensors[i].link);
      if (link == robot.root_link) {
        reader_.Fail(key + ".link", node["link"], "a link below a joint (the sensor sits on its inboard joint)",
                     "the root link " + Quote(d.sensors[i].link));
      }
    }

    std::set<std::string> hand_sensors;
    auto check_hand = [&](const HandDescription& hand, const std::string& key, const YAML::Node& node) {
      const auto sensor = std::find_if(d.sensors.begin(), d.sensors.end(),
                                       [&](const SensorDescription& s) { return s.name == hand.sensor; });
      if (sensor == d.sensors.end()) {
        reader_.Fail(key + ".sensor", node["sensor"], "the name of one of the sensors", Quote(hand.sensor));
      }
      if (!hand_sensors.insert(hand.sensor).second) {
        reader_.Fail(key + ".sensor", node["sensor"], "a sensor that no other payload hand has",
                     Quote(hand.sensor) + " again");
      }
      const int link = RequireLink(key + ".link", node["link"], hand.link);
      // The wrist sensor must feel the payload: the payload link must lie on its distal side.
      if (!IsInSubtree(robot, robot.FindLink(sensor->link), link)) {
        reader_.Fail(key + ".link", node["link"],
                     "a link at or beyond sensor " + Quote(sensor->name) + "'s link " + Quote(sensor->link),
                     Quote(hand.link));
      }
    };
    if (!d.payload_hand.sensor.empty()) check_hand(d.payload_hand, "payload_hand", root_["payload_hand"]);
    for (std::size_t i = 0; i < d.payload_hands.size(); ++i) {
      check_hand(d.payload_hands[i], "payload_hands[" + std::to_string(i) + "]", root_["payload_hands"][i]);
    }

    std::set<std::string> section_names;
    for (const auto& section : d.sections) section_names.insert(section.name);
    std::set<std::string> seen_sections;
    for (std::size_t i = 0; i < d.sections.size(); ++i) {
      const SectionDescription& section = d.sections[i];
      const std::string key = "sections[" + std::to_string(i) + "]";
      const YAML::Node node = root_["sections"][i];
      if (!seen_sections.insert(section.name).second) {
        reader_.Fail(key + ".name", node["name"], "a section name used once", Quote(section.name) + " again");
      }
      int previous_child = -1;
      for (std::size_t k = 0; k < section.joints.size(); ++k) {
        const std::string joint_key = key + ".joints[" + std::to_string(k) + "]";
        const int j = RequireJoint(joint_key, node["joints"][k], section.joints[k]);
        const JointDescription& joint = robot.joints[j];
        if (previous_child >= 0 && !IsInSubtree(robot, previous_child, joint.parent_link)) {
          reader_.Fail(joint_key, node["joints"][k],
                       "a joint beyond " + Quote(section.joints[k - 1]) + " (joints run from the carrier outward)",
                       Quote(section.joints[k]));
        }
        previous_child = joint.child_link;
      }
      if (!section.end_link.empty()) {
        const int end = RequireLink(key + ".end_link", node["end_link"], section.end_link);
        if (previous_child >= 0 && !IsInSubtree(robot, previous_child, end)) {
          reader_.Fail(key + ".end_link", node["end_link"],
                       "a link beyond the section's last joint " + Quote(section.joints.back()),
                       Quote(section.end_link));
        }
      }
      if (!section.carrier.empty() && (section.carrier == section.name || !section_names.count(section.carrier))) {
        reader_.Fail(key + ".carrier", node["carrier"], "the name of another section (or empty for the pelvis)",
                     Quote(section.carrier));
      }
    }

    for (std::size_t i = 0; i < d.servos.size(); ++i) {
      const auto names = robot.ActuatedNames();
      if (std::none_of(names.begin(), names.end(),
                       [&](const std::string& n) { return MatchesGlob(d.servos[i].pattern, n); })) {
        const std::string key = "servos[" + std::to_string(i) + "].pattern";
        reader_.Fail(key, root_["servos"][i]["pattern"], "a pattern matching a moving joint of " + urdf_name_,
                     Quote(d.servos[i].pattern));
      }
    }
    for (int j : robot.actuated) {
      const std::string& name = robot.joints[j].name;
      if (FindServoGains(d, name) == nullptr) {
        reader_.Fail("servos", root_["servos"], "a servo pattern for every moving joint of " + urdf_name_,
                     "none matching joint " + Quote(name));
      }
    }

    const YAML::Node posture = root_["initial_posture"];
    for (const auto& [name, angle] : d.initial_posture) {
      const std::string key = "initial_posture." + name;
      const YAML::Node value = posture[name];
      const int j = robot.FindJoint(name);
      if (j < 0) reader_.Fail(key, KeyNode(posture, name), "a joint of " + urdf_name_, Quote(name));
      const JointDescription& joint = robot.joints[j];
      if (!joint.moves()) {
        reader_.Fail(key, KeyNode(posture, name), "a moving joint", "fixed joint " + Quote(name));
      }
      if (angle < joint.lower || angle > joint.upper) {
        reader_.Fail(key, value,
                     "an angle within the joint's limits [" + detail::FormatDouble(joint.lower) + ", " +
                         detail::FormatDouble(joint.upper) + "]",
                     detail::FormatDouble(angle));
      }
    }
    // Joints the posture leaves out start at 0, which must be allowed too.
    for (int j : robot.actuated) {
      const JointDescription& joint = robot.joints[j];
      if (d.initial_posture.count(joint.name) == 0 && (0.0 < joint.lower || 0.0 > joint.upper)) {
        reader_.Fail("initial_posture", posture.IsDefined() ? posture : root_,
                     "an angle for joint " + Quote(joint.name) + ", whose limits [" +
                         detail::FormatDouble(joint.lower) + ", " + detail::FormatDouble(joint.upper) +
                         "] exclude the default 0",
                     "none");
      }
    }
  }

 private:
  static YAML::Node KeyNode(const YAML::Node& map, const std::string& key) {
    for (const auto& item : map) {
      if (item.first.Scalar() == key) return item.first;
    }
    return map;
  }

  int RequireLink(const std::string& key, const YAML::Node& node, const std::string& name) const {
    const int link = model_.robot.FindLink(name);
    if (link < 0) reader_.Fail(key, node, "a link of " + urdf_name_, Quote(name));
    return link;
  }

  int RequireJoint(const std::string& key, const YAML::Node& node, const std::string& name) const {
    const int joint = model_.robot.FindJoint(name);
    if (joint < 0) reader_.Fail(key, node, "a joint of " + urdf_name_, Quote(name));
    return joint;
  }

  const YAML::Node root_;
  ConfigReader reader_;
  const RobotModel& model_;
  std::string urdf_name_;
};

bool HasExtension(const fs::path& path, std::initializer_list<const char*> extensions) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return std::any_of(extensions.begin(), extensions.end(), [&](const char* e) { return ext == e; });
}

std::string ListBuiltinModels() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(BuiltinModelDir(), ec)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  std::string text;
  for (const auto& n : names) text += (text.empty() ? "" : ", ") + n;
  return text.empty() ? "none" : text;
}

}  // namespace

RobotModel LoadRobotModel(const std::string& name_or_path) {
  const fs::path given(name_or_path);
  std::error_code ec;
  fs::path description_file;
  std::string urdf_override;
  if (HasExtension(given, {".yaml", ".yml"})) {
    description_file = given;
  } else if (HasExtension(given, {".urdf"})) {
    if (!fs::exists(given, ec)) {
      // A folder on the way that cannot be searched is not the same as a missing file.
      if (ec && ec != std::errc::no_such_file_or_directory) {
        throw InputError(name_or_path + ": cannot be read: " + ec.message());
      }
      throw InputError(name_or_path + ": no such file (expected a URDF)");
    }
    urdf_override = given.string();
    const fs::path beside = fs::path(given).replace_extension(".yaml");
    const fs::path builtin = fs::path(BuiltinModelDir()) / (given.stem().string() + ".yaml");
    if (fs::exists(beside, ec)) {
      description_file = beside;
    } else if (fs::exists(builtin, ec)) {
      description_file = builtin;
    } else {
      throw InputError(name_or_path + ": no model description for this URDF: expected " + beside.string() +
                       " or the built-in " + builtin.string());
    }
  } else if (given.has_parent_path() || given.has_extension()) {
    throw InputError(name_or_path + ": expected a built-in model name (" + ListBuiltinModels() +
                     "), a .yaml model description or a .urdf, found neither");
  } else {
    description_file = fs::path(BuiltinModelDir()) / (name_or_path + ".yaml");
    if (!fs::exists(description_file, ec)) {
      throw InputError("model '" + name_or_path + "': expected a built-in model (" + ListBuiltinModels() +
                       " in " + BuiltinModelDir() + ") or a path to a .yaml or .urdf, found none of that name");
    }
  }

  RobotModel model;
  model.description_file = description_file.string();
  const YAML::Node root = LoadYamlFile(model.description_file);
  const ConfigSource source(model.description_file, description_file.parent_path());
  model.description = ReadConfig<ModelDescription>(source, root, "");
  if (!urdf_override.empty()) {
    model.description.urdf = urdf_override;
  } else if (model.description.urdf.empty()) {
    ConfigReader(source, root, "")
        .FailMissing("urdf", "the path of the URDF: this model's URDF is not shipped, so load the model "
                             "by the URDF's own path (its description is found by name)");
  }
  if (urdf_override.empty() && !fs::exists(model.description.urdf, ec)) {
    ConfigReader(source, root, "")
        .Fail("urdf", root["urdf"], "the path of an existing URDF file", Quote(model.description.urdf));
  }
  model.robot = LoadUrdf(model.description.urdf);
  ModelChecker(source, root, model).Run();
  // The single payload_hand map of a description is its first payload hand.
  ModelDescription& d = model.description;
  if (!d.payload_hand.sensor.empty()) {
    d.payload_hands.insert(d.payload_hands.begin(), d.payload_hand);
    d.payload_hand = HandDescription();
  }
  return model;
}

}  // namespace counterpoise
