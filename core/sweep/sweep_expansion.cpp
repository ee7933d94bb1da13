#include "core/sweep/sweep_expansion.h"

#include <map>
#include <memory>
#include <set>

#include "core/experiment/experiment.h"
#include "core/framework/config.h"
#include "core/framework/errors.h"
#include "core/framework/registry.h"

namespace counterpoise::detail {
namespace {

namespace fs = std::filesystem;

// Sets `path` in `root` to a copy of `value`; a map value is merged into a map already there, so
// that a value may set several keys of a section and keep the rest of the base's. Throws
// InputError (with `where`) when the path cannot be set. Key paths of maps it had to create go
// into `created`, so that an error about them (a misspelt key) points at the sweep file too.
void ApplyValue(YAML::Node& root, const KeyPath& path, const YAML::Node& value, const std::string& where,
                std::vector<std::string>* created) {
  try {
    SetAtKeyPath(root, path, value, MapValue::kMerge, created);
  } catch (const KeyPathError& e) {
    throw InputError(where + ": " + path.text + ": " + e.what());
  }
}

// Keys whose values are file paths, per component section, from the registry's key lists: a
// relative path in a sweep value is relative to the sweep file, as in an experiment file.
bool IsPathKey(const std::string& key_path) {
  if (key_path == "plugins" || key_path.rfind("plugins[", 0) == 0) return true;
  const auto first = key_path.find('.');
  if (first == std::string::npos) return false;
  const auto second = key_path.find('.', first + 1);
  if (second == std::string::npos) return false;
  const std::string section = key_path.substr(0, first);
  const std::string type = key_path.substr(first + 1, second - first - 1);
  const std::string key = key_path.substr(second + 1);
  auto check = [&](const auto& registry) {
    const auto* entry = registry.Find(type);
    if (entry == nullptr) return false;
    for (const auto& doc : entry->list_keys()) {
      if (doc.key == key) return doc.type == "path";
    }
    return false;
  };
  if (section == "plant") return check(GetRegistry<Plant>());
  if (section == "estimator") return check(GetRegistry<PayloadEstimator>());
  if (section == "controller") return check(GetRegistry<BalanceController>());
  return false;
}

YAML::Node ResolvePaths(const YAML::Node& value, const std::string& key_path, const fs::path& base_dir) {
  if (value.IsMap()) {
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& item : value) {
      out[item.first.Scalar()] = ResolvePaths(item.second, key_path + "." + item.first.Scalar(), base_dir);
    }
    return out;
  }
  if (value.IsSequence()) {
    if (key_path != "plugins") return YAML::Clone(value);
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& item : value) out.push_back(ResolvePaths(item, key_path, base_dir));
    return out;
  }
  if (value.IsScalar() && IsPathKey(key_path)) {
    const std::string text = value.Scalar();
    // A built-in name (no '/' and no '.') stays a name, as in experiment files.
    if (!text.empty() && text.find_first_of("/.") != std::string::npos && !fs::path(text).is_absolute()) {
      return YAML::Node((base_dir / text).lexically_normal().string());
    }
  }
  return YAML::Clone(value);
}

// Builds every component of a run once per distinct section, so that a constructor's own checks
// (a joint name in a trajectory, a model file) fail before the sweep starts, without building the
// same plant hundreds of times.
class ComponentCheck {
 public:
  void Check(const ExperimentConfig& config) {
    const std::string plant_key = CanonicalYaml(config.resolved["plant"]);
    auto it = plants_.find(plant_key);
    if (it == plants_.end()) {
      it = plants_.emplace(plant_key, CreateComponent(*config.plant.entry, config.plant.config,
                                                      MakeBuildContext(config, config.plant))).first;
    }
    const Plant& plant = *it->second;
    const std::string estimator_key = plant_key + "\n---\n" + CanonicalYaml(config.resolved["estimator"]);
    if (estimators_.insert(estimator_key).second) {
      CreateComponent(*config.estimator.entry, config.estimator.config,
                      MakeBuildContext(config, config.estimator, &plant.info(), plant.robot_model()));
    }
    const std::string controller_key = plant_key + "\n---\n" + CanonicalYaml(config.resolved["controller"]);
    if (controllers_.insert(controller_key).second) {
      CreateComponent(*config.controller.entry, config.controller.config,
                      MakeBuildContext(config, config.controller, &plant.info(), plant.robot_model()));
    }
  }

 private:
  std::map<std::string, std::unique_ptr<Plant>> plants_;
  std::set<std::string> estimators_, controllers_;
};

// Whether a run's labels match every key of one of the conditions.
bool Excluded(const std::vector<ExcludeCondition>& excludes, const std::vector<std::string>& labels) {
  bool excluded = false;
  for (const auto& condition : excludes) {
    bool all = true;
    for (const auto& [c, matching] : condition) all = all && matching.count(labels[c]) > 0;
    excluded = excluded || all;
  }
  return excluded;
}

// Applies to `tree` the sweep's `set`, the command-line overrides, then each axis at its `level`,
// recording in `source` where each key it sets comes from.
void ApplyCombination(const SweepSections& sections, const std::vector<std::string>& overrides,
                      const std::vector<std::pair<std::string, std::string>>& parsed_overrides,
                      const std::vector<std::size_t>& level, const fs::path& sweep_dir, YAML::Node* tree_ptr,
                      ConfigSource* source) {
  YAML::Node& tree = *tree_ptr;
  std::vector<std::string> created;
  for (const auto& s : sections.set_keys) {
    created.clear();
    ApplyValue(tree, s.path, ResolvePaths(s.value, s.path.text, sweep_dir), s.where, &created);
    created.push_back(s.path.text);
    for (const auto& p : created) source->AddOverride(p, s.where + " (set " + s.path.text + ")");
  }
  for (std::size_t i = 0; i < parsed_overrides.size(); ++i) {
    ApplyOverride(tree, parsed_overrides[i].first, parsed_overrides[i].second);
    source->AddOverride(parsed_overrides[i].first, overrides[i]);
  }
  for (std::size_t a = 0; a < sections.axes.size(); ++a) {
    for (const auto& k : sections.axes[a].keys) {
      const std::size_t l = level[a];
      for (const SetKey& s : k.levels[l]) {
        created.clear();
        ApplyValue(tree, s.path, ResolvePaths(s.value, s.path.text, sweep_dir), s.where, &created);
        created.push_back(s.path.text);
        for (const auto& p : created) {
          source->AddOverride(p, s.where + " (" + k.kind + " " + k.column + ": " + k.labels[l] + ")");
        }
      }
    }
  }
}

}  // namespace

void ExpandRuns(const SweepSections& sections, const std::vector<ExcludeCondition>& excludes,
                const fs::path& sweep_dir, Sweep* sweep) {
  const std::string& file = sweep->file;
  const std::vector<std::string>& overrides = sweep->overrides;
  const std::vector<Axis>& axes = sections.axes;
  const fs::path base_path = sweep->base_file;
  std::error_code ec;
  const YAML::Node base_root = LoadYamlFile(sweep->base_file);
  // Messages name the base as a path from the working directory when it is below it.
  std::string base_shown = fs::relative(base_path, fs::current_path(), ec).string();
  if (ec || base_shown.empty() || base_shown.rfind("..", 0) == 0) base_shown = sweep->base_file;
  std::vector<std::pair<std::string, std::string>> parsed_overrides;
  for (const auto& text : overrides) parsed_overrides.push_back(ParseOverride(text));

  // Every combination, the first axis varying slowest.
  std::size_t total = 1;
  for (const auto& axis : axes) total *= axis.levels();
  if (total > 1000000) throw InputError(file + ": the sweep has " + std::to_string(total) + " combinations; at most 1000000");
  std::vector<std::size_t> level(axes.size(), 0);
  std::map<std::string, std::size_t> ids;
  ComponentCheck components;
  for (std::size_t combination = 0; combination < total; ++combination) {
    std::size_t rest = combination;
    for (std::size_t a = axes.size(); a-- > 0;) {
      level[a] = rest % axes[a].levels();
      rest /= axes[a].levels();
    }
    SweepRun run;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      for (const auto& k : axes[a].keys) run.labels.push_back(k.labels[level[a]]);
    }
    if (Excluded(excludes, run.labels)) continue;

    YAML::Node tree = YAML::Clone(base_root);
    ConfigSource source(base_shown, base_path.parent_path());
    ApplyCombination(sections, overrides, parsed_overrides, level, sweep_dir, &tree, &source);
    run.index = sweep->runs.size();
    const std::string context = " [in run " + std::to_string(combination + 1) + " of " + std::to_string(total) +
                                " combinations of " + file + ": " + sweep->Describe(run) + "]";
    ExperimentConfig config;
    try {
      config = ReadExperiment(tree, source);
      components.Check(config);
    } catch (const InputError& e) {
      // A location inside the sweep file is shown as such, not as a command-line --set.
      std::string message = e.what();
      const std::string prefix = "--set " + file + ":";
      if (message.rfind(prefix, 0) == 0) message.erase(0, 6);
      throw InputError(message + context);
    }
    run.id = RunIdOf(config.resolved);
    run.resolved_yaml = EmitYaml(config.resolved);
    if (const auto it = ids.find(run.id); it != ids.end()) {
      throw InputError(file + ": runs '" + sweep->Describe(sweep->runs[it->second]) + "' and '" + sweep->Describe(run) +
                       "' give the same experiment (run id " + run.id +
                       "): expected every combination to change the config; an axis value may be "
                       "overwritten by a later axis, or equal the base's value through a label");
    }
    ids.emplace(run.id, sweep->runs.size());
    sweep->runs.push_back(std::move(run));
  }
  if (sweep->runs.empty()) throw InputError(file + ": expected at least one run, found every combination excluded");
}

}  // namespace counterpoise::detail
