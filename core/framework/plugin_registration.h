// Internal: how registrations made while a plugin loads are held back until it passes its checks.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace counterpoise {
template <class Interface>
class Registry;
}  // namespace counterpoise

namespace counterpoise::detail {

struct PendingRegistration {
  std::string description;               ///< e.g. "estimator type 'rls'"
  std::function<std::string()> conflict;  ///< origin of an entry of the same name, or empty
  std::function<void()> commit;
};

/// Registrations and errors collected while one plugin file is being loaded.
struct PluginLoadContext {
  std::string path;
  std::string origin;  ///< what its entries' origin says: the path, or "built-in"
  std::vector<PendingRegistration> pending;
  std::vector<std::string> errors;
};

/// The plugin being loaded, or null when registrations come from the framework itself.
PluginLoadContext* CurrentPluginLoad();
void SetCurrentPluginLoad(PluginLoadContext* context);

/// Records an error of a registration: into the plugin's context, or, for a built-in, into the
/// list that BuiltinRegistrationErrors() returns (a built-in error is a bug in Counterpoise).
void RecordRegistrationError(PluginLoadContext* context, const std::string& message);
const std::vector<std::string>& BuiltinRegistrationErrors();

/// Loads the built-in component libraries once (LoadBuiltinComponents); a no-op while they load.
void EnsureBuiltinComponents();

/// The registry without the built-ins' loading: what registrations write into.
template <class Interface>
::counterpoise::Registry<Interface>& RegistryStorage();

}  // namespace counterpoise::detail
