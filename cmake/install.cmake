# The SDK: `cmake --install` puts the framework libraries, the built-in components, the command
# line, the public headers (under include/counterpoise, so that plugins `#include
# "core/framework/registry.h"` as in the tree), the built-in models, the plot scripts and a CMake
# package. A plugin then needs three files (docs/writing-a-plugin.md):
#   find_package(counterpoise CONFIG REQUIRED)
#   counterpoise_add_plugin(my_estimator KIND estimator SOURCES my_estimator.cpp)
include(CMakePackageConfigHelpers)

set(COUNTERPOISE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/counterpoise)

set(COUNTERPOISE_LAYERS counterpoise_core counterpoise_model counterpoise_sensing
    counterpoise_experiment counterpoise_sweep)
install(TARGETS ${COUNTERPOISE_LAYERS} EXPORT counterpoiseTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/counterpoise)
install(TARGETS counterpoise_cli EXPORT counterpoiseTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The public headers: those of the libraries a plugin or a program links, never the command line's
# or the components' own.
foreach(layer framework model sensing experiment sweep)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/counterpoise/core/${layer}
    FILES_MATCHING PATTERN "*.h" PATTERN "plugin_registration.h" EXCLUDE
    # The sweep's own parts: only sweep.h and sweep_runner.h are its interface.
    PATTERN "sweep_file.h" EXCLUDE PATTERN "sweep_expansion.h" EXCLUDE PATTERN "sweep_folder.h" EXCLUDE
    PATTERN "sweep_progress.h" EXCLUDE PATTERN "run_processes.h" EXCLUDE)
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/core/framework/build_info.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/counterpoise/core/framework)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/plants/models/ DESTINATION ${COUNTERPOISE_DATA_DIR}/models)
list(TRANSFORM COUNTERPOISE_PLOT_SCRIPTS PREPEND ${PROJECT_SOURCE_DIR}/scripts/ OUTPUT_VARIABLE plot_scripts)
install(PROGRAMS ${plot_scripts} DESTINATION ${COUNTERPOISE_DATA_DIR}/scripts)
# The scenarios of `counterpoise evaluate-estimators`.
install(FILES ${PROJECT_SOURCE_DIR}/experiments/estimators/scenarios.yaml
  DESTINATION ${COUNTERPOISE_DATA_DIR}/experiments/estimators)

install(EXPORT counterpoiseTargets NAMESPACE counterpoise:: DESTINATION ${COUNTERPOISE_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/counterpoise-config.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/counterpoise-config.cmake
  INSTALL_DESTINATION ${COUNTERPOISE_CMAKE_DIR})
# The plugin API is checked at load time; the package version only has to match the minor version.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/counterpoise-config-version.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/counterpoise-config.cmake
  ${PROJECT_BINARY_DIR}/cmake/counterpoise-config-version.cmake
  ${PROJECT_SOURCE_DIR}/cmake/counterpoise-plugin.cmake
  ${PROJECT_SOURCE_DIR}/cmake/counterpoise-conformance.cmake
  DESTINATION ${COUNTERPOISE_CMAKE_DIR})
