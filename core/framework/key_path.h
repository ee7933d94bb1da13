// Key paths into a YAML tree, as `--set` and sweep files address a value:
// `plant.simbody_humanoid.payloads[0].mass`, map keys separated by '.', list items by [index].
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <vector>

#include "core/framework/errors.h"

namespace counterpoise {

/// One step of a key path: a map key, then any list indices ("payloads[0]").
struct KeyPathStep {
  std::string key;
  std::vector<std::size_t> indices;
};

struct KeyPath {
  std::string text;
  std::vector<KeyPathStep> steps;
};

/// A key path that cannot be parsed or set; what() says why, without the caller's context
/// (which flag or file), which the caller adds.
class KeyPathError : public InputError {
 public:
  using InputError::InputError;
};

/// Parses "a.b[0][1].c". Throws KeyPathError naming the part that is not a key with optional
/// [index] suffixes: "'b[x]' in it", or "an empty part" for "a..b".
KeyPath ParseKeyPath(const std::string& text);

/// How SetAtKeyPath treats a map value given for a map already there.
enum class MapValue { kReplace, kMerge };

/// Sets the value at `path` in `root` to a copy of `value`. Maps missing on the way are created
/// (their paths appended to `created` when given); a list item must exist. With MapValue::kMerge,
/// a map value is merged into a map already there, keeping its other keys. Throws KeyPathError
/// when the path runs through something that is not a map ("'plant.x' is not a map, so it has no
/// key 'y'") or names a list item that does not exist ("'...payloads' has 1 items, so no item [3]").
void SetAtKeyPath(YAML::Node& root, const KeyPath& path, const YAML::Node& value, MapValue maps,
                  std::vector<std::string>* created = nullptr);

}  // namespace counterpoise
