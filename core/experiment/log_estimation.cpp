#include "core/experiment/log_estimation.h"

#include <filesystem>

#include "core/framework/errors.h"

namespace counterpoise {
namespace {

bool HasKey(const ComponentEntry<PayloadEstimator>& entry, const std::string& key) {
  for (const auto& k : entry.list_keys()) {
    if (k.key == key) return true;
  }
  return false;
}

}  // namespace

// Reads the config of estimator `type` from `--set` overrides "TYPE.key.path=value" (the keys of
// an experiment's estimator section), plus `extra` keys applied first where the estimator has them.
EstimatorChoice ReadEstimatorConfig(const std::string& type, const std::vector<std::string>& overrides,
                                    const std::map<std::string, std::string>& extra) {
  const auto& registry = GetRegistry<PayloadEstimator>();
  const auto& entry = registry.Get(type);
  YAML::Node root(YAML::NodeType::Map);
  root["estimator"]["type"] = type;
  ConfigSource source("<command line>");
  for (const auto& [key, value] : extra) {
    if (HasKey(entry, key)) ApplyOverride(root, "estimator." + type + "." + key, value);
  }
  for (const auto& text : overrides) {
    const auto [key, value] = ParseOverride(text);
    const std::string head = key.substr(0, key.find('.'));
    if (head != type) {
      if (registry.Find(head) == nullptr) {
        throw InputError("--set " + text + ": expected a key of an estimator section, e.g. " + type +
                         ".KEY, found '" + head + "', which is no estimator (estimators: " +
                         [&] {
                           std::string names;
                           for (const auto& n : registry.Names()) names += (names.empty() ? "" : ", ") + n;
                           return names;
                         }() + ")");
      }
      // Another estimator's key: validated below like an experiment's unused subsections.
    }
    ApplyOverride(root, "estimator." + key, value);
    source.AddOverride("estimator." + key, text);
  }
  for (const auto& item : root["estimator"]) {
    const std::string name = item.first.Scalar();
    if (name == "type") continue;
    registry.Get(name).read_config(source, item.second, "estimator." + name);
  }
  return {&entry, entry.read_config(source, Lookup(root["estimator"], type), "estimator." + type)};
}

namespace {

// The tool.source an estimator's config resolved to; empty for an estimator without the shared
// tool section (core/model/payload_math.h, ToolConfig).
std::string ToolSource(const EstimatorChoice& choice) {
  if (!HasKey(*choice.entry, "tool.source")) return "";
  const YAML::Node source = Lookup(Lookup(choice.entry->write_config(choice.config), "tool"), "source");
  return source.IsDefined() && source.IsScalar() ? source.Scalar() : "";
}

// The plant a recorded log came from, as far as the log says: its wrist sensor (the header's, or
// the file's name as a run writes it) and the known tool beyond it, for tool.source: model.
PlantInfo PlantOfLog(const WristLogHeader& header, const std::string& log_path) {
  PlantInfo plant;
  plant.wrist_sensors.push_back(header.sensor.empty() ? std::filesystem::path(log_path).stem().string()
                                                      : header.sensor);
  if (header.tool) {
    plant.wrist_tool_mass.push_back(header.tool->mass);
    plant.wrist_tool_com.push_back(header.tool->com);
    plant.wrist_tool_inertia.push_back(header.tool->inertia);
  }
  return plant;
}

// tool.source: model takes the tool from the plant, which offline is the log: a log that does not
// record it would leave hand and basket in the estimate, silently.
[[noreturn]] void RefuseUnknownTool(const std::string& type, const std::vector<std::string>& overrides,
                                    const std::string& log_path, const WristLog& log) {
  const std::string key = type + ".tool.source";
  std::string where = "the default";
  for (const auto& text : overrides) {
    if (ParseOverride(text).first == key) where = "--set " + text;
  }
  throw InputError(log_path + ": estimator." + key + " is 'model' (" + where +
                   "), which takes the known tool beyond the sensor from the log, and this log records none "
                   "(no '# tool_mass:', '# tool_com:', '# tool_inertia:' lines before its column names on line " +
                   std::to_string(log.header.column_row) + "); expected --set " + key +
                   "=none for a log of the held object alone, --set " + key + "=config with " + type +
                   ".tool.mass, " + type + ".tool.com and " + type + ".tool.inertia_diagonal for a known tool, or --set " +
                   key + "=none with --set " + type + ".tool.tare_duration=SECONDS to tare the tool out while "
                   "the hand holds nothing");
}

}  // namespace

std::unique_ptr<PayloadEstimator> BuildEstimator(const std::string& type, const std::vector<std::string>& overrides,
                                                 const std::map<std::string, std::string>& extra,
                                                 const PlantInfo* plant) {
  const EstimatorChoice choice = ReadEstimatorConfig(type, overrides, extra);
  BuildContext context;
  context.plant = plant;
  return CreateComponent(*choice.entry, choice.config, context);
}

LogEstimation EstimateWristLog(const std::string& type, const std::vector<std::string>& overrides,
                               const std::string& log_path) {
  const EstimatorChoice choice = ReadEstimatorConfig(type, overrides, {});
  const PlantInfo plant = PlantOfLog(ReadWristLogHeader(log_path), log_path);
  BuildContext context;
  context.plant = &plant;
  const auto estimator = CreateComponent(*choice.entry, choice.config, context);
  if (estimator->needs().ground_truth) {
    throw InputError("--estimator " + type + ": it reads ground truth, which a recorded log does not have");
  }
  LogEstimation result;
  result.log = ReadWristLog(log_path, estimator->needs().motion);
  result.sensor = plant.wrist_sensors.front();
  if (ToolSource(choice) == "model") {
    if (!result.log.header.tool) RefuseUnknownTool(type, overrides, log_path, result.log);
    result.tool_taken_out = true;
  }
  result.replay = ReplayWristLog(*estimator, result.log.samples, nullptr);
  return result;
}

}  // namespace counterpoise
