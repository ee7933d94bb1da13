#include "core/sweep/sweep.h"

#include <algorithm>
#include <cstdint>

#include "core/framework/config.h"

namespace counterpoise {
namespace {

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

}  // namespace counterpoise
