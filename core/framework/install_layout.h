// Where an installed (or built) Counterpoise keeps its parts, found from the file of the framework
// library itself: no path of the source or build tree is compiled in, and no variable is needed.
// The build tree has the installed layout (CMakeLists.txt), so the same rules serve both:
//
//   <libdir>/libcounterpoise_core.so
//   <libdir>/counterpoise/components/*.so   the built-in plants, estimators and controllers
//   <datadir>/counterpoise/models/          the built-in robot models
//   <datadir>/counterpoise/scripts/         the plot scripts
//   <datadir>/counterpoise/experiments/     the scenarios of `counterpoise evaluate-estimators`
#pragma once

#include <filesystem>

namespace counterpoise {

/// The folder that holds libcounterpoise_core.
std::filesystem::path FrameworkLibraryDir();
/// The folder of the built-in component libraries, loaded at start-up like any plugin.
std::filesystem::path BuiltinComponentDir();
/// <datadir>/counterpoise: models/, scripts/ and experiments/.
std::filesystem::path DataDir();

}  // namespace counterpoise
