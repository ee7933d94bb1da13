// The sections of a sweep file (docs/sweeps.md), read and checked: base, set, grid, zip, variants,
// seeds and exclude, each with the FILE:LINE:COL of its values for messages. Expansion into runs
// is sweep_expansion.h's.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/framework/key_path.h"

namespace counterpoise::detail {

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

// One condition of `exclude`: per column (its index in the sweep's columns), the labels it matches.
using ExcludeCondition = std::vector<std::pair<std::size_t, std::set<std::string>>>;

class SweepReader {
 public:
  explicit SweepReader(std::string file) : file_(std::move(file)) {}

  std::string Where(const YAML::Node& node) const;

  [[noreturn]] void Fail(const YAML::Node& node, const std::string& key, const std::string& expected,
                         const std::string& found) const;

  // Keys of a map, each once, in file order.
  std::vector<std::pair<YAML::Node, YAML::Node>> Items(const YAML::Node& map, const std::string& key) const;

  // The key path of a sweep key, parsed as `--set` parses one (core/framework/key_path.h).
  KeyPath ParseKeyPath(const YAML::Node& key_node, const std::string& section) const;

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// The top-level keys of a sweep file as read in file order; base, seeds and exclude are read
// once the others are known.
struct SweepSections {
  std::string description;
  double time_limit_s = 0;
  std::vector<SetKey> set_keys;
  std::vector<Axis> axes;  // grid keys and zip groups in file order
  // Undefined until the file names them (a default Node would be a defined null).
  YAML::Node base{YAML::NodeType::Undefined};
  YAML::Node seeds{YAML::NodeType::Undefined};
  YAML::Node exclude{YAML::NodeType::Undefined};
};

// Reads the top-level map: every key known and once, each section of the right shape.
SweepSections ReadSections(const SweepReader& reader, const YAML::Node& root);

// The base experiment's path (relative to the sweep file's folder), which must be a file.
std::filesystem::path ReadBase(const SweepReader& reader, const YAML::Node& base, const std::filesystem::path& sweep_dir);

// The seed axis: a number of seeds (1 … N) or a list of distinct seeds.
Axis ReadSeeds(const SweepReader& reader, const YAML::Node& seeds);

// The summary's swept columns, in axis order; a key swept by two axes, or set by `set` and swept,
// is refused.
std::vector<std::string> SweptColumns(const std::string& file, const std::vector<Axis>& axes,
                                      const std::vector<SetKey>& set_keys);

// `exclude`: a list of conditions on swept keys and their values (none when it is undefined).
std::vector<ExcludeCondition> ReadExcludes(const SweepReader& reader, const YAML::Node& exclude,
                                           const std::vector<std::string>& columns, const std::vector<Axis>& axes);

// The summary cell of a value: its text for a scalar, flow-style YAML otherwise.
std::string LabelOf(const YAML::Node& value);

}  // namespace counterpoise::detail
