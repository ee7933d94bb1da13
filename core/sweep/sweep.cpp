#include "core/sweep/sweep.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "core/framework/config.h"
#include "core/framework/errors.h"
#include "core/framework/key_path.h"
#include "core/experiment/experiment.h"
#include "core/framework/registry.h"

namespace counterpoise {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kTopLevelKeys = {"base", "description", "exclude", "grid",    "seeds",
                                                "set",  "time_limit",  "variants", "zip"};

// A key path and the value the sweep gives it.
struct SetKey {
  KeyPath path;
  YAML::Node value;
  std::string where;  // FILE:LINE:COL of the value in the sweep file
};

// One column of the summary and what each of its levels sets: a grid or zip key sets its own key
// path, a seed the seed, a variant any number of key paths.
struct AxisKey {
  std::string column;
  std::string kind;  // "grid", "zip", "seeds", "variants": for messages
  std::vector<std::vector<SetKey>> levels;
  std::vector<std::string> labels;
  std::vector<std::string> where;  // FILE:LINE:COL of each level

  void Add(std::vector<SetKey> assignments, std::string label, std::string at) {
    levels.push_back(std::move(assignments));
    labels.push_back(std::move(label));
    where.push_back(std::move(at));
  }
};

struct Axis {
  std::vector<AxisKey> keys;  // a grid axis or a variant has one column, a zip group several, in step
  std::size_t levels() const { return keys.front().levels.size(); }
};

class SweepReader {
 public:
  explicit SweepReader(std::string file) : file_(std::move(file)) {}

  std::string Where(const YAML::Node& node) const {
    const YAML::Mark mark = node.Mark();
    if (mark.is_null()) return file_;
    return file_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  }

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key, const std::string& expected,
                         const std::string& found) const {
    throw InputError(Where(node) + ": " + key + ": expected " + expected + ", found " + found);
  }

  // Keys of a map, each once, in file order.
  std::vector<std::pair<YAML::Node, YAML::Node>> Items(const YAML::Node& map, const std::string& key) const {
    std::vector<std::pair<YAML::Node, YAML::Node>> items;
    std::set<std::string> seen;
    for (const auto& item : map) {
      const std::string name = item.first.Scalar();
      if (!seen.insert(name).second) {
        Fail(item.first, key.empty() ? name : key + "." + name, "each key once", "'" + name + "' a second time");
      }
      items.emplace_back(item.first, item.second);
    }
    return items;
  }

  // The key path of a sweep key, parsed as `--set` parses one (core/framework/key_path.h).
  KeyPath ParseKeyPath(const YAML::Node& key_node, const std::string& section) const {
    const std::string expected =
        "a key path of the base experiment such as estimator.type or plant.simbody_humanoid.payloads[0].mass";
    const std::string text = key_node.IsScalar() ? key_node.Scalar() : std::string();
    if (!key_node.IsScalar() || text.empty()) Fail(key_node, section, expected, detail::DescribeNode(key_node));
    try {
      return counterpoise::ParseKeyPath(text);
    } catch (const KeyPathError& e) {
      Fail(key_node, section + "." + text, expected, e.what());
    }
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// The summary cell of a value: its text for a scalar, flow-style YAML otherwise.
std::string LabelOf(const YAML::Node& value) {
  if (value.IsScalar()) return value.Scalar();
  if (value.IsNull()) return "null";
  YAML::Emitter out;
  out << YAML::Flow << value;
  return out.c_str();
}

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

YAML::Node CanonicalNode(const YAML::Node& node) {
  if (node.IsMap()) {
    // Sort the keys, not the nodes: assigning one YAML::Node to another rewrites the node it
    // refers to, so sorting nodes would scramble the config being read.
    std::vector<std::string> keys;
    for (const auto& item : node) keys.push_back(item.first.Scalar());
    std::sort(keys.begin(), keys.end());
    YAML::Node out(YAML::NodeType::Map);
    for (const auto& key : keys) out[key] = CanonicalNode(Lookup(node, key));
    return out;
  }
  if (node.IsSequence()) {
    YAML::Node out(YAML::NodeType::Sequence);
    for (const auto& item : node) out.push_back(CanonicalNode(item));
    return out;
  }
  if (node.IsScalar()) return YAML::Node(node.Scalar());
  return YAML::Node();
}

}  // namespace

std::string CanonicalYaml(const YAML::Node& config) { return EmitYaml(CanonicalNode(config)); }

std::string RunIdOf(const YAML::Node& resolved) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : CanonicalYaml(resolved)) {
    h ^= c;
    h *= 1099511628211ull;
  }
  // SplitMix64's finaliser: FNV-1a alone leaves configs that differ near their end with ids that
  // share most of their leading digits.
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
  h ^= h >> 31;
  static const char* kHex = "0123456789abcdef";
  std::string id(16, '0');
  for (int i = 15; i >= 0; --i, h >>= 4) id[i] = kHex[h & 0xf];
  return id;
}

std::string Sweep::Describe(const SweepRun& run) const {
  std::string text;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    text += (c ? ", " : "") + columns[c] + "=" + run.labels[c];
  }
  return text.empty() ? "the base experiment" : text;
}

Sweep LoadSweep(const std::string& file, const std::vector<std::string>& overrides) {
  SweepReader reader(file);
  const YAML::Node root = LoadYamlFile(file);
  if (!root.IsMap()) reader.Fail(root, "(top level)", "a map of keys", detail::DescribeNode(root));
  const fs::path sweep_dir = fs::absolute(file).parent_path();

  Sweep sweep;
  sweep.file = file;
  sweep.overrides = overrides;
  std::vector<SetKey> set_keys;
  std::vector<Axis> axes;
  // Undefined until the file names them (a default Node would be a defined null).
  YAML::Node base_node(YAML::NodeType::Undefined), seeds_node(YAML::NodeType::Undefined),
      exclude_node(YAML::NodeType::Undefined);

  for (const auto& [key_node, value] : reader.Items(root, "")) {
    const std::string key = key_node.Scalar();
    if (std::find(kTopLevelKeys.begin(), kTopLevelKeys.end(), key) == kTopLevelKeys.end()) {
      std::string expected;
      for (const auto& k : kTopLevelKeys) expected += " " + k;
      throw InputError(reader.Where(key_node) + ": unknown key '" + key + "': expected one of the keys" + expected);
    }
    if (key == "description") {
      if (!value.IsScalar()) reader.Fail(value, key, "a string", detail::DescribeNode(value));
      sweep.description = value.Scalar();
    } else if (key == "base") {
      base_node = value;
    } else if (key == "time_limit") {
      double v = 0;
      if (!value.IsScalar() || !YAML::convert<double>::decode(value, v) || !std::isfinite(v) || v < 0) {
        reader.Fail(value, key, "a wall-clock limit per run in seconds, >= 0 (0: none)", detail::DescribeNode(value));
      }
      sweep.time_limit_s = v;
    } else if (key == "set") {
      if (!value.IsMap()) reader.Fail(value, key, "a map of key paths to values", detail::DescribeNode(value));
      for (const auto& [k, v] : reader.Items(value, key)) set_keys.push_back({reader.ParseKeyPath(k, key), v, reader.Where(v)});
    } else if (key == "grid") {
      if (!value.IsMap() || value.size() == 0) {
        reader.Fail(value, key, "a map of key paths to lists of values", detail::DescribeNode(value));
      }
      for (const auto& [k, v] : reader.Items(value, key)) {
        AxisKey axis_key;
        const KeyPath path = reader.ParseKeyPath(k, key);
        axis_key.column = path.text;
        axis_key.kind = "grid";
        const std::string at = key + "." + path.text;
        if (!v.IsSequence() || v.size() == 0) {
          reader.Fail(v, at, "a non-empty list of values (named sets of keys go under variants)", detail::DescribeNode(v));
        }
        for (const auto& item : v) axis_key.Add({{path, item, reader.Where(item)}}, LabelOf(item), reader.Where(item));
        axes.push_back({{std::move(axis_key)}});
      }
    } else if (key == "zip") {
      std::vector<YAML::Node> groups;
      if (value.IsMap()) {
        groups.push_back(value);
      } else if (value.IsSequence() && value.size() > 0) {
        for (const auto& g : value) groups.push_back(g);
      } else {
        reader.Fail(value, key, "a map of key paths to lists of equal length (or a list of such maps)",
                    detail::DescribeNode(value));
      }
      for (std::size_t g = 0; g < groups.size(); ++g) {
        const std::string at = value.IsMap() ? key : key + "[" + std::to_string(g) + "]";
        if (!groups[g].IsMap() || groups[g].size() == 0) {
          reader.Fail(groups[g], at, "a map of key paths to lists of equal length", detail::DescribeNode(groups[g]));
        }
        Axis axis;
        for (const auto& [k, v] : reader.Items(groups[g], at)) {
          AxisKey axis_key;
          const KeyPath path = reader.ParseKeyPath(k, at);
          axis_key.column = path.text;
          axis_key.kind = "zip";
          const std::string key_at = at + "." + path.text;
          if (!v.IsSequence() || v.size() == 0) reader.Fail(v, key_at, "a non-empty list of values", detail::DescribeNode(v));
          if (!axis.keys.empty() && v.size() != axis.levels()) {
            reader.Fail(v, key_at,
                        "a list of " + std::to_string(axis.levels()) + " values, as long as " +
                            axis.keys.front().column + " (a zip steps through its lists together)",
                        detail::DescribeNode(v));
          }
          for (const auto& item : v) axis_key.Add({{path, item, reader.Where(item)}}, LabelOf(item), reader.Where(item));
          axis.keys.push_back(std::move(axis_key));
        }
        axes.push_back(std::move(axis));
      }
    } else if (key == "variants") {
      // Named axes: each level a label and the keys it sets, e.g. a controller configuration
      // that needs several keys, or a scenario that touches several sections.
      if (!value.IsMap() || value.size() == 0) {
        reader.Fail(value, key, "a map of axis names to maps of labels to keys", detail::DescribeNode(value));
      }
      for (const auto& [name, levels] : reader.Items(value, key)) {
        const std::string at = key + "." + name.Scalar();
        if (!name.IsScalar() || name.Scalar().find_first_of(".[]") != std::string::npos) {
          reader.Fail(name, at, "an axis name without '.', '[' or ']' (it names a summary column)", "'" + name.Scalar() + "'");
        }
        if (!levels.IsMap() || levels.size() == 0) {
          reader.Fail(levels, at, "a map of labels to maps of key paths and values", detail::DescribeNode(levels));
        }
        AxisKey axis_key;
        axis_key.column = name.Scalar();
        axis_key.kind = "variants";
        for (const auto& [label, keys] : reader.Items(levels, at)) {
          const std::string level_at = at + "." + label.Scalar();
          if (!keys.IsMap()) {
            reader.Fail(keys, level_at, "a map of key paths to values ({} for the base as it is)", detail::DescribeNode(keys));
          }
          std::vector<SetKey> assignments;
          for (const auto& [k, v] : reader.Items(keys, level_at)) {
            assignments.push_back({reader.ParseKeyPath(k, level_at), v, reader.Where(v)});
          }
          axis_key.Add(std::move(assignments), label.Scalar(), reader.Where(label));
        }
        axes.push_back({{std::move(axis_key)}});
      }
    } else if (key == "seeds") {
      seeds_node = value;
    } else if (key == "exclude") {
      exclude_node = value;
    }
  }

  if (!base_node.IsDefined()) {
    throw InputError(file + ": missing required key 'base': expected the experiment file the sweep varies");
  }
  if (!base_node.IsScalar() || base_node.Scalar().empty()) {
    reader.Fail(base_node, "base", "the path of an experiment file", detail::DescribeNode(base_node));
  }
  const fs::path base_path = fs::path(base_node.Scalar()).is_absolute()
                                 ? fs::path(base_node.Scalar())
                                 : (sweep_dir / base_node.Scalar()).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(base_path, ec)) {
    reader.Fail(base_node, "base", "an experiment file (relative to the sweep file's folder)",
                "'" + base_node.Scalar() + "' (no such file: " + base_path.string() + ")");
  }
  sweep.base_file = base_path.string();

  if (seeds_node.IsDefined()) {
    AxisKey axis_key;
    KeyPath seed_path;
    seed_path.text = "seed";
    seed_path.steps = {{"seed", {}}};
    axis_key.column = "seed";
    axis_key.kind = "seeds";
    const std::string expected = "a number of seeds (1, 2, … N) or a list of distinct non-negative integers";
    unsigned long long n = 0;
    if (seeds_node.IsScalar()) {
      const bool negative = !seeds_node.Scalar().empty() && seeds_node.Scalar()[0] == '-';
      if (negative || !YAML::convert<unsigned long long>::decode(seeds_node, n) || n < 1 || n > 100000) {
        reader.Fail(seeds_node, "seeds", expected, detail::DescribeNode(seeds_node));
      }
      for (unsigned long long s = 1; s <= n; ++s) {
        const std::string text = std::to_string(s);
        axis_key.Add({{seed_path, YAML::Node(text), reader.Where(seeds_node)}}, text, reader.Where(seeds_node));
      }
    } else if (seeds_node.IsSequence() && seeds_node.size() > 0) {
      for (const auto& item : seeds_node) {
        const bool negative = item.IsScalar() && !item.Scalar().empty() && item.Scalar()[0] == '-';
        if (!item.IsScalar() || negative || !YAML::convert<unsigned long long>::decode(item, n)) {
          reader.Fail(item, "seeds", expected, detail::DescribeNode(item));
        }
        const std::string text = std::to_string(n);
        if (std::find(axis_key.labels.begin(), axis_key.labels.end(), text) != axis_key.labels.end()) {
          reader.Fail(item, "seeds", expected, "seed " + text + " a second time");
        }
        axis_key.Add({{seed_path, YAML::Node(text), reader.Where(item)}}, text, reader.Where(item));
      }
    } else {
      reader.Fail(seeds_node, "seeds", expected, detail::DescribeNode(seeds_node));
    }
    axes.push_back({{std::move(axis_key)}});
  }

  // Every swept key once: a key set by two axes, or by `set` and an axis, is ambiguous (variants
  // may share keys: each level says what it sets).
  std::map<std::string, std::string> owner;
  for (const auto& axis : axes) {
    for (const auto& k : axis.keys) {
      if (owner.count(k.column)) {
        throw InputError(k.where.front() + ": " + k.kind + "." + k.column +
                         ": expected each key path and axis name in one axis only, found it also in " + owner[k.column]);
      }
      owner[k.column] = k.kind + " (" + k.where.front() + ")";
      sweep.columns.push_back(k.column);
    }
  }
  for (const auto& s : set_keys) {
    if (owner.count(s.path.text)) {
      throw InputError(s.where + ": set." + s.path.text + ": expected a key that no axis sweeps, found it swept by " +
                       owner[s.path.text]);
    }
  }
  for (std::size_t i = 0; i < sweep.columns.size(); ++i) {
    for (std::size_t j = i + 1; j < sweep.columns.size(); ++j) {
      if (sweep.columns[i] == sweep.columns[j]) throw InputError(file + ": column " + sweep.columns[i] + " twice");
    }
  }

  // exclude: a list of conditions; a run matching every key of one condition is left out.
  std::vector<std::vector<std::pair<std::size_t, std::set<std::string>>>> excludes;
  if (exclude_node.IsDefined()) {
    if (!exclude_node.IsSequence()) {
      reader.Fail(exclude_node, "exclude", "a list of maps from swept keys to values", detail::DescribeNode(exclude_node));
    }
    for (std::size_t e = 0; e < exclude_node.size(); ++e) {
      const YAML::Node condition = exclude_node[e];
      const std::string at = "exclude[" + std::to_string(e) + "]";
      if (!condition.IsMap() || condition.size() == 0) {
        reader.Fail(condition, at, "a map from swept keys to values", detail::DescribeNode(condition));
      }
      std::vector<std::pair<std::size_t, std::set<std::string>>> parsed;
      for (const auto& [k, v] : reader.Items(condition, at)) {
        const std::string name = k.Scalar();
        const auto column = std::find(sweep.columns.begin(), sweep.columns.end(), name);
        if (column == sweep.columns.end()) {
          std::string known;
          for (const auto& c : sweep.columns) known += (known.empty() ? "" : ", ") + c;
          reader.Fail(k, at + "." + name, "a swept key (" + known + ")", "'" + name + "'");
        }
        const std::size_t c = static_cast<std::size_t>(column - sweep.columns.begin());
        const AxisKey* axis_key = nullptr;
        for (const auto& axis : axes) {
          for (const auto& key : axis.keys) {
            if (key.column == name) axis_key = &key;
          }
        }
        std::set<std::string> labels;
        std::vector<YAML::Node> items;
        if (v.IsSequence()) {
          for (const auto& item : v) items.push_back(item);
        } else {
          items.push_back(v);
        }
        for (const auto& item : items) {
          const std::string label = LabelOf(item);
          if (std::find(axis_key->labels.begin(), axis_key->labels.end(), label) == axis_key->labels.end()) {
            std::string known;
            for (const auto& l : axis_key->labels) known += (known.empty() ? "" : ", ") + l;
            reader.Fail(item, at + "." + name, "one of its values (" + known + ")", "'" + label + "'");
          }
          labels.insert(label);
        }
        parsed.emplace_back(c, std::move(labels));
      }
      excludes.push_back(std::move(parsed));
    }
  }

  const YAML::Node base_root = LoadYamlFile(sweep.base_file);
  // Messages name the base as a path from the working directory when it is below it.
  std::string base_shown = fs::relative(base_path, fs::current_path(), ec).string();
  if (ec || base_shown.empty() || base_shown.rfind("..", 0) == 0) base_shown = sweep.base_file;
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
    bool excluded = false;
    for (const auto& condition : excludes) {
      bool all = true;
      for (const auto& [c, labels] : condition) all = all && labels.count(run.labels[c]) > 0;
      excluded = excluded || all;
    }
    if (excluded) continue;

    YAML::Node tree = YAML::Clone(base_root);
    ConfigSource source(base_shown, base_path.parent_path());
    std::vector<std::string> created;
    for (const auto& s : set_keys) {
      created.clear();
      ApplyValue(tree, s.path, ResolvePaths(s.value, s.path.text, sweep_dir), s.where, &created);
      created.push_back(s.path.text);
      for (const auto& p : created) source.AddOverride(p, s.where + " (set " + s.path.text + ")");
    }
    for (std::size_t i = 0; i < parsed_overrides.size(); ++i) {
      ApplyOverride(tree, parsed_overrides[i].first, parsed_overrides[i].second);
      source.AddOverride(parsed_overrides[i].first, overrides[i]);
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      for (const auto& k : axes[a].keys) {
        const std::size_t l = level[a];
        for (const SetKey& s : k.levels[l]) {
          created.clear();
          ApplyValue(tree, s.path, ResolvePaths(s.value, s.path.text, sweep_dir), s.where, &created);
          created.push_back(s.path.text);
          for (const auto& p : created) {
            source.AddOverride(p, s.where + " (" + k.kind + " " + k.column + ": " + k.labels[l] + ")");
          }
        }
      }
    }
    run.index = sweep.runs.size();
    const std::string context = " [in run " + std::to_string(combination + 1) + " of " + std::to_string(total) +
                                " combinations of " + file + ": " + sweep.Describe(run) + "]";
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
      throw InputError(file + ": runs '" + sweep.Describe(sweep.runs[it->second]) + "' and '" + sweep.Describe(run) +
                       "' give the same experiment (run id " + run.id +
                       "): expected every combination to change the config; an axis value may be "
                       "overwritten by a later axis, or equal the base's value through a label");
    }
    ids.emplace(run.id, sweep.runs.size());
    sweep.runs.push_back(std::move(run));
  }
  if (sweep.runs.empty()) throw InputError(file + ": expected at least one run, found every combination excluded");
  return sweep;
}

namespace {

constexpr long kMaxShards = 999999;

// "I/N" checked; what is wrong with it, or empty when it is a slice.
std::string ShardProblem(long index, long count) {
  if (count < 1) return "N = " + std::to_string(count) + " (expected N >= 1)";
  if (index < 1) return "I = " + std::to_string(index) + " (expected I >= 1)";
  if (index > count) return "I = " + std::to_string(index) + " > N = " + std::to_string(count);
  if (count > kMaxShards) return "N = " + std::to_string(count) + " (expected N <= " + std::to_string(kMaxShards) + ")";
  return {};
}

}  // namespace

Shard ParseShard(const std::string& text, const std::string& where) {
  const std::string expected = where + ": expected I/N, two integers with 1 <= I <= N (slice I of N, e.g. 2/8), found '" +
                               text + "'";
  const auto slash = text.find('/');
  auto number = [](const std::string& s, long* out) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *out = std::stol(s);
    return true;
  };
  long index = 0, count = 0;
  if (slash == std::string::npos || text.find('/', slash + 1) != std::string::npos) {
    throw InputError(expected + " (not of the form I/N)");
  }
  if (!number(text.substr(0, slash), &index) || !number(text.substr(slash + 1), &count)) {
    throw InputError(expected + " (I and N must be non-negative integers of at most 6 digits)");
  }
  if (const std::string problem = ShardProblem(index, count); !problem.empty()) {
    throw InputError(expected + ": " + problem);
  }
  return Shard{static_cast<int>(index), static_cast<int>(count)};
}

std::optional<Shard> ShardFromSlurmEnvironment() {
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (count == nullptr || *count == '\0') return std::nullopt;
  // The slice stands in for --shard, so the messages name both.
  const std::string where = "--shard (not given; taken from the Slurm job array's SLURM_ARRAY_TASK_* variables)";
  auto read = [&](const char* name, bool required, long fallback) {
    const char* value = std::getenv(name);
    if (value == nullptr || *value == '\0') {
      if (required) {
        throw InputError(where + ": expected " + name + " to be set with SLURM_ARRAY_TASK_COUNT, found it unset" +
                         " (pass --shard I/N outside a Slurm job array task)");
      }
      return fallback;
    }
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(value, &end, 10);
    if (end == value || *end != '\0' || errno == ERANGE || v < 0 || v > 1000000000L) {
      throw InputError(where + ": " + name + ": expected a non-negative integer, found '" + value + "'");
    }
    return v;
  };
  const long n = read("SLURM_ARRAY_TASK_COUNT", true, 0);
  const long id = read("SLURM_ARRAY_TASK_ID", true, 0);
  const long min = read("SLURM_ARRAY_TASK_MIN", true, 0);
  // Unset: steps of 1; a step of 0 (meaningless) is taken as 1 too, as it always was.
  const long step = std::max(1L, read("SLURM_ARRAY_TASK_STEP", false, 1));
  const std::string variables = "SLURM_ARRAY_TASK_ID=" + std::to_string(id) + ", SLURM_ARRAY_TASK_MIN=" +
                                std::to_string(min) + ", SLURM_ARRAY_TASK_STEP=" + std::to_string(step) +
                                ", SLURM_ARRAY_TASK_COUNT=" + std::to_string(n);
  if (id < min || (id - min) % step != 0) {
    throw InputError(where + ": expected a task id MIN + k * STEP, found " + variables +
                     "; pass --shard I/N");
  }
  const long index = (id - min) / step + 1;
  if (const std::string problem = ShardProblem(index, n); !problem.empty()) {
    throw InputError(where + ": expected a slice I/N with 1 <= I <= N, found " + std::to_string(index) + "/" +
                     std::to_string(n) + ": " + problem + " (I = (ID - MIN) / STEP + 1, N = COUNT; " + variables +
                     "); pass --shard I/N");
  }
  return Shard{static_cast<int>(index), static_cast<int>(n)};
}

}  // namespace counterpoise
