#include "core/framework/install_layout.h"

#include <dlfcn.h>

#include "core/framework/errors.h"

// Relative paths from the library folder, set by CMake from GNUInstallDirs (CMakeLists.txt).
#ifndef COUNTERPOISE_COMPONENT_DIR_FROM_LIB
#error "COUNTERPOISE_COMPONENT_DIR_FROM_LIB must name the component folder relative to the library"
#endif
#ifndef COUNTERPOISE_DATA_DIR_FROM_LIB
#error "COUNTERPOISE_DATA_DIR_FROM_LIB must name <datadir>/counterpoise relative to the library"
#endif

namespace counterpoise {

std::filesystem::path FrameworkLibraryDir() {
  Dl_info info{};
  // Any address inside this library names its file.
  const int found = dladdr(reinterpret_cast<void*>(&FrameworkLibraryDir), &info);
  CP_CHECK(found != 0 && info.dli_fname != nullptr, "dladdr found no file for libcounterpoise_core");
  std::error_code ec;
  const std::filesystem::path file = std::filesystem::canonical(info.dli_fname, ec);
  CP_CHECK(!ec, std::string("libcounterpoise_core at ") + info.dli_fname + ": " + ec.message());
  return file.parent_path();
}

std::filesystem::path BuiltinComponentDir() {
  return (FrameworkLibraryDir() / COUNTERPOISE_COMPONENT_DIR_FROM_LIB).lexically_normal();
}

std::filesystem::path DataDir() {
  return (FrameworkLibraryDir() / COUNTERPOISE_DATA_DIR_FROM_LIB).lexically_normal();
}

}  // namespace counterpoise
