// Internal: how registrations made while a plugin loads are held back until it passes its checks.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace counterpoise::detail {

struct PendingRegistration {
  std::string description;               ///< e.g. "estimator type 'rls'"
  std::function<std::string()> conflict;  ///< origin of an entry of the same name, or empty
  std::function<void()> commit;
};

/// Registrations and errors collected while one plugin file is being loaded.
struct PluginLoadContext {
  std::string path;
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

}  // namespace counterpoise::detail
