# The SDK: `cmake --install` puts the library, the command line, the public headers (under
# include/counterpoise, so that plugins `#include "core/framework/registry.h"` as in the tree), the built-in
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

install(DIRECTORY ${CMAKE_SOURCE_DIR}/core/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/counterpoise/core
  FILES_MATCHING PATTERN "*.h" PATTERN cli EXCLUDE)
install(FILES ${CMAKE_BINARY_DIR}/generated/core/framework/build_info.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/counterpoise/core/framework)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/plants/models/
  DESTINATION ${CMAKE_INSTALL_DATADIR}/counterpoise/models)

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
