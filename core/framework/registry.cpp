#include "core/framework/registry.h"

#include <algorithm>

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
  entries_.push_back(std::move(entry));
}

template <>
Registry<Plant>& GetRegistry<Plant>() {
  static Registry<Plant> registry;
  return registry;
}
template <>
Registry<PayloadEstimator>& GetRegistry<PayloadEstimator>() {
  static Registry<PayloadEstimator> registry;
  return registry;
}
template <>
Registry<BalanceController>& GetRegistry<BalanceController>() {
  static Registry<BalanceController> registry;
  return registry;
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

template <class Interface>
void RegisterComponent(int api_version, ComponentEntry<Interface> entry) {
  PluginLoadContext* loading = CurrentPluginLoad();
  if (api_version != kPluginApiVersion) {
    // Never touch `entry` beyond this point: its layout may not be ours.
    RecordRegistrationError(loading, "it was built against plugin API version " +
                                         std::to_string(api_version) +
                                         ", this Counterpoise has API version " +
                                         std::to_string(kPluginApiVersion));
    return;
  }
  if (loading == nullptr) {
    entry.origin = "built-in";
    try {
      GetRegistry<Interface>().Add(std::move(entry));
    } catch (const InputError& e) {
      RecordRegistrationError(nullptr, e.what());
    }
    return;
  }
  entry.origin = loading->path;
  auto shared = std::make_shared<ComponentEntry<Interface>>(std::move(entry));
  PendingRegistration pending;
  pending.description = std::string(ComponentTraits<Interface>::kKind) + " type '" + shared->name + "'";
  pending.conflict = [shared]() -> std::string {
    const auto* existing = GetRegistry<Interface>().Find(shared->name);
    return existing ? existing->origin : std::string();
  };
  pending.commit = [shared] { GetRegistry<Interface>().Add(*shared); };
  loading->pending.push_back(std::move(pending));
}

template void RegisterComponent<Plant>(int, ComponentEntry<Plant>);
template void RegisterComponent<PayloadEstimator>(int, ComponentEntry<PayloadEstimator>);
template void RegisterComponent<BalanceController>(int, ComponentEntry<BalanceController>);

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
