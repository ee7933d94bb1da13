#include "core/framework/key_path.h"

#include <functional>

#include "core/framework/config.h"

namespace counterpoise {

KeyPath ParseKeyPath(const std::string& text) {
  KeyPath path;
  path.text = text;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto dot = text.find('.', start);
    const std::string part = text.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    start = dot == std::string::npos ? text.size() + 1 : dot + 1;
    if (part.empty()) throw KeyPathError("an empty part in '" + text + "'");
    KeyPathStep step;
    const auto bracket = part.find('[');
    step.key = part.substr(0, bracket);
    bool ok = !step.key.empty() && step.key.find(']') == std::string::npos;
    for (std::size_t at = bracket; ok && at != std::string::npos && at < part.size();) {
      const auto close = part.find(']', at);
      if (part[at] != '[' || close == std::string::npos || close == at + 1) {
        ok = false;
        break;
      }
      const std::string digits = part.substr(at + 1, close - at - 1);
      ok = digits.find_first_not_of("0123456789") == std::string::npos;
      if (ok) step.indices.push_back(std::stoul(digits));
      at = close + 1;
    }
    if (!ok) throw KeyPathError("'" + part + "' in it");
    path.steps.push_back(std::move(step));
  }
  return path;
}

void SetAtKeyPath(YAML::Node& root, const KeyPath& path, const YAML::Node& value, MapValue maps,
                  std::vector<std::string>* created) {
  auto fail = [&](const std::string& walked, const std::string& what) {
    throw KeyPathError((walked.empty() ? std::string("the experiment") : "'" + walked + "'") + " " + what);
  };
  auto note_created = [&](const std::string& walked) {
    if (created != nullptr) created->push_back(walked);
  };
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node current;
  current.reset(root);
  std::string walked;
  for (std::size_t s = 0; s < path.steps.size(); ++s) {
    const KeyPathStep& step = path.steps[s];
    const bool last = s + 1 == path.steps.size();
    if (!current.IsMap()) fail(walked, "is not a map, so it has no key '" + step.key + "'");
    walked += (walked.empty() ? "" : ".") + step.key;
    YAML::Node next = Lookup(current, step.key);
    if (step.indices.empty() && last) {
      std::function<void(YAML::Node&, const YAML::Node&)> merge = [&](YAML::Node& target, const YAML::Node& v) {
        for (const auto& item : v) {
          const std::string k = item.first.Scalar();
          YAML::Node existing = Lookup(target, k);
          if (existing.IsDefined() && existing.IsMap() && item.second.IsMap()) {
            merge(existing, item.second);
          } else {
            target[k] = YAML::Clone(item.second);
          }
        }
      };
      if (maps == MapValue::kMerge && next.IsDefined() && next.IsMap() && value.IsMap()) {
        merge(next, value);
      } else {
        if (!next.IsDefined()) note_created(walked);
        current[step.key] = YAML::Clone(value);
      }
      return;
    }
    if (!next.IsDefined() || next.IsNull()) {
      if (!step.indices.empty()) fail(walked, "is not in the experiment, so it has no list items");
      current[step.key] = YAML::Node(YAML::NodeType::Map);
      next.reset(Lookup(current, step.key));
      note_created(walked);
    }
    for (std::size_t i = 0; i < step.indices.size(); ++i) {
      const std::size_t index = step.indices[i];
      if (!next.IsSequence() || index >= next.size()) {
        fail(walked, next.IsSequence() ? "has " + std::to_string(next.size()) + " items, so no item [" +
                                             std::to_string(index) + "]"
                                       : "is not a list, so it has no item [" + std::to_string(index) + "]");
      }
      walked += "[" + std::to_string(index) + "]";
      if (last && i + 1 == step.indices.size()) {
        YAML::Node element = next[index];
        if (maps == MapValue::kMerge && element.IsMap() && value.IsMap()) {
          for (const auto& item : value) element[item.first.Scalar()] = YAML::Clone(item.second);
        } else {
          next[index] = YAML::Clone(value);
        }
        return;
      }
      YAML::Node element = next[index];
      next.reset(element);
    }
    current.reset(next);
  }
}

}  // namespace counterpoise
