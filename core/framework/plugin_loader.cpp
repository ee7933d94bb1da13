#include "core/framework/plugin_loader.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/framework/errors.h"
#include "core/framework/install_layout.h"
#include "core/framework/plugin_registration.h"
#include "core/framework/registry.h"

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

std::recursive_mutex g_mutex;
std::vector<std::string>& Loaded() {
  static std::vector<std::string> loaded;
  return loaded;
}
// The built-in component libraries loaded (or found linked in), canonical paths.
std::vector<std::string>& BuiltinLoaded() {
  static std::vector<std::string> loaded;
  return loaded;
}
bool g_builtins_started = false;
ScriptPluginLoader g_script_loader = nullptr;

[[noreturn]] void Refuse(const std::string& path, const std::string& reason) {
  throw InputError("plugin " + path + " refused: " + reason);
}

// What a file type is called in a message.
std::string KindOf(mode_t mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISFIFO(mode)) return "a named pipe";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "a special file";
}

// Why `path` cannot be used, from a stat() that failed with `error`: it does not exist (and, for a
// dangling symbolic link, what it points to), a part of the path is not a directory, or it cannot
// be reached (a directory on the way that may not be searched): the system's reason, not a guess.
std::string WhyNot(const std::string& path, int error, const char* missing) {
  if (error == ENOENT) {
    struct stat link {};
    if (::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode)) {
      std::error_code ec;
      const std::string target = std::filesystem::read_symlink(path, ec).string();
      return std::string(missing) + ": it is a symbolic link to '" + target + "', which does not exist";
    }
    return missing;
  }
  if (error == ENOTDIR) return std::string("cannot be read: ") + std::strerror(error) + " (a part of the path is a file)";
  return std::string("cannot be read: ") + std::strerror(error);
}

}  // namespace

namespace {

// A `.py` plugin: the Python package's loader, started through its host library the first time.
void LoadScriptPlugin(const std::string& path_text) {
  if (g_script_loader == nullptr) {
    const std::filesystem::path host = FrameworkLibraryDir() / COUNTERPOISE_PYTHON_HOST_FROM_LIB;
    // RTLD_GLOBAL: the interpreter's symbols must be visible to the extension modules it imports.
    void* handle = dlopen(host.c_str(), RTLD_NOW | RTLD_GLOBAL);
    if (handle == nullptr) {
      const char* error = dlerror();
      Refuse(path_text, std::string("a Python plugin needs the counterpoise Python package, whose host ") +
                            host.string() + " does not load: " + (error ? error : "unknown error"));
    }
    using StartFunction = void (*)();
    auto start = reinterpret_cast<StartFunction>(dlsym(handle, "counterpoise_python_host_start"));
    if (start == nullptr) Refuse(path_text, host.string() + " has no symbol counterpoise_python_host_start");
    start();  // imports the package, which sets the loader (or throws InputError)
    if (g_script_loader == nullptr) Refuse(path_text, "the counterpoise Python package set no plugin loader");
  }
  g_script_loader(path_text);
}

bool Contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

// LoadPlugin for a plugin (`builtin` false) or a built-in component library.
void LoadComponentLibrary(const std::string& path_text, bool builtin) {
  std::error_code ec;
  const std::filesystem::path path = std::filesystem::absolute(path_text, ec).lexically_normal();
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) Refuse(path_text, WhyNot(path.string(), errno, "no such file"));
  if (S_ISDIR(info.st_mode)) Refuse(path_text, "it is a directory, not a shared library");
  if (!S_ISREG(info.st_mode)) Refuse(path_text, "expected a shared library, found " + KindOf(info.st_mode));
  // dlopen would say "cannot open shared object file" for a file it may not read; this says why.
  if (const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC); fd < 0) {
    Refuse(path_text, std::string("cannot be read: ") + std::strerror(errno));
  } else {
    ::close(fd);
  }
  const std::string canonical = std::filesystem::canonical(path, ec).string();
  if (Contains(Loaded(), canonical) || Contains(BuiltinLoaded(), canonical)) return;
  auto& loaded = builtin ? BuiltinLoaded() : Loaded();
  if (!builtin && path.extension() == ".py") {
    LoadScriptPlugin(path_text);
    loaded.push_back(canonical);
    return;
  }
  // A library already in the process (a test links a component library to reach its internals)
  // registered its components as built-in when it was loaded; opening it again would run nothing.
  if (void* present = builtin ? dlopen(canonical.c_str(), RTLD_NOW | RTLD_NOLOAD) : nullptr) {
    dlclose(present);
    loaded.push_back(canonical);
    return;
  }

  detail::PluginLoadContext context;
  context.path = path_text;
  context.origin = builtin ? "built-in" : path_text;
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

}  // namespace

void LoadBuiltinComponents() {
  std::lock_guard<std::recursive_mutex> lock(g_mutex);
  if (g_builtins_started) return;
  g_builtins_started = true;
  const std::filesystem::path dir = BuiltinComponentDir();
  std::error_code ec;
  std::vector<std::string> files;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".so") files.push_back(it->path().string());
  }
  if (ec) {
    detail::RecordRegistrationError(nullptr, "the built-in components' folder " + dir.string() +
                                                 " cannot be read: " + ec.message());
    return;
  }
  if (files.empty()) {
    detail::RecordRegistrationError(nullptr, "the built-in components' folder " + dir.string() +
                                                 " holds no component library");
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    try {
      LoadComponentLibrary(file, true);
    } catch (const InputError& e) {
      detail::RecordRegistrationError(nullptr, std::string("built-in component ") + e.what());
    }
  }
}

namespace detail {
void EnsureBuiltinComponents() { LoadBuiltinComponents(); }
}  // namespace detail

void LoadPlugin(const std::string& path) {
  std::lock_guard<std::recursive_mutex> lock(g_mutex);
  // Built-ins first, so that a plugin's names are checked against theirs.
  LoadBuiltinComponents();
  LoadComponentLibrary(path, false);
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
    const std::string where = std::string(kPluginPathVariable) + ": " + dir + ": ";
    struct stat info {};
    if (::stat(dir.c_str(), &info) != 0) {
      throw InputError(where + WhyNot(dir, errno, "no such directory") + " (expected a directory of *.so plugins)");
    }
    if (!S_ISDIR(info.st_mode)) {
      throw InputError(where + "is not a directory: expected a directory of *.so plugins, found " + KindOf(info.st_mode) +
                       " (the variable lists directories separated by ':', not plugin files)");
    }
    std::error_code ec;
    std::vector<std::string> files;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".so" || it->path().extension() == ".py") files.push_back(it->path().string());
    }
    if (ec) throw InputError(where + "cannot be read: " + ec.message());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) LoadPlugin(file);
  }
}

void SetScriptPluginLoader(ScriptPluginLoader loader) {
  std::lock_guard<std::recursive_mutex> lock(g_mutex);
  g_script_loader = loader;
}

std::vector<std::string> LoadedPlugins() {
  std::lock_guard<std::recursive_mutex> lock(g_mutex);
  return Loaded();
}

}  // namespace counterpoise
