#include "core/plugin_loader.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "core/errors.h"
#include "core/plugin_registration.h"
#include "core/registry.h"

namespace counterpoise {
namespace detail {
namespace {
PluginLoadContext* g_current_load = nullptr;
std::vector<std::string>& BuiltinErrors() {
  static std::vector<std::string> errors;
  return errors;
}
}  // namespace

PluginLoadContext* CurrentPluginLoad() { return g_current_load; }
void SetCurrentPluginLoad(PluginLoadContext* context) { g_current_load = context; }

void RecordRegistrationError(PluginLoadContext* context, const std::string& message) {
  if (context != nullptr) {
    context->errors.push_back(message);
  } else {
    BuiltinErrors().push_back(message);
  }
}

const std::vector<std::string>& BuiltinRegistrationErrors() { return BuiltinErrors(); }

}  // namespace detail

namespace {

std::mutex g_mutex;
std::vector<std::string>& Loaded() {
  static std::vector<std::string> loaded;
  return loaded;
}

[[noreturn]] void Refuse(const std::string& path, const std::string& reason) {
  throw InputError("plugin " + path + " refused: " + reason);
}

}  // namespace

void LoadPlugin(const std::string& path_text) {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::error_code ec;
  const std::filesystem::path path = std::filesystem::absolute(path_text, ec).lexically_normal();
  if (!std::filesystem::exists(path, ec)) Refuse(path_text, "no such file");
  if (std::filesystem::is_directory(path, ec)) Refuse(path_text, "it is a directory, not a shared library");
  const std::string canonical = std::filesystem::canonical(path, ec).string();
  auto& loaded = Loaded();
  if (std::find(loaded.begin(), loaded.end(), canonical) != loaded.end()) return;

  detail::PluginLoadContext context;
  context.path = path_text;
  detail::SetCurrentPluginLoad(&context);
  // RTLD_NOW: an unresolved symbol is refused here, not as a crash in the middle of a run.
  void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  detail::SetCurrentPluginLoad(nullptr);
  if (handle == nullptr) {
    const char* error = dlerror();
    Refuse(path_text, std::string("dlopen failed: ") + (error ? error : "unknown error"));
  }
  auto fail = [&](const std::string& reason) {
    // The plugin's registrations were only staged; closing it leaves nothing behind. The staged
    // entries hold functions whose code lives in the plugin: destroy them before unloading it.
    context.pending.clear();
    dlclose(handle);
    Refuse(path_text, reason);
  };
  dlerror();
  void* symbol = dlsym(handle, kPluginApiVersionSymbol);
  if (symbol == nullptr) {
    fail(std::string("it is not a Counterpoise plugin: it has no symbol ") +
         kPluginApiVersionSymbol + " (build it with the counterpoise CMake package or define "
         "COUNTERPOISE_PLUGIN)");
  }
  using VersionFunction = int (*)();
  const int version = reinterpret_cast<VersionFunction>(symbol)();
  if (version != kPluginApiVersion) {
    fail("it was built against plugin API version " + std::to_string(version) +
         ", this Counterpoise has API version " + std::to_string(kPluginApiVersion));
  }
  if (!context.errors.empty()) fail(context.errors.front());
  if (context.pending.empty()) fail("it registers no plant, estimator or controller");
  for (const auto& pending : context.pending) {
    const std::string existing = pending.conflict();
    if (!existing.empty()) fail(pending.description + " is already registered by " + existing);
  }
  for (std::size_t i = 0; i < context.pending.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (context.pending[i].description == context.pending[j].description) {
        fail(context.pending[i].description + " is registered twice in it");
      }
    }
  }
  for (auto& pending : context.pending) pending.commit();
  loaded.push_back(canonical);
}

void LoadPluginsFromEnvironment() {
  const char* value = std::getenv(kPluginPathVariable);
  if (value == nullptr) return;
  std::string list = value;
  std::size_t start = 0;
  while (start <= list.size()) {
    const auto colon = list.find(':', start);
    const std::string dir = list.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    start = colon == std::string::npos ? list.size() + 1 : colon + 1;
    if (dir.empty()) continue;
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) {
      throw InputError(std::string(kPluginPathVariable) + ": " + dir + ": no such directory");
    }
    std::vector<std::string> files;
    for (const auto& item : std::filesystem::directory_iterator(dir, ec)) {
      if (item.path().extension() == ".so") files.push_back(item.path().string());
    }
    if (ec) throw InputError(std::string(kPluginPathVariable) + ": " + dir + ": " + ec.message());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) LoadPlugin(file);
  }
}

std::vector<std::string> LoadedPlugins() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return Loaded();
}

}  // namespace counterpoise
