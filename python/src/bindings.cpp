// The extension module of the Python package: the framework's entry points as the command line
// calls them, in-process, and the types a Python estimator exchanges (docs/python.md). The
// package's counterpoise/__init__.py gives them their Python shape.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/experiment/experiment.h"
#include "core/experiment/log_estimation.h"
#include "core/experiment/runner.h"
#include "core/framework/errors.h"
#include "core/framework/plugin_loader.h"
#include "core/framework/plugin_registration.h"
#include "core/framework/registry.h"
#include "core/model/kinematics.h"
#include "core/model/model_description.h"
#include "core/model/robot_description.h"
#include "python/src/python_estimator.h"

namespace py = pybind11;

namespace counterpoise::python {
namespace {

void EnsureComponents() {
  LoadBuiltinComponents();
  if (!counterpoise::detail::BuiltinRegistrationErrors().empty()) {
    throw std::logic_error("internal error: " + counterpoise::detail::BuiltinRegistrationErrors().front());
  }
}

// The `.py` plugins of an experiment's `plugins:` (core/framework/plugin_loader.h).
void LoadPythonPlugin(const std::string& path) {
  py::gil_scoped_acquire gil;
  const int before = RegisteredCount();
  SetOrigin(path);
  try {
    py::module_::import("runpy").attr("run_path")(path, py::arg("run_name") = "counterpoise_plugin");
  } catch (py::error_already_set& e) {
    SetOrigin("python");
    throw InputError("plugin " + path + " refused: " + DescribePythonError(e));
  }
  SetOrigin("python");
  if (RegisteredCount() == before) {
    throw InputError("plugin " + path + " refused: it registers no estimator (counterpoise.register_estimator)");
  }
}

// An experiment from a file, or from YAML text (a dict the package wrote as JSON) read as if it
// were a file in the working directory.
ExperimentConfig Load(const std::string& file, const std::string& text, const std::vector<std::string>& overrides) {
  EnsureComponents();
  if (text.empty()) return LoadExperiment(file, overrides);
  YAML::Node root = ParseYaml(text, file);
  ConfigSource source(file, std::filesystem::current_path());
  for (const auto& override_text : overrides) {
    const auto [key, value] = ParseOverride(override_text);
    ApplyOverride(root, key, value);
    source.AddOverride(key, override_text);
  }
  ExperimentConfig config = ReadExperiment(root, source);
  config.source_file = file;
  return config;
}

py::dict Run(const std::string& file, const std::string& text, const std::vector<std::string>& overrides,
             const std::string& out, const std::string& command_line) {
  RunSummary summary;
  {
    py::gil_scoped_release release;  // a Python estimator takes it back on each sample
    const ExperimentConfig config = Load(file, text, overrides);
    RunOptions options;
    options.out_dir = out;
    options.command_line = command_line;
    summary = RunExperiment(config, options);
  }
  py::dict result;
  result["folder"] = summary.dir.string();
  result["status"] = summary.status;
  result["outcome"] = ToString(summary.outcome);
  result["message"] = summary.message;
  result["exit_code"] = summary.exit_code();
  return result;
}

std::string Validate(const std::string& file, const std::string& text, const std::vector<std::string>& overrides) {
  py::gil_scoped_release release;
  const ExperimentConfig config = Load(file, text, overrides);
  BuildComponents(config);
  return file + ": valid (plant " + config.plant.type + ", estimator " + config.estimator.type + ", controller " +
         config.controller.type + ")";
}

template <class Interface>
void ListComponents(py::list* out) {
  for (const auto& name : GetRegistry<Interface>().Names()) {
    const auto& entry = *GetRegistry<Interface>().Find(name);
    py::list keys;
    for (const auto& key : entry.list_keys()) {
      py::dict k;
      k["key"] = key.key;
      k["type"] = key.type;
      k["default"] = key.default_text;
      k["allowed"] = key.constraints;
      k["doc"] = key.doc;
      keys.append(k);
    }
    py::dict item;
    item["kind"] = ComponentTraits<Interface>::kKind;
    item["name"] = entry.name;
    item["description"] = entry.description;
    item["origin"] = entry.origin;
    item["keys"] = keys;
    out->append(item);
  }
}

py::list Plugins() {
  EnsureComponents();
  py::list out;
  ListComponents<Plant>(&out);
  ListComponents<PayloadEstimator>(&out);
  ListComponents<BalanceController>(&out);
  return out;
}

// `counterpoise model` in-process: q maps joint names to angles [rad], joints not named at 0.
py::dict Model(const std::string& model, const std::map<std::string, double>& angles) {
  const bool urdf = std::filesystem::path(model).extension() == ".urdf";
  const RobotDescription robot = urdf ? LoadUrdf(model) : LoadRobotModel(model).robot;
  const KinematicModel km(robot);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(km.num_joints());
  for (const auto& [name, angle] : angles) {
    const int j = robot.FindActuated(name);
    if (j < 0) throw InputError("q['" + name + "']: expected a moving joint of " + model + ", found no joint '" + name + "'");
    if (!std::isfinite(angle)) throw InputError("q['" + name + "']: expected a finite angle in radians, found " + counterpoise::detail::FormatDouble(angle));
    const JointDescription& joint = robot.joints[robot.actuated[j]];
    if (angle < joint.lower || angle > joint.upper) {
      throw InputError("q['" + name + "']: expected an angle within the URDF limits of '" + name + "' [" +
                       counterpoise::detail::FormatDouble(joint.lower) + ", " +
                       counterpoise::detail::FormatDouble(joint.upper) + "], found " +
                       counterpoise::detail::FormatDouble(angle));
    }
    q[j] = angle;
  }
  KinematicData data(km);
  UpdateKinematics(km, q, Pose(), &data);
  UpdateCenterOfMass(km, {}, &data);
  std::map<std::string, double> masses;
  for (const auto& link : robot.links) masses[link.name] = link.inertial ? link.inertial->mass : 0.0;
  py::dict out;
  out["model"] = robot.name;
  out["joints"] = robot.ActuatedNames();
  out["link_masses"] = masses;
  out["mass"] = data.mass;
  out["com"] = Eigen::Vector3d(data.com);
  out["com_jacobian"] = Eigen::MatrixXd(data.com_jacobian);
  return out;
}

py::dict Estimate(const std::string& type, const std::string& log, const std::vector<std::string>& overrides) {
  LogEstimation result;
  {
    py::gil_scoped_release release;
    EnsureComponents();
    result = EstimateWristLog(type, overrides, log);
  }
  const auto& estimates = result.replay.estimates;
  const Eigen::Index n = static_cast<Eigen::Index>(estimates.size());
  Eigen::VectorXd t(n), mass(n);
  Eigen::MatrixXd com(n, 3);
  std::vector<bool> valid(estimates.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    t[i] = estimates[i].t;
    mass[i] = estimates[i].estimate.mass;
    com.row(i) = estimates[i].estimate.com.transpose();
    valid[i] = estimates[i].estimate.valid;
  }
  py::dict out;
  out["t"] = t;
  out["mass"] = mass;
  out["com"] = com;
  out["valid"] = valid;
  out["dropouts"] = result.log.dropouts;
  out["mean_update_us"] = result.replay.mean_update_us;
  out["max_update_us"] = result.replay.max_update_us;
  return out;
}

}  // namespace
}  // namespace counterpoise::python

PYBIND11_MODULE(_counterpoise, m) {
  using namespace counterpoise;
  using counterpoise::python::PythonSample;
  m.doc() = "Counterpoise's framework, in-process (see the counterpoise package)";

  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<RunError>(m, "RunError", PyExc_RuntimeError);

  py::class_<PayloadEstimate>(m, "PayloadEstimate", "what an estimator believes the hand holds, beyond the known tool")
      .def(py::init([](double mass, const Eigen::Vector3d& com, bool valid, std::optional<Eigen::Matrix3d> inertia,
                       const Eigen::Vector3i& com_observed) {
             PayloadEstimate e;
             e.mass = mass;
             e.com = com;
             e.valid = valid;
             e.has_inertia = inertia.has_value();
             if (inertia) e.inertia = *inertia;
             e.com_observed = com_observed;
             return e;
           }),
           py::arg("mass"), py::arg("com") = Eigen::Vector3d::Zero(), py::arg("valid") = true,
           py::arg("inertia") = py::none(), py::arg("com_observed") = Eigen::Vector3i::Zero())
      .def_readwrite("mass", &PayloadEstimate::mass, "[kg]")
      .def_readwrite("com", &PayloadEstimate::com, "CoM in the wrist-sensor frame [m]")
      .def_readwrite("valid", &PayloadEstimate::valid)
      .def_readwrite("com_observed", &PayloadEstimate::com_observed, "1 where that CoM axis was observed")
      .def_property_readonly("inertia", [](const PayloadEstimate& e) -> py::object {
        return e.has_inertia ? py::cast(e.inertia) : py::none();
      })
      .def("__repr__", [](const PayloadEstimate& e) {
        return "PayloadEstimate(mass=" + counterpoise::detail::FormatDouble(e.mass) + ", valid=" +
               (e.valid ? "True" : "False") + ")";
      });

  py::class_<PythonSample>(m, "WristSample", "one screened wrist sample, sensor frame (docs/writing-an-estimator.md)")
      .def_property_readonly("t", [](const PythonSample& s) { return s.sample.t; }, "[s]")
      .def_property_readonly("force", [](const PythonSample& s) { return s.sample.wrench.force; }, "[N]")
      .def_property_readonly("torque", [](const PythonSample& s) { return s.sample.wrench.torque; }, "[N m]")
      .def_property_readonly("gravity", [](const PythonSample& s) { return s.sample.gravity; }, "[m/s^2]")
      .def_property_readonly("accel", [](const PythonSample& s) { return s.sample.accel; }, "[m/s^2], gravity excluded")
      .def_property_readonly("omega", [](const PythonSample& s) { return s.sample.omega; }, "[rad/s]")
      .def_property_readonly("alpha", [](const PythonSample& s) { return s.sample.alpha; }, "[rad/s^2]")
      .def_property_readonly("has_motion", [](const PythonSample& s) { return s.sample.has_motion; })
      .def_property_readonly("tool_mass", [](const PythonSample& s) { return s.tool_mass; }, "[kg], nan if unknown")
      .def_property_readonly("tool_com", [](const PythonSample& s) { return s.tool_com; }, "[m]")
      .def_property_readonly("tool_inertia", [](const PythonSample& s) { return s.tool_inertia; }, "[kg m^2]");

  m.def("register_estimator", &counterpoise::python::RegisterEstimator, py::arg("name"), py::arg("cls"),
        py::arg("config"), py::arg("description"), py::arg("needs_motion"));
  m.def("run", &counterpoise::python::Run);
  m.def("validate", &counterpoise::python::Validate);
  m.def("plugins", &counterpoise::python::Plugins);
  m.def("model", &counterpoise::python::Model);
  m.def("estimate", &counterpoise::python::Estimate);
  m.def("load_plugin", [](const std::string& path) {
    py::gil_scoped_release release;
    LoadPlugin(path);
  });
  m.def("loaded_plugins", &LoadedPlugins);

  SetScriptPluginLoader(&counterpoise::python::LoadPythonPlugin);
}
