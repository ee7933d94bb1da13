// Loading components from shared libraries with dlopen.
#pragma once

#include <string>
#include <vector>

namespace counterpoise {

/// Environment variable: a ':'-separated list of folders whose *.so files are loaded as plugins.
inline constexpr const char* kPluginPathVariable = "COUNTERPOISE_PLUGIN_PATH";

/// Loads one plugin. Its components are registered only if every check passes: the file exists
/// ("no such file", or a symbolic link to nothing), is a regular file that can be read (else what
/// it is, or "cannot be read: REASON" with the system's reason), loads, it exports the API-version
/// symbol, the version matches this build, and none of its component names is taken. Otherwise throws InputError naming the file and the reason, and the
/// plugin leaves nothing behind. Loading the same file twice is a no-op.
void LoadPlugin(const std::string& path);

/// Loads every *.so in the folders of COUNTERPOISE_PLUGIN_PATH, in name order. Throws InputError
/// naming the variable and the entry when an entry does not exist, is not a directory, or cannot be
/// read (with the system's reason).
void LoadPluginsFromEnvironment();

/// Files loaded so far, in order.
std::vector<std::string> LoadedPlugins();

}  // namespace counterpoise
