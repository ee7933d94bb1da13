#include "python/src/python_estimator.h"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "core/framework/errors.h"
#include "core/framework/plugin_loader.h"
#include "core/framework/registry.h"

namespace py = pybind11;

namespace counterpoise::python {
namespace {

std::string g_origin = "python";
int g_registered = 0;

enum class Kind { kBool, kInt, kFloat, kString, kList };

struct KeySpec {
  std::string name;
  Kind kind;
  YAML::Node default_value;
};

const char* KindName(Kind kind) {
  switch (kind) {
    case Kind::kBool: return "bool";
    case Kind::kInt: return "integer";
    case Kind::kFloat: return "number";
    case Kind::kString: return "string";
    case Kind::kList: return "list";
  }
  return "?";
}

YAML::Node ToYaml(Kind kind, const py::handle& value) {
  switch (kind) {
    case Kind::kBool: return ConfigWriter::ToNode(value.cast<bool>());
    case Kind::kInt: return ConfigWriter::ToNode(value.cast<int>());
    case Kind::kFloat: return ConfigWriter::ToNode(value.cast<double>());
    case Kind::kString: return ConfigWriter::ToNode(value.cast<std::string>());
    case Kind::kList: return ConfigWriter::ToNode(value.cast<std::vector<double>>());
  }
  return {};
}

py::object ToPython(Kind kind, const YAML::Node& node) {
  switch (kind) {
    case Kind::kBool: return py::bool_(node.as<bool>());
    case Kind::kInt: return py::int_(node.as<int>());
    case Kind::kFloat: return py::float_(node.as<double>());
    case Kind::kString: return py::str(node.as<std::string>());
    case Kind::kList: return py::cast(node.as<std::vector<double>>());
  }
  return py::none();
}

// Reads `key` of the section strictly as its kind, the default where it is absent.
template <class T>
void ReadKey(ConfigReader& reader, const KeySpec& spec, YAML::Node* out) {
  T value = spec.default_value.as<T>();
  reader(spec.name.c_str(), value, Doc(""));
  (*out)[spec.name] = ConfigWriter::ToNode(value);
}

struct Tool {
  double mass = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

// One hand's instance of the Python class. The interpreter may be gone when the process ends, so
// the instance is released only while it runs.
class PythonState : public ComponentState {
 public:
  PythonState(py::object instance, Tool tool) : instance_(std::move(instance)), tool_(tool) {}
  ~PythonState() override {
    if (!Py_IsInitialized()) {
      instance_.release();
      return;
    }
    py::gil_scoped_acquire gil;
    instance_ = py::object();
  }
  py::object& instance() { return instance_; }
  const Tool& tool() const { return tool_; }

 private:
  py::object instance_;
  Tool tool_;
};

class PythonEstimator : public PayloadEstimator {
 public:
  PythonEstimator(std::string name, py::handle cls, std::vector<KeySpec> keys, YAML::Node config,
                  bool needs_motion, const BuildContext& context)
      : name_(std::move(name)), cls_(cls), keys_(std::move(keys)), config_(config), needs_motion_(needs_motion) {
    if (context.plant != nullptr) {
      const PlantInfo& plant = *context.plant;
      for (std::size_t w = 0; w < plant.wrist_tool_mass.size(); ++w) {
        tools_.push_back({plant.wrist_tool_mass[w], plant.wrist_tool_com[w], plant.wrist_tool_inertia[w]});
      }
    }
  }

  std::unique_ptr<ComponentState> AllocateState(const RunContext& run) const override {
    py::gil_scoped_acquire gil;
    py::dict config;
    for (const KeySpec& key : keys_) config[py::str(key.name)] = ToPython(key.kind, config_[key.name]);
    py::object instance;
    try {
      instance = cls_(config);
    } catch (py::error_already_set& e) {
      throw RunError("estimator " + name_ + ": its constructor raised " + DescribePythonError(e));
    }
    const Tool tool = run.wrist < static_cast<int>(tools_.size()) ? tools_[run.wrist] : Tool{};
    return std::make_unique<PythonState>(std::move(instance), tool);
  }

  PayloadEstimate Update(const EstimatorInput& input, ComponentState& state) const override {
    auto& s = state.As<PythonState>();
    py::gil_scoped_acquire gil;
    PythonSample sample{input.sample, s.tool().mass, s.tool().com, s.tool().inertia};
    try {
      const py::object result = s.instance().attr("update")(sample);
      if (!py::isinstance<PayloadEstimate>(result)) {
        throw RunError("estimator " + name_ + ": update() returned " +
                       py::str(py::type::of(result).attr("__name__")).cast<std::string>() +
                       ", expected a counterpoise.PayloadEstimate (at t = " + detail::FormatDouble(input.sample.t) + " s)");
      }
      return result.cast<PayloadEstimate>();
    } catch (py::error_already_set& e) {
      throw RunError("estimator " + name_ + ": update() raised " + DescribePythonError(e) + " (at t = " +
                     detail::FormatDouble(input.sample.t) + " s)");
    }
  }

  Needs needs() const override {
    Needs needs;
    needs.motion = needs_motion_;
    return needs;
  }

 private:
  std::string name_;
  py::handle cls_;  // kept alive by the registration, for the rest of the process
  std::vector<KeySpec> keys_;
  YAML::Node config_;
  bool needs_motion_;
  std::vector<Tool> tools_;
};

}  // namespace

void SetOrigin(const std::string& origin) { g_origin = origin; }
int RegisteredCount() { return g_registered; }

std::string DescribePythonError(const py::error_already_set& e) {
  std::string where;
  if (e.trace()) {
    py::handle tb = e.trace();
    while (py::hasattr(tb, "tb_next") && !tb.attr("tb_next").is_none()) tb = tb.attr("tb_next");
    const py::handle code = tb.attr("tb_frame").attr("f_code");
    where = py::str(code.attr("co_filename")).cast<std::string>() + ":" +
            std::to_string(tb.attr("tb_lineno").cast<int>()) + ": ";
  }
  const std::string type = py::str(e.type().attr("__name__")).cast<std::string>();
  const std::string message = py::str(e.value()).cast<std::string>();
  return where + type + (message.empty() ? "" : ": " + message);
}

void RegisterEstimator(const std::string& name, const py::object& cls, const py::dict& config,
                       const std::string& description, bool needs_motion) {
  if (!PyCallable_Check(cls.ptr())) {
    throw InputError("register_estimator('" + name + "'): expected a class to build the estimator from, found " +
                     py::str(py::repr(cls)).cast<std::string>());
  }
  std::vector<KeySpec> keys;
  for (const auto& [key, value] : config) {
    const std::string key_name = py::str(key).cast<std::string>();
    KeySpec spec{key_name, Kind::kFloat, {}};
    if (py::isinstance<py::bool_>(value)) {
      spec.kind = Kind::kBool;
    } else if (py::isinstance<py::int_>(value)) {
      spec.kind = Kind::kInt;
    } else if (py::isinstance<py::float_>(value)) {
      spec.kind = Kind::kFloat;
    } else if (py::isinstance<py::str>(value)) {
      spec.kind = Kind::kString;
    } else if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
      spec.kind = Kind::kList;
    } else {
      throw InputError("register_estimator('" + name + "'): config['" + key_name +
                       "']: expected a default that is a bool, an int, a float, a str or a list of numbers, found " +
                       py::str(py::repr(value)).cast<std::string>());
    }
    try {
      spec.default_value = ToYaml(spec.kind, value);
    } catch (const py::cast_error&) {
      throw InputError("register_estimator('" + name + "'): config['" + key_name + "']: expected a list of numbers, found " +
                       py::str(py::repr(value)).cast<std::string>());
    }
    keys.push_back(std::move(spec));
  }

  // The class stays referenced by the registry until the process ends.
  const py::handle held = cls.inc_ref();
  ComponentEntry<PayloadEstimator> entry;
  entry.name = name;
  entry.description = description.empty() ? "a Python estimator" : description;
  entry.origin = g_origin;
  entry.read_config = [keys](const ConfigSource& source, const YAML::Node& node, const std::string& path) -> std::any {
    ConfigReader reader(source, node, path);
    YAML::Node out(YAML::NodeType::Map);
    for (const KeySpec& key : keys) {
      switch (key.kind) {
        case Kind::kBool: ReadKey<bool>(reader, key, &out); break;
        case Kind::kInt: ReadKey<int>(reader, key, &out); break;
        case Kind::kFloat: ReadKey<double>(reader, key, &out); break;
        case Kind::kString: ReadKey<std::string>(reader, key, &out); break;
        case Kind::kList: ReadKey<std::vector<double>>(reader, key, &out); break;
      }
    }
    reader.Finish();
    return out;
  };
  entry.write_config = [](const std::any& config) { return YAML::Clone(std::any_cast<const YAML::Node&>(config)); };
  entry.list_keys = [keys] {
    std::vector<KeyDoc> docs;
    for (const KeySpec& key : keys) docs.push_back({key.name, KindName(key.kind), EmitYaml(key.default_value), "", ""});
    for (KeyDoc& doc : docs) {
      while (!doc.default_text.empty() && doc.default_text.back() == '\n') doc.default_text.pop_back();
    }
    return docs;
  };
  entry.create = [name, held, keys, needs_motion](const std::any& config,
                                                  const BuildContext& context) -> std::unique_ptr<PayloadEstimator> {
    return std::make_unique<PythonEstimator>(name, held, keys, std::any_cast<const YAML::Node&>(config),
                                             needs_motion, context);
  };
  LoadBuiltinComponents();
  GetRegistry<PayloadEstimator>().Add(std::move(entry));
  ++g_registered;
}

}  // namespace counterpoise::python
