#include "core/framework/config.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include "core/framework/key_path.h"

namespace counterpoise {

namespace detail {

[[noreturn]] void ThrowCheckFailure(const char* condition, const char* file, int line,
                                    const std::string& message) {
  std::ostringstream out;
  out << "internal error: " << file << ":" << line << ": check '" << condition << "' failed";
  if (!message.empty()) out << ": " << message;
  throw std::logic_error(out.str());
}

std::string FormatDouble(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  std::string text(buffer, result.ptr);
  // Keep numbers recognisable as floating point ("2" -> "2.0") so the resolved config reads back
  // with the same type a user would write.
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

std::string DescribeNode(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + " items";
    case YAML::NodeType::Map:
      return "a map";
  }
  return "an unknown node";
}

}  // namespace detail

YAML::Node Lookup(const YAML::Node& node, const std::string& key) {
  if (node.IsMap()) {
    for (const auto& item : node) {
      if (item.first.Scalar() == key) return item.second;
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

// --- ConfigSource -------------------------------------------------------------------------------

ConfigSource::ConfigSource(std::string file, std::filesystem::path base_dir)
    : file_(std::move(file)), base_dir_(std::move(base_dir)) {}

void ConfigSource::AddOverride(const std::string& key_path, const std::string& text) {
  overrides_[key_path] = text;
}

const std::string* ConfigSource::FindOverride(const std::string& key_path) const {
  // An override of "a.b" also covers "a.b.c" and "a.b[2]".
  for (const auto& [path, text] : overrides_) {
    if (key_path == path ||
        (key_path.size() > path.size() && key_path.compare(0, path.size(), path) == 0 &&
         (key_path[path.size()] == '.' || key_path[path.size()] == '['))) {
      return &text;
    }
  }
  return nullptr;
}

std::string ConfigSource::Locate(const std::string& key_path, const YAML::Node& node) const {
  if (const std::string* text = FindOverride(key_path)) return "--set " + *text;
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) return file_;
  return file_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

std::filesystem::path ConfigSource::ResolvePath(const std::string& key_path,
                                                const std::string& value) const {
  std::filesystem::path p(value);
  if (p.is_absolute()) return p.lexically_normal();
  if (FindOverride(key_path) != nullptr || base_dir_.empty()) {
    return (std::filesystem::current_path() / p).lexically_normal();
  }
  return (base_dir_ / p).lexically_normal();
}

// --- FieldSpec ----------------------------------------------------------------------------------

std::string FieldSpec::CheckRange(double v) const {
  const bool low = min_ && (min_exclusive_ ? !(v > *min_) : !(v >= *min_));
  const bool high = max_ && !(v <= *max_);
  if (low || high) return "a number " + Constraints();
  return {};
}

std::string FieldSpec::Constraints() const {
  std::string text;
  if (min_) text += std::string(min_exclusive_ ? "> " : ">= ") + detail::FormatDouble(*min_);
  if (max_) text += std::string(text.empty() ? "" : " and ") + "<= " + detail::FormatDouble(*max_);
  if (!choices_.empty()) {
    text += "one of: ";
    for (std::size_t i = 0; i < choices_.size(); ++i) text += (i ? ", " : "") + choices_[i];
  }
  return text;
}

// --- ConfigReader -------------------------------------------------------------------------------

ConfigReader::ConfigReader(const ConfigSource& source, const YAML::Node& node, std::string path)
    : source_(source), path_(std::move(path)) {
  node_.reset(node);
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
    Fail(path_.empty() ? "(top level)" : path_, node_, "a map of keys", detail::DescribeNode(node_));
  }
  if (node_.IsMap()) {
    // yaml-cpp keeps duplicate keys silently; a config that says a key twice is ambiguous.
    std::set<std::string> keys;
    for (const auto& item : node_) {
      const std::string key = item.first.Scalar();
      if (!keys.insert(key).second) {
        Fail(Child(key), item.first, "each key once", "'" + key + "' a second time");
      }
    }
  }
}

void ConfigReader::Check(bool condition, const char* key, const std::string& expected) {
  if (condition) return;
  const YAML::Node child = Lookup(node_, key);
  Fail(Child(key), child.IsDefined() ? child : node_, expected,
       child.IsDefined() ? detail::DescribeNode(child) : std::string("the default"));
}

void ConfigReader::Finish() {
  if (!node_.IsMap()) return;
  for (const auto& item : node_) {
    const std::string key = item.first.Scalar();
    if (claimed_.count(key)) continue;
    std::string expected = "one of the keys";
    for (const auto& k : claimed_) expected += " " + k;
    if (claimed_.empty()) expected = "no keys here";
    const std::string key_path = Child(key);
    throw InputError(source_.Locate(key_path, item.first) + ": unknown key '" + key_path +
                     "': expected " + expected);
  }
}

void ConfigReader::Fail(const std::string& key_path, const YAML::Node& node,
                        const std::string& expected, const std::string& found) const {
  throw InputError(source_.Locate(key_path, node) + ": " + key_path + ": expected " + expected +
                   ", found " + found);
}

void ConfigReader::FailMissing(const std::string& key_path, const std::string& expected) const {
  throw InputError(source_.Locate(path_, node_) + ": missing required key '" + key_path +
                   "': expected " + expected);
}

void ConfigReader::ReadScalar(const std::string& key_path, const YAML::Node& node, double& value,
                              const FieldSpec& spec) {
  double v = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) {
    Fail(key_path, node, "a number", detail::DescribeNode(node));
  }
  if (!std::isfinite(v)) Fail(key_path, node, "a finite number", detail::DescribeNode(node));
  if (const std::string expected = spec.CheckRange(v); !expected.empty()) {
    Fail(key_path, node, expected, detail::DescribeNode(node));
  }
  value = v;
}

void ConfigReader::ReadScalar(const std::string& key_path, const YAML::Node& node, int& value,
                              const FieldSpec& spec) {
  long long v = 0;
  if (!node.IsScalar() || !YAML::convert<long long>::decode(node, v) ||
      v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    Fail(key_path, node, "an integer", detail::DescribeNode(node));
  }
  if (const std::string expected = spec.CheckRange(static_cast<double>(v)); !expected.empty()) {
    Fail(key_path, node, expected, detail::DescribeNode(node));
  }
  value = static_cast<int>(v);
}

void ConfigReader::ReadScalar(const std::string& key_path, const YAML::Node& node,
                              std::uint64_t& value, const FieldSpec& spec) {
  unsigned long long v = 0;
  const bool negative = node.IsScalar() && !node.Scalar().empty() && node.Scalar()[0] == '-';
  if (!node.IsScalar() || negative || !YAML::convert<unsigned long long>::decode(node, v)) {
    Fail(key_path, node, "a non-negative integer", detail::DescribeNode(node));
  }
  if (const std::string expected = spec.CheckRange(static_cast<double>(v)); !expected.empty()) {
    Fail(key_path, node, expected, detail::DescribeNode(node));
  }
  value = v;
}

void ConfigReader::ReadScalar(const std::string& key_path, const YAML::Node& node, bool& value,
                              const FieldSpec&) {
  bool v = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, v)) {
    Fail(key_path, node, "true or false", detail::DescribeNode(node));
  }
  value = v;
}

void ConfigReader::ReadScalar(const std::string& key_path, const YAML::Node& node,
                              std::string& value, const FieldSpec& spec) {
  if (!node.IsScalar()) Fail(key_path, node, "a string", detail::DescribeNode(node));
  std::string v = node.Scalar();
  const auto& choices = spec.choices();
  if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
    Fail(key_path, node, spec.Constraints(), detail::DescribeNode(node));
  }
  const bool looks_like_path = v.find_first_of("/.") != std::string::npos;
  if (spec.is_path() && !v.empty() && (!spec.is_name_or_path() || looks_like_path)) {
    v = source_.ResolvePath(key_path, v).string();
  }
  value = std::move(v);
}

// --- Free functions -----------------------------------------------------------------------------

std::pair<std::string, std::string> ParseOverride(const std::string& argument) {
  const auto eq = argument.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set " + argument + ": expected KEY.PATH=VALUE, found no '='" +
                     std::string(eq == 0 ? " key" : ""));
  }
  const std::string key = argument.substr(0, eq);
  try {
    ParseKeyPath(key);
  } catch (const KeyPathError& e) {
    throw InputError("--set " + argument + ": expected a dotted key path such as estimator.type or "
                     "plant.simbody_humanoid.payloads[0].mass, found " + e.what());
  }
  return {key, argument.substr(eq + 1)};
}

void ApplyOverride(YAML::Node& root, const std::string& key_path, const std::string& value_text) {
  YAML::Node value;
  try {
    value = YAML::Load(value_text);
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + key_path + "=" + value_text + ": the value is not valid YAML: " +
                     e.msg);
  }
  // The same key paths as a sweep's (core/framework/key_path.h), list items included.
  try {
    SetAtKeyPath(root, ParseKeyPath(key_path), value, MapValue::kReplace);
  } catch (const KeyPathError& e) {
    throw InputError("--set " + key_path + "=" + value_text + ": " + e.what());
  }
}

YAML::Node LoadYamlFile(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) throw InputError(path + ": no such file");
  // A folder on the way that cannot be searched is not the same as a missing file.
  if (ec) throw InputError(path + ": cannot be read: " + ec.message());
  if (status.type() == std::filesystem::file_type::directory) {
    throw InputError(path + ": expected a YAML file, found a directory");
  }
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read (permission denied?)");
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot be read");
  return ParseYaml(text.str(), path);
}

YAML::Node ParseYaml(const std::string& text, const std::string& source) {
  try {
    YAML::Node node = YAML::Load(text);
    if (!node.IsDefined() || node.IsNull()) return YAML::Node(YAML::NodeType::Map);
    return node;
  } catch (const YAML::Exception& e) {
    // A mark is null (-1) when yaml-cpp cannot say where, e.g. for a document nested too deeply.
    const std::string where =
        e.mark.is_null() ? source
                         : source + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
    throw InputError(where + ": not valid YAML: " + e.msg);
  }
}

std::string EmitYaml(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << node;
  std::string text = out.c_str();
  text += "\n";
  return text;
}

}  // namespace counterpoise
