// `counterpoise model`: a model loaded into the controller's robot model, printed as JSON — how a
// user checks that a URDF loaded as intended, and how the model is compared with other libraries.
// A .urdf is read alone: mass, CoM and CoM Jacobian need no description file (no feet, no
// sensors), with the floating base at the URDF's root link, at the origin.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/cli/commands.h"
#include "core/framework/config.h"
#include "core/model/kinematics.h"
#include "core/model/model_description.h"
#include "core/model/robot_description.h"

namespace counterpoise::cli {

void AddModelCommands(CLI::App& app, std::vector<Command>* commands) {
  struct Options {
    std::string model;
    std::vector<std::string> angles;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* model = app.add_subcommand("model", "load a model (built-in name, description or URDF) and print its mass, CoM and CoM Jacobian");
  model->add_option("model", o->model,
                    "a built-in model name (a description in the models folder), a .yaml description or any .urdf (read alone, no description needed)")
      ->required();
  model->add_option("--q", o->angles, "a joint angle, NAME=ANGLE [rad]; joints not named are at 0")
      ->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  model->add_flag("--json", o->json, "print one JSON object (the only output format)");
  commands->push_back({model, [o] {
    const bool urdf = std::filesystem::path(o->model).extension() == ".urdf";
    const RobotDescription robot = urdf ? LoadUrdf(o->model) : LoadRobotModel(o->model).robot;
    const KinematicModel km(robot);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(km.num_joints());
    for (const auto& text : o->angles) {
      const auto eq = text.find('=');
      const std::string name = text.substr(0, eq);
      const int j = eq == std::string::npos ? -1 : robot.FindActuated(name);
      if (j < 0) {
        throw InputError("--q " + text + ": expected NAME=ANGLE with NAME a moving joint of " + o->model +
                         ", found " + (eq == std::string::npos ? "no '='" : "no joint '" + name + "'"));
      }
      const std::string value = text.substr(eq + 1);
      char* end = nullptr;
      const double angle = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(angle)) {
        throw InputError("--q " + text + ": expected a finite angle in radians, found '" + value + "'");
      }
      const JointDescription& joint = robot.joints[robot.actuated[j]];
      if (angle < joint.lower || angle > joint.upper) {
        throw InputError("--q " + text + ": expected an angle within the URDF limits of '" + name + "' [" +
                         detail::FormatDouble(joint.lower) + ", " + detail::FormatDouble(joint.upper) +
                         "], found " + detail::FormatDouble(angle));
      }
      q[j] = angle;
    }
    KinematicData data(km);
    UpdateKinematics(km, q, Pose(), &data);
    UpdateCenterOfMass(km, {}, &data);
    nlohmann::json out;
    out["model"] = robot.name;
    out["source"] = robot.source;
    out["joints"] = robot.ActuatedNames();
    nlohmann::json masses;
    for (const auto& link : robot.links) masses[link.name] = link.inertial ? link.inertial->mass : 0.0;
    out["mass"] = masses;
    out["total_mass"] = data.mass;
    out["com"] = {data.com.x(), data.com.y(), data.com.z()};
    nlohmann::json jac = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) {
      std::vector<double> row(km.num_joints());
      for (int j = 0; j < km.num_joints(); ++j) row[j] = data.com_jacobian(r, j);
      jac.push_back(row);
    }
    out["com_jacobian"] = jac;
    std::cout << out.dump(2) << "\n";
    return 0;
  }});
}

}  // namespace counterpoise::cli
