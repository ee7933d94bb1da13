// Loading components from shared libraries with dlopen.
#pragma once

#include <string>
#include <vector>

namespace counterpoise {

/// Environment variable: a ':'-separated list of folders whose *.so (and *.py) files are loaded as plugins.
inline constexpr const char* kPluginPathVariable = "COUNTERPOISE_PLUGIN_PATH";

/// Loads one plugin (a shared library, or a `.py` file: SetScriptPluginLoader). Its components are registered only if every check passes: the file exists
/// ("no such file", or a symbolic link to nothing), is a regular file that can be read (else what
/// it is, or "cannot be read: REASON" with the system's reason), loads, it exports the API-version
/// symbol, the version matches this build, and none of its component names is taken. Otherwise throws InputError naming the file and the reason, and the
/// plugin leaves nothing behind. Loading the same file twice is a no-op.
void LoadPlugin(const std::string& path);

/// Loads the built-in plants, estimators and controllers: every *.so of BuiltinComponentDir()
/// (core/framework/install_layout.h), with the same checks as a plugin, their entries' origin
/// "built-in". Runs once, the first time a registry is asked for or a plugin is loaded; a library
/// of that folder already linked into the program registered when it was loaded and is not opened
/// again. A failure is a bug of the installation, listed by detail::BuiltinRegistrationErrors().
void LoadBuiltinComponents();

/// Loads every *.so and *.py in the folders of COUNTERPOISE_PLUGIN_PATH, in name order. Throws InputError
/// naming the variable and the entry when an entry does not exist, is not a directory, or cannot be
/// read (with the system's reason).
void LoadPluginsFromEnvironment();

/// Loads a plugin written in Python (a `.py` file, docs/python.md): runs it, registering what it
/// registers, or throws InputError naming the file and the reason.
using ScriptPluginLoader = void (*)(const std::string& path);

/// Set by the Python package when it is imported. LoadPlugin of a `.py` file without it first
/// loads the package's host library (an embedded interpreter that imports the package), found
/// relative to the framework library like the built-in components.
void SetScriptPluginLoader(ScriptPluginLoader loader);

/// Plugin files loaded so far, in order (the built-in components are not listed).
std::vector<std::string> LoadedPlugins();

}  // namespace counterpoise
