// Strict, typed configuration.
//
// A config struct lists its keys once, in a Visit method; the same list drives strict loading,
// writing of the resolved config and the key reference that `counterpoise plugins` prints:
//
//   struct WindowConfig {
//     int window = 200;
//     double rate = 50.0;
//     template <class Archive> void Visit(Archive& a) {
//       a("window", window, Doc("samples in the sliding window").Min(1));
//       a("rate", rate, Doc("solves per second [Hz]").Greater(0));
//     }
//   };
//
// Loading is strict: an unknown key, a missing required key, a wrong type or an out-of-range value
// throws InputError naming FILE:LINE:COL (or the --set override), the full key path, what was
// expected and what was found.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "core/framework/errors.h"

namespace counterpoise {

/// Where configuration text came from: a file, and the command-line overrides applied to it.
class ConfigSource {
 public:
  /// `file` as the user named it (shown in messages); `base_dir` resolves relative paths in it.
  explicit ConfigSource(std::string file = "<config>", std::filesystem::path base_dir = {});

  /// Records that `key_path` (e.g. "estimator.type") was set on the command line by `text`.
  void AddOverride(const std::string& key_path, const std::string& text);

  /// "FILE:LINE:COL" for a node read from the file, or "--set TEXT" for an override.
  std::string Locate(const std::string& key_path, const YAML::Node& node) const;

  /// Resolves a path written at `key_path`: relative to the file's folder, or to the working
  /// directory for a command-line override.
  std::filesystem::path ResolvePath(const std::string& key_path, const std::string& value) const;

  const std::string& file() const { return file_; }

 private:
  const std::string* FindOverride(const std::string& key_path) const;

  std::string file_;
  std::filesystem::path base_dir_;
  std::map<std::string, std::string> overrides_;
};

/// Documentation and constraints of one config key.
class FieldSpec {
 public:
  explicit FieldSpec(std::string doc) : doc_(std::move(doc)) {}

  FieldSpec& Min(double v) { min_ = v; return *this; }
  FieldSpec& Max(double v) { max_ = v; return *this; }
  /// Strictly greater than v.
  FieldSpec& Greater(double v) { min_ = v; min_exclusive_ = true; return *this; }
  FieldSpec& OneOf(std::vector<std::string> choices) { choices_ = std::move(choices); return *this; }
  /// The key must be present: its default is not used.
  FieldSpec& Required() { required_ = true; return *this; }
  /// A file-system path, resolved relative to the config file's folder.
  FieldSpec& Path() { path_ = true; return *this; }
  /// A built-in name, or (when it contains '/' or a '.') a path resolved like Path().
  FieldSpec& NameOrPath() { path_ = true; name_or_path_ = true; return *this; }

  const std::string& doc() const { return doc_; }
  bool required() const { return required_; }
  bool is_path() const { return path_; }
  bool is_name_or_path() const { return name_or_path_; }
  const std::vector<std::string>& choices() const { return choices_; }
  /// Empty when `v` is allowed, otherwise what was expected (e.g. "a number >= 1").
  std::string CheckRange(double v) const;
  /// Human-readable constraints, e.g. ">= 1" or "one of: a, b"; empty when unconstrained.
  std::string Constraints() const;

 private:
  std::string doc_;
  std::optional<double> min_, max_;
  bool min_exclusive_ = false;
  std::vector<std::string> choices_;
  bool required_ = false;
  bool path_ = false;
  bool name_or_path_ = false;
};

inline FieldSpec Doc(std::string doc) { return FieldSpec(std::move(doc)); }

namespace detail {
// A config struct is one with a Visit(archive) method; detect it with a probe archive.
struct ProbeArchive {
  template <class V>
  void operator()(const char*, V&, const FieldSpec&) {}
  void Check(bool, const char*, const std::string&) {}
};
template <class T, class = void>
struct HasVisit : std::false_type {};
template <class T>
struct HasVisit<T, std::void_t<decltype(std::declval<T&>().Visit(std::declval<ProbeArchive&>()))>>
    : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
/// A map from names to numbers or to scalar values given as text.
template <class T>
struct IsNameMap : std::false_type {};
template <>
struct IsNameMap<std::map<std::string, double>> : std::true_type {};
template <>
struct IsNameMap<std::map<std::string, std::string>> : std::true_type {};

std::string FormatDouble(double v);
std::string DescribeNode(const YAML::Node& node);
}  // namespace detail

/// The value at `key` of a map, or an undefined node when `node` is no map or has no such key
/// (yaml-cpp's own operator[] hands back a node that throws on use).
YAML::Node Lookup(const YAML::Node& node, const std::string& key);

namespace detail {
}  // namespace detail

/// Reads a YAML map into a config struct, strictly. Used as the archive of Visit.
class ConfigReader {
 public:
  ConfigReader(const ConfigSource& source, const YAML::Node& node, std::string path);

  template <class T>
  void operator()(const char* key, T& value, const FieldSpec& spec);

  /// A cross-key condition, checked after the keys it involves: fails at `key` with `expected`.
  void Check(bool condition, const char* key, const std::string& expected);

  /// Marks a key as handled by the caller, so that Finish() accepts it.
  void Claim(const std::string& key) { claimed_.insert(key); }

  /// Fails on every key of the map that no field claimed.
  void Finish();

  [[noreturn]] void Fail(const std::string& key_path, const YAML::Node& node,
                         const std::string& expected, const std::string& found) const;
  [[noreturn]] void FailMissing(const std::string& key_path, const std::string& expected) const;

  const ConfigSource& source() const { return source_; }
  std::string Child(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  template <class T>
  void Read(const std::string& key_path, const YAML::Node& node, T& value, const FieldSpec& spec);

 private:
  void ReadScalar(const std::string& key_path, const YAML::Node& node, double& value,
                  const FieldSpec& spec);
  void ReadScalar(const std::string& key_path, const YAML::Node& node, int& value,
                  const FieldSpec& spec);
  void ReadScalar(const std::string& key_path, const YAML::Node& node, std::uint64_t& value,
                  const FieldSpec& spec);
  void ReadScalar(const std::string& key_path, const YAML::Node& node, bool& value,
                  const FieldSpec& spec);
  void ReadScalar(const std::string& key_path, const YAML::Node& node, std::string& value,
                  const FieldSpec& spec);

  const ConfigSource& source_;
  YAML::Node node_;
  std::string path_;
  std::set<std::string> claimed_;
};

/// Reads a whole config struct from `node` (a map, or null for all defaults).
template <class T>
T ReadConfig(const ConfigSource& source, const YAML::Node& node, const std::string& path) {
  T value{};
  ConfigReader reader(source, node, path);
  value.Visit(reader);
  reader.Finish();
  return value;
}

/// Writes a config struct as YAML, every key with its value (the resolved config).
class ConfigWriter {
 public:
  template <class T>
  void operator()(const char* key, const T& value, const FieldSpec&) {
    node_[key] = ToNode(value);
  }
  void Check(bool, const char*, const std::string&) {}
  const YAML::Node& node() const { return node_; }

  template <class T>
  static YAML::Node ToNode(const T& value);

 private:
  YAML::Node node_{YAML::NodeType::Map};
};

template <class T>
YAML::Node WriteConfig(const T& value) {
  ConfigWriter writer;
  const_cast<T&>(value).Visit(writer);  // Visit is shared by readers; writers only read fields.
  return writer.node();
}

/// One key of a config struct, as `counterpoise plugins` and docs/config.md list it.
struct KeyDoc {
  std::string key;           ///< dotted path below the component's section
  std::string type;          ///< "number", "integer", "bool", "string", "list", ...
  std::string default_text;  ///< the default, as YAML
  std::string doc;
  std::string constraints;
};

class ConfigLister {
 public:
  explicit ConfigLister(std::string prefix = {}) : prefix_(std::move(prefix)) {}
  template <class T>
  void operator()(const char* key, T& value, const FieldSpec& spec);
  void Check(bool, const char*, const std::string&) {}
  const std::vector<KeyDoc>& keys() const { return keys_; }

 private:
  std::string prefix_;
  std::vector<KeyDoc> keys_;
};

template <class T>
std::vector<KeyDoc> ListConfigKeys() {
  T value{};
  ConfigLister lister;
  value.Visit(lister);
  return lister.keys();
}

/// Sets `key_path` in `root` to the YAML value `value_text`, creating maps on the way; the key
/// path is a sweep's (core/framework/key_path.h), so `payloads[0].mass` sets a list item's key.
/// Throws InputError when the text is not YAML, or the path runs through a non-map or names a
/// list item that does not exist.
void ApplyOverride(YAML::Node& root, const std::string& key_path, const std::string& value_text);

/// Parses "key.path=value" as given to --set; throws InputError on a malformed argument.
std::pair<std::string, std::string> ParseOverride(const std::string& argument);

/// Loads a YAML file; throws InputError with the file, line and column of a syntax error.
YAML::Node LoadYamlFile(const std::string& path);

/// The same from YAML text; `source` names it in messages. An empty document is an empty map.
YAML::Node ParseYaml(const std::string& text, const std::string& source);

/// Emits a YAML node as block-style text ending in a newline.
std::string EmitYaml(const YAML::Node& node);

// ---------------------------------------------------------------------------------------------
// Implementation of the templates.

template <class T>
void ConfigReader::operator()(const char* key, T& value, const FieldSpec& spec) {
  claimed_.insert(key);
  const std::string key_path = Child(key);
  const YAML::Node child = Lookup(node_, key);
  if (!child.IsDefined() || child.IsNull()) {
    if (spec.required()) {
      FailMissing(key_path, spec.doc().empty() ? std::string("a value") : spec.doc());
    }
    return;  // keep the default
  }
  Read(key_path, child, value, spec);
}

template <class T>
void ConfigReader::Read(const std::string& key_path, const YAML::Node& node, T& value,
                        const FieldSpec& spec) {
  if constexpr (detail::HasVisit<T>::value) {
    if (!node.IsMap()) Fail(key_path, node, "a map of keys", detail::DescribeNode(node));
    T parsed = value;  // start from the current (default) values
    ConfigReader sub(source_, node, key_path);
    parsed.Visit(sub);
    sub.Finish();
    value = std::move(parsed);
  } else if constexpr (detail::IsVector<T>::value) {
    using Element = typename T::value_type;
    if (!node.IsSequence()) Fail(key_path, node, "a list", detail::DescribeNode(node));
    T parsed;
    for (std::size_t i = 0; i < node.size(); ++i) {
      Element element{};
      Read(key_path + "[" + std::to_string(i) + "]", node[i], element, spec);
      parsed.push_back(std::move(element));
    }
    value = std::move(parsed);
  } else if constexpr (detail::IsNameMap<T>::value) {
    constexpr bool numbers = std::is_same_v<typename T::mapped_type, double>;
    if (!node.IsMap()) {
      Fail(key_path, node, numbers ? "a map of names to numbers" : "a map of names to values", detail::DescribeNode(node));
    }
    T parsed;
    for (const auto& item : node) {
      // yaml-cpp throws its own exception for a key that is a list or a map.
      if (!item.first.IsScalar()) Fail(key_path, item.first, "a name as each key", detail::DescribeNode(item.first));
      const std::string name = item.first.Scalar();
      typename T::mapped_type v{};
      ReadScalar(key_path + "." + name, item.second, v, spec);
      if (!parsed.emplace(name, v).second) {
        Fail(key_path + "." + name, item.first, "each key once", "a duplicate key");
      }
    }
    value = std::move(parsed);
  } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
    constexpr int n = T::RowsAtCompileTime;
    static_assert(n > 0 && T::ColsAtCompileTime == 1, "only fixed-size vectors are config values");
    const std::string expected = "a list of " + std::to_string(n) + " numbers";
    if (!node.IsSequence() || node.size() != static_cast<std::size_t>(n)) {
      Fail(key_path, node, expected, detail::DescribeNode(node));
    }
    T parsed;
    for (int i = 0; i < n; ++i) {
      ReadScalar(key_path + "[" + std::to_string(i) + "]", node[i], parsed[i], spec);
    }
    value = parsed;
  } else {
    ReadScalar(key_path, node, value, spec);
  }
}

template <class T>
YAML::Node ConfigWriter::ToNode(const T& value) {
  if constexpr (detail::HasVisit<T>::value) {
    return WriteConfig(value);
  } else if constexpr (detail::IsVector<T>::value) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& element : value) list.push_back(ToNode(element));
    if constexpr (!detail::HasVisit<typename T::value_type>::value) list.SetStyle(YAML::EmitterStyle::Flow);
    return list;
  } else if constexpr (detail::IsNameMap<T>::value) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [k, v] : value) {
      if constexpr (std::is_same_v<typename T::mapped_type, double>) {
        map[k] = detail::FormatDouble(v);
      } else {
        map[k] = v;
      }
    }
    return map;
  } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (int i = 0; i < value.size(); ++i) list.push_back(detail::FormatDouble(value[i]));
    list.SetStyle(YAML::EmitterStyle::Flow);
    return list;
  } else if constexpr (std::is_same_v<T, double>) {
    return YAML::Node(detail::FormatDouble(value));
  } else if constexpr (std::is_same_v<T, bool>) {
    return YAML::Node(value ? "true" : "false");
  } else {
    return YAML::Node(value);
  }
}

template <class T>
void ConfigLister::operator()(const char* key, T& value, const FieldSpec& spec) {
  const std::string path = prefix_.empty() ? key : prefix_ + "." + key;
  if constexpr (detail::HasVisit<T>::value) {
    ConfigLister sub(path);
    value.Visit(sub);
    keys_.insert(keys_.end(), sub.keys().begin(), sub.keys().end());
    return;
  } else {
    KeyDoc doc;
    doc.key = path;
    if constexpr (std::is_same_v<T, double>) doc.type = "number";
    else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) doc.type = "integer";
    else if constexpr (std::is_same_v<T, bool>) doc.type = "bool";
    else if constexpr (std::is_same_v<T, std::string>) doc.type = spec.is_path() ? "path" : "string";
    else if constexpr (detail::IsNameMap<T>::value) doc.type = "map";
    else if constexpr (detail::IsVector<T>::value) doc.type = "list";
    else doc.type = "vector";
    doc.default_text = spec.required() ? std::string("(required)") : EmitYaml(ConfigWriter::ToNode(value));
    while (!doc.default_text.empty() && doc.default_text.back() == '\n') doc.default_text.pop_back();
    doc.doc = spec.doc();
    doc.constraints = spec.Constraints();
    keys_.push_back(std::move(doc));
    if constexpr (detail::IsVector<T>::value) {
      // The keys of each element of a list of maps, as `list[].key`.
      if constexpr (detail::HasVisit<typename T::value_type>::value) {
        typename T::value_type element{};
        ConfigLister sub(path + "[]");
        element.Visit(sub);
        keys_.insert(keys_.end(), sub.keys().begin(), sub.keys().end());
      }
    }
  }
}

}  // namespace counterpoise
