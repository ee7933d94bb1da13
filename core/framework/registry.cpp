#include "core/framework/registry.h"

#include <algorithm>
#include <cstring>

#include "core/framework/plugin_registration.h"

namespace counterpoise {

template <class Interface>
const ComponentEntry<Interface>* Registry<Interface>::Find(const std::string& name) const {
  for (const auto& entry : entries_) {
    if (entry.name == name) return &entry;
  }
  return nullptr;
}

template <class Interface>
const ComponentEntry<Interface>* Registry<Interface>::Default() const {
  for (const auto& entry : entries_) {
    if (entry.is_default) return &entry;
  }
  return nullptr;
}

template <class Interface>
const ComponentEntry<Interface>& Registry<Interface>::Get(const std::string& name) const {
  if (const auto* entry = Find(name)) return *entry;
  std::string known;
  for (const auto& n : Names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError(std::string("no ") + ComponentTraits<Interface>::kKind + " type '" + name +
                   "' is registered; registered: " + (known.empty() ? "none" : known));
}

template <class Interface>
std::vector<std::string> Registry<Interface>::Names() const {
  std::vector<std::string> names;
  for (const auto& entry : entries_) names.push_back(entry.name);
  std::sort(names.begin(), names.end());
  return names;
}

template <class Interface>
void Registry<Interface>::Add(ComponentEntry<Interface> entry) {
  if (const auto* existing = Find(entry.name)) {
    throw InputError(std::string(ComponentTraits<Interface>::kKind) + " type '" + entry.name +
                     "' is already registered by " + existing->origin);
  }
  if (const auto* other = Default(); other != nullptr && entry.is_default) {
    throw InputError(std::string(ComponentTraits<Interface>::kKind) + " type '" + entry.name +
                     "' is registered as the default, but '" + other->name + "' (" + other->origin +
                     ") already is");
  }
  entries_.push_back(std::move(entry));
}

namespace detail {

template <class Interface>
Registry<Interface>& RegistryStorage() {
  static Registry<Interface> registry;
  return registry;
}

}  // namespace detail

// The registries as everyone else sees them: with the built-in components loaded.
template <>
Registry<Plant>& GetRegistry<Plant>() {
  detail::EnsureBuiltinComponents();
  return detail::RegistryStorage<Plant>();
}
template <>
Registry<PayloadEstimator>& GetRegistry<PayloadEstimator>() {
  detail::EnsureBuiltinComponents();
  return detail::RegistryStorage<PayloadEstimator>();
}
template <>
Registry<BalanceController>& GetRegistry<BalanceController>() {
  detail::EnsureBuiltinComponents();
  return detail::RegistryStorage<BalanceController>();
}

std::string BuildContext::KeyPath(const std::string& sub) const {
  if (key.empty()) return sub;
  if (sub.empty()) return key;
  return key + (sub.front() == '[' ? "" : ".") + sub;
}

void BuildContext::Fail(const std::string& sub, const std::string& expected, const std::string& found) const {
  // The node of `sub`, as deep as the section has it: "payloads[2].hand" → node["payloads"][2]["hand"].
  YAML::Node at;
  at.reset(node);
  std::size_t i = 0;
  while (i < sub.size() && at.IsDefined()) {
    YAML::Node next;
    if (sub[i] == '.') {
      ++i;
      continue;
    }
    if (sub[i] == '[') {
      const std::size_t close = sub.find(']', i);
      if (close == std::string::npos) break;
      const std::size_t index = std::stoul(sub.substr(i + 1, close - i - 1));
      if (!at.IsSequence() || index >= at.size()) break;
      next.reset(at[index]);
      i = close + 1;
    } else {
      const std::size_t end = sub.find_first_of(".[", i);
      const std::string name = sub.substr(i, end == std::string::npos ? std::string::npos : end - i);
      if (!at.IsMap() || !at[name].IsDefined()) break;
      next.reset(at[name]);
      i = end == std::string::npos ? sub.size() : end;
    }
    at.reset(next);
  }
  const std::string path = KeyPath(sub);
  const std::string where = source != nullptr ? source->Locate(path, at) : std::string("<config>");
  throw InputError(where + ": " + path + ": expected " + expected + ", found " + found);
}

template <class Interface>
std::unique_ptr<Interface> CreateComponent(const ComponentEntry<Interface>& entry,
                                           const std::any& config, const BuildContext& context) {
  try {
    auto component = entry.create(config, context);
    if (!component) {
      throw InputError(std::string(ComponentTraits<Interface>::kKind) + " '" + entry.name +
                       "' (" + entry.origin + "): its factory returned nothing");
    }
    return component;
  } catch (const InputError& e) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string(ComponentTraits<Interface>::kKind) + " '" + entry.name + "' (" +
                     entry.origin + ") could not be built: " + e.what());
  } catch (...) {
    throw InputError(std::string(ComponentTraits<Interface>::kKind) + " '" + entry.name + "' (" +
                     entry.origin + ") could not be built: it threw a non-standard exception");
  }
}

namespace detail {

std::string AbiMismatch(const AbiSize* sizes, std::size_t size_count) {
  std::string found;
  for (std::size_t i = 0; i < kAbiTypeCount; ++i) {
    const AbiSize& ours = kAbiTypes[i];
    const AbiSize* theirs = nullptr;
    for (std::size_t j = 0; j < size_count && theirs == nullptr; ++j) {
      if (std::strcmp(sizes[j].name, ours.name) == 0) theirs = &sizes[j];
    }
    std::string difference;
    if (theirs == nullptr) {
      difference = "no size of " + std::string(ours.name) + ", this Counterpoise has sizeof(" + ours.name +
                   ") = " + std::to_string(ours.size);
    } else if (theirs->size != ours.size) {
      difference = "sizeof(" + std::string(ours.name) + ") = " + std::to_string(theirs->size) +
                   ", this Counterpoise has " + std::to_string(ours.size);
    }
    if (!difference.empty()) found += (found.empty() ? "" : "; ") + difference;
  }
  for (std::size_t j = 0; j < size_count; ++j) {
    bool known = false;
    for (std::size_t i = 0; i < kAbiTypeCount && !known; ++i) known = std::strcmp(sizes[j].name, kAbiTypes[i].name) == 0;
    if (!known) found += (found.empty() ? "" : "; ") + std::string("a structure ") + sizes[j].name + " this Counterpoise does not have";
  }
  if (found.empty()) return "";
  return "it was built against headers of another layout (" + found +
         "): rebuild it against this Counterpoise";
}

template <class Interface>
void RegisterComponent(int api_version, const AbiSize* sizes, std::size_t size_count,
                       ComponentEntry<Interface> entry) {
  PluginLoadContext* loading = CurrentPluginLoad();
  // Never touch `entry` unless both checks pass: its layout may not be ours.
  if (api_version != kPluginApiVersion) {
    RecordRegistrationError(loading, "it was built against plugin API version " +
                                         std::to_string(api_version) +
                                         ", this Counterpoise has API version " +
                                         std::to_string(kPluginApiVersion));
    return;
  }
  if (const std::string mismatch = AbiMismatch(sizes, size_count); !mismatch.empty()) {
    RecordRegistrationError(loading, mismatch);
    return;
  }
  if (loading == nullptr) {
    // A component library linked into the program (a test reaching its internals), or the
    // framework's own registrations: registered at once.
    entry.origin = "built-in";
    try {
      RegistryStorage<Interface>().Add(std::move(entry));
    } catch (const InputError& e) {
      RecordRegistrationError(nullptr, e.what());
    }
    return;
  }
  entry.origin = loading->origin;
  auto shared = std::make_shared<ComponentEntry<Interface>>(std::move(entry));
  PendingRegistration pending;
  pending.description = std::string(ComponentTraits<Interface>::kKind) + " type '" + shared->name + "'";
  pending.conflict = [shared]() -> std::string {
    const auto* existing = RegistryStorage<Interface>().Find(shared->name);
    return existing ? existing->origin : std::string();
  };
  pending.commit = [shared] { RegistryStorage<Interface>().Add(*shared); };
  loading->pending.push_back(std::move(pending));
}

template void RegisterComponent<Plant>(int, const AbiSize*, std::size_t, ComponentEntry<Plant>);
template void RegisterComponent<PayloadEstimator>(int, const AbiSize*, std::size_t,
                                                  ComponentEntry<PayloadEstimator>);
template void RegisterComponent<BalanceController>(int, const AbiSize*, std::size_t,
                                                   ComponentEntry<BalanceController>);

}  // namespace detail

template class Registry<Plant>;
template class Registry<PayloadEstimator>;
template class Registry<BalanceController>;
template std::unique_ptr<Plant> CreateComponent(const ComponentEntry<Plant>&, const std::any&,
                                                const BuildContext&);
template std::unique_ptr<PayloadEstimator> CreateComponent(const ComponentEntry<PayloadEstimator>&,
                                                           const std::any&, const BuildContext&);
template std::unique_ptr<BalanceController> CreateComponent(
    const ComponentEntry<BalanceController>&, const std::any&, const BuildContext&);

}  // namespace counterpoise
