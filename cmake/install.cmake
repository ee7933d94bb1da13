# The SDK: `cmake --install` puts the library, the command line, the public headers (under
# include/counterpoise, so that plugins `#include "core/registry.h"` as in the tree), the built-in
# models and a CMake package. A plugin then needs three files (docs/writing-an-estimator.md):
#   find_package(counterpoise CONFIG REQUIRED)
#   counterpoise_add_estimator(my_estimator my_estimator.cpp)
include(CMakePackageConfigHelpers)

set(COUNTERPOISE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/counterpoise)
# Installed binaries find the installed libraries next to them.
set_target_properties(counterpoise counterpoise_cvode counterpoise_cli PROPERTIES
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR};$ORIGIN")

install(TARGETS counterpoise EXPORT counterpoiseTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/counterpoise)
# A private runtime dependency of the library (CVODE with its symbols hidden): installed beside it
# and exported (CMake records a shared library's private shared dependencies for the linker), but
# part of no interface a plugin compiles against.
install(TARGETS counterpoise_cvode EXPORT counterpoiseTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS counterpoise_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

file(GLOB COUNTERPOISE_CORE_HEADERS ${CMAKE_SOURCE_DIR}/core/*.h)
install(FILES ${COUNTERPOISE_CORE_HEADERS} ${CMAKE_BINARY_DIR}/generated/core/build_info.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/counterpoise/core)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/plants/models/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/counterpoise/models)
# The scenarios of `counterpoise evaluate-estimators`.
install(FILES ${CMAKE_SOURCE_DIR}/experiments/estimators/scenarios.yaml
  DESTINATION ${CMAKE_INSTALL_DATADIR}/counterpoise/experiments/estimators)

install(EXPORT counterpoiseTargets NAMESPACE counterpoise:: DESTINATION ${COUNTERPOISE_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/counterpoise-config.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/counterpoise-config.cmake
  INSTALL_DESTINATION ${COUNTERPOISE_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_DATADIR)
# The plugin API is checked at load time; the package version only has to match the minor version.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/counterpoise-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/counterpoise-config.cmake
  ${CMAKE_BINARY_DIR}/cmake/counterpoise-config-version.cmake
  DESTINATION ${COUNTERPOISE_CMAKE_DIR})
