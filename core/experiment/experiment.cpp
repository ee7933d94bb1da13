#include "core/experiment/experiment.h"

#include <filesystem>

#include "core/framework/plugin_loader.h"

namespace counterpoise {
namespace {

struct TopLevel {
  std::string description;
  std::uint64_t seed = 1;
  double duration = 5.0;
  double control_rate = 1000.0;
  std::vector<std::string> plugins;
  LogConfig log;
  EstimateGateConfig estimate_gate;
  ModelErrorConfig model_error;

  template <class A>
  void Visit(A& a) {
    a("description", description, Doc("free text: what this experiment is for"));
    a("seed", seed, Doc("seed of the run's random streams"));
    a("duration", duration, Doc("simulated time [s]").Greater(0));
    a("control_rate", control_rate, Doc("control ticks per second [Hz]").Greater(0).Max(100000));
    a("plugins", plugins, Doc("shared libraries (.so) and Python files (.py) to load before the sections are read").Path());
    a("log", log, Doc("what the run writes"));
    a("estimate_gate", estimate_gate, Doc("what the host hands the controller when a hand's estimator gives no valid estimate"));
    a("model_error", model_error,
      Doc("the error of the robot model that the estimators, the controller and the host's sensing see, "
          "drawn from the seed; the plant keeps the true model"));
  }
};

// `optional`: a missing section selects the kind's default component, if one is registered as such.
template <class Interface>
ComponentChoice<Interface> ReadComponent(const ConfigSource& source, const YAML::Node& root,
                                         const std::string& key, bool optional, YAML::Node* resolved) {
  const Registry<Interface>& registry = GetRegistry<Interface>();
  const auto* fallback = optional ? registry.Default() : nullptr;
  const char* default_type = fallback != nullptr ? fallback->name.c_str() : nullptr;
  const std::vector<std::string> names = registry.Names();
  YAML::Node section = Lookup(root, key);
  ConfigReader reader(source, section, key);  // checks it is a map
  if (!section.IsDefined() || section.IsNull()) {
    if (default_type == nullptr) {
      reader.FailMissing(key, std::string("a ") + ComponentTraits<Interface>::kKind +
                                  " section with a type");
    }
    section.reset(YAML::Node(YAML::NodeType::Map));
  }

  ComponentChoice<Interface> choice;
  choice.type = default_type ? default_type : "";
  FieldSpec type_spec = Doc(std::string("a registered ") + ComponentTraits<Interface>::kKind + " type").OneOf(names);
  if (default_type == nullptr) type_spec.Required();
  reader("type", choice.type, type_spec);
  choice.entry = &registry.Get(choice.type);

  YAML::Node out(YAML::NodeType::Map);
  out["type"] = choice.type;
  // Every other key names a type's own subsection; each present one is checked, so a typo in
  // the section of a type that is not selected today is caught as well.
  for (const auto& item : section) {
    const std::string name = item.first.Scalar();
    if (name == "type") continue;
    const auto* entry = registry.Find(name);
    if (entry == nullptr) {
      std::string expected = "'type' or the section of a registered " +
                             std::string(ComponentTraits<Interface>::kKind) + " type (";
      for (std::size_t i = 0; i < names.size(); ++i) expected += (i ? ", " : "") + names[i];
      throw InputError(source.Locate(key + "." + name, item.first) + ": unknown key '" + key +
                       "." + name + "': expected " + expected + ")");
    }
    reader.Claim(name);
    std::any config = entry->read_config(source, item.second, key + "." + name);
    if (name == choice.type) {
      choice.config = config;
      choice.node.reset(item.second);
    }
    out[name] = entry->write_config(config);
  }
  reader.Finish();
  choice.key = key + "." + choice.type;
  if (!choice.config.has_value()) {
    choice.config = choice.entry->read_config(source, YAML::Node(YAML::NodeType::Map), key + "." + choice.type);
    out[choice.type] = choice.entry->write_config(choice.config);
  }
  (*resolved)[key] = out;
  return choice;
}

}  // namespace

ExperimentConfig ReadExperiment(const YAML::Node& root, const ConfigSource& source) {
  ConfigReader reader(source, root, "");
  TopLevel top;
  top.Visit(reader);
  for (const char* key : {"plant", "estimator", "controller"}) reader.Claim(key);
  reader.Finish();

  ExperimentConfig config;
  config.source = std::make_shared<const ConfigSource>(source);
  config.description = top.description;
  config.seed = top.seed;
  config.duration = top.duration;
  config.control_rate = top.control_rate;
  config.plugins = top.plugins;
  config.log = top.log;
  config.estimate_gate = top.estimate_gate;
  config.model_error = top.model_error;

  for (std::size_t i = 0; i < top.plugins.size(); ++i) {
    try {
      LoadPlugin(top.plugins[i]);
    } catch (const InputError& e) {
      throw InputError(source.Locate("plugins", Lookup(root, "plugins")[i]) + ": plugins[" +
                       std::to_string(i) + "]: " + e.what());
    }
  }

  YAML::Node resolved = WriteConfig(top);
  // No model error is the exact model, written as no key: a run's config, and its id in a sweep,
  // are the same with an all-zero model_error as without one.
  if (top.model_error.IsZero()) resolved.remove("model_error");
  config.plant = ReadComponent<Plant>(source, root, "plant", false, &resolved);
  config.estimator = ReadComponent<PayloadEstimator>(source, root, "estimator", true, &resolved);
  config.controller = ReadComponent<BalanceController>(source, root, "controller", false, &resolved);
  config.resolved = resolved;
  return config;
}

ExperimentConfig LoadExperiment(const std::string& file, const std::vector<std::string>& overrides) {
  YAML::Node root = LoadYamlFile(file);
  std::filesystem::path base = std::filesystem::absolute(file).parent_path();
  ConfigSource source(file, base);
  for (const auto& text : overrides) {
    const auto [key, value] = ParseOverride(text);
    ApplyOverride(root, key, value);
    source.AddOverride(key, text);
  }
  ExperimentConfig config = ReadExperiment(root, source);
  config.source_file = file;
  return config;
}

}  // namespace counterpoise
