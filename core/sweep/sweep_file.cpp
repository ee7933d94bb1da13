#include "core/sweep/sweep_file.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/framework/config.h"
#include "core/framework/errors.h"

namespace counterpoise::detail {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kTopLevelKeys = {"base", "description", "exclude", "grid",    "seeds",
                                                "set",  "time_limit",  "variants", "zip"};

void ReadGrid(const SweepReader& reader, const std::string& key, const YAML::Node& value, std::vector<Axis>* axes) {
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
    axes->push_back({{std::move(axis_key)}});
  }
}

void ReadZip(const SweepReader& reader, const std::string& key, const YAML::Node& value, std::vector<Axis>* axes) {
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
    axes->push_back(std::move(axis));
  }
}

// Named axes: each level a label and the keys it sets, e.g. a controller configuration that needs
// several keys, or a scenario that touches several sections.
void ReadVariants(const SweepReader& reader, const std::string& key, const YAML::Node& value, std::vector<Axis>* axes) {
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
    axes->push_back({{std::move(axis_key)}});
  }
}

}  // namespace

std::string SweepReader::Where(const YAML::Node& node) const {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) return file_;
  return file_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

void SweepReader::Fail(const YAML::Node& node, const std::string& key, const std::string& expected,
                       const std::string& found) const {
  throw InputError(Where(node) + ": " + key + ": expected " + expected + ", found " + found);
}

std::vector<std::pair<YAML::Node, YAML::Node>> SweepReader::Items(const YAML::Node& map, const std::string& key) const {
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

KeyPath SweepReader::ParseKeyPath(const YAML::Node& key_node, const std::string& section) const {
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

std::string LabelOf(const YAML::Node& value) {
  if (value.IsScalar()) return value.Scalar();
  if (value.IsNull()) return "null";
  YAML::Emitter out;
  out << YAML::Flow << value;
  return out.c_str();
}

SweepSections ReadSections(const SweepReader& reader, const YAML::Node& root) {
  SweepSections sections;
  for (const auto& [key_node, value] : reader.Items(root, "")) {
    const std::string key = key_node.Scalar();
    if (std::find(kTopLevelKeys.begin(), kTopLevelKeys.end(), key) == kTopLevelKeys.end()) {
      std::string expected;
      for (const auto& k : kTopLevelKeys) expected += " " + k;
      throw InputError(reader.Where(key_node) + ": unknown key '" + key + "': expected one of the keys" + expected);
    }
    if (key == "description") {
      if (!value.IsScalar()) reader.Fail(value, key, "a string", detail::DescribeNode(value));
      sections.description = value.Scalar();
    } else if (key == "base") {
      sections.base = value;
    } else if (key == "time_limit") {
      double v = 0;
      if (!value.IsScalar() || !YAML::convert<double>::decode(value, v) || !std::isfinite(v) || v < 0) {
        reader.Fail(value, key, "a wall-clock limit per run in seconds, >= 0 (0: none)", detail::DescribeNode(value));
      }
      sections.time_limit_s = v;
    } else if (key == "set") {
      if (!value.IsMap()) reader.Fail(value, key, "a map of key paths to values", detail::DescribeNode(value));
      for (const auto& [k, v] : reader.Items(value, key)) {
        sections.set_keys.push_back({reader.ParseKeyPath(k, key), v, reader.Where(v)});
      }
    } else if (key == "grid") {
      ReadGrid(reader, key, value, &sections.axes);
    } else if (key == "zip") {
      ReadZip(reader, key, value, &sections.axes);
    } else if (key == "variants") {
      ReadVariants(reader, key, value, &sections.axes);
    } else if (key == "seeds") {
      sections.seeds = value;
    } else if (key == "exclude") {
      sections.exclude = value;
    }
  }
  return sections;
}

fs::path ReadBase(const SweepReader& reader, const YAML::Node& base, const fs::path& sweep_dir) {
  if (!base.IsDefined()) {
    throw InputError(reader.file() + ": missing required key 'base': expected the experiment file the sweep varies");
  }
  if (!base.IsScalar() || base.Scalar().empty()) {
    reader.Fail(base, "base", "the path of an experiment file", detail::DescribeNode(base));
  }
  const fs::path base_path = fs::path(base.Scalar()).is_absolute() ? fs::path(base.Scalar())
                                                                   : (sweep_dir / base.Scalar()).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(base_path, ec)) {
    reader.Fail(base, "base", "an experiment file (relative to the sweep file's folder)",
                "'" + base.Scalar() + "' (no such file: " + base_path.string() + ")");
  }
  return base_path;
}

Axis ReadSeeds(const SweepReader& reader, const YAML::Node& seeds) {
  AxisKey axis_key;
  KeyPath seed_path;
  seed_path.text = "seed";
  seed_path.steps = {{"seed", {}}};
  axis_key.column = "seed";
  axis_key.kind = "seeds";
  const std::string expected = "a number of seeds (1, 2, … N) or a list of distinct non-negative integers";
  unsigned long long n = 0;
  if (seeds.IsScalar()) {
    const bool negative = !seeds.Scalar().empty() && seeds.Scalar()[0] == '-';
    if (negative || !YAML::convert<unsigned long long>::decode(seeds, n) || n < 1 || n > 100000) {
      reader.Fail(seeds, "seeds", expected, detail::DescribeNode(seeds));
    }
    for (unsigned long long s = 1; s <= n; ++s) {
      const std::string text = std::to_string(s);
      axis_key.Add({{seed_path, YAML::Node(text), reader.Where(seeds)}}, text, reader.Where(seeds));
    }
  } else if (seeds.IsSequence() && seeds.size() > 0) {
    for (const auto& item : seeds) {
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
    reader.Fail(seeds, "seeds", expected, detail::DescribeNode(seeds));
  }
  return {{std::move(axis_key)}};
}

std::vector<std::string> SweptColumns(const std::string& file, const std::vector<Axis>& axes,
                                      const std::vector<SetKey>& set_keys) {
  // Every swept key once: a key set by two axes, or by `set` and an axis, is ambiguous (variants
  // may share keys: each level says what it sets).
  std::vector<std::string> columns;
  std::map<std::string, std::string> owner;
  for (const auto& axis : axes) {
    for (const auto& k : axis.keys) {
      if (owner.count(k.column)) {
        throw InputError(k.where.front() + ": " + k.kind + "." + k.column +
                         ": expected each key path and axis name in one axis only, found it also in " + owner[k.column]);
      }
      owner[k.column] = k.kind + " (" + k.where.front() + ")";
      columns.push_back(k.column);
    }
  }
  for (const auto& s : set_keys) {
    if (owner.count(s.path.text)) {
      throw InputError(s.where + ": set." + s.path.text + ": expected a key that no axis sweeps, found it swept by " +
                       owner[s.path.text]);
    }
  }
  for (std::size_t i = 0; i < columns.size(); ++i) {
    for (std::size_t j = i + 1; j < columns.size(); ++j) {
      if (columns[i] == columns[j]) throw InputError(file + ": column " + columns[i] + " twice");
    }
  }
  return columns;
}

std::vector<ExcludeCondition> ReadExcludes(const SweepReader& reader, const YAML::Node& exclude,
                                           const std::vector<std::string>& columns, const std::vector<Axis>& axes) {
  // A list of conditions; a run matching every key of one condition is left out.
  std::vector<ExcludeCondition> excludes;
  if (!exclude.IsDefined()) return excludes;
  if (!exclude.IsSequence()) {
    reader.Fail(exclude, "exclude", "a list of maps from swept keys to values", detail::DescribeNode(exclude));
  }
  for (std::size_t e = 0; e < exclude.size(); ++e) {
    const YAML::Node condition = exclude[e];
    const std::string at = "exclude[" + std::to_string(e) + "]";
    if (!condition.IsMap() || condition.size() == 0) {
      reader.Fail(condition, at, "a map from swept keys to values", detail::DescribeNode(condition));
    }
    ExcludeCondition parsed;
    for (const auto& [k, v] : reader.Items(condition, at)) {
      const std::string name = k.Scalar();
      const auto column = std::find(columns.begin(), columns.end(), name);
      if (column == columns.end()) {
        std::string known;
        for (const auto& c : columns) known += (known.empty() ? "" : ", ") + c;
        reader.Fail(k, at + "." + name, "a swept key (" + known + ")", "'" + name + "'");
      }
      const std::size_t c = static_cast<std::size_t>(column - columns.begin());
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
  return excludes;
}

}  // namespace counterpoise::detail
