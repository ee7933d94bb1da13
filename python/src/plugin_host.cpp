// The interpreter of the command line: loaded by the plugin loader for the first `.py` plugin
// (core/framework/plugin_loader.cpp), it starts Python and imports the counterpoise package from
// the folder it lives in, whose import sets the loader of `.py` plugins.
#include <dlfcn.h>
#include <pybind11/embed.h>

#include <filesystem>
#include <string>

#include "core/framework/errors.h"

namespace py = pybind11;

namespace {

std::filesystem::path OwnFolder() {
  Dl_info info{};
  dladdr(reinterpret_cast<void*>(&OwnFolder), &info);
  return std::filesystem::path(info.dli_fname).parent_path();
}

}  // namespace

extern "C" __attribute__((visibility("default"))) void counterpoise_python_host_start() {
  if (!Py_IsInitialized()) {
    // The interpreter lives until the process ends: components hold Python objects to the last.
    py::initialize_interpreter(/*init_signal_handlers=*/false);
  }
  py::gil_scoped_acquire gil;
  try {
    py::module_::import("sys").attr("path").attr("insert")(0, OwnFolder().parent_path().string());
    py::module_::import("counterpoise");
  } catch (const py::error_already_set& e) {
    throw counterpoise::InputError(std::string("the counterpoise Python package does not import: ") + e.what());
  }
}
