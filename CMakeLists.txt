cmake_minimum_required(VERSION 3.25)
project(counterpoise VERSION 0.1.0 LANGUAGES CXX)

# Simbody 3.7's headers do not compile as C++20. Every target also carries cxx_std_17 as a compile
# feature, so that a plugin built against the installed package gets at least C++17.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Build flags are the configuration's own (CMakePresets.json sets the release preset's). The one
# exception, NDEBUG in translation units that include Simbody, is the Simbody target's business:
# see cmake/counterpoise-plugin.cmake.

option(COUNTERPOISE_BUILD_TESTS "Build the unit tests and benchmarks" ON)
option(COUNTERPOISE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (the asan preset)" OFF)
option(COUNTERPOISE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; the asan preset)" OFF)

if(COUNTERPOISE_SANITIZE)
  # Every target, the shared libraries and the plugins included; the Debian libraries stay
  # uninstrumented, which ASan and UBSan allow. A UB report aborts, so that a test fails on it.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # GCC defines this under -fsanitize=address and clang 14 does not; code that must step aside
    # for ASan's allocator tests it (tests/support/allocation_counter.h).
    add_compile_definitions(__SANITIZE_ADDRESS__=1)
  endif()
endif()
if(COUNTERPOISE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "COUNTERPOISE_FUZZ needs clang (libFuzzer), found ${CMAKE_CXX_COMPILER_ID}: "
                        "use the asan preset")
  endif()
  # Coverage feedback from the loaders inside the libraries; libFuzzer's own main is linked into the
  # fuzz targets only (tests/fuzz), so the other executables keep theirs.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)

find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(Ceres 2.1 REQUIRED CONFIG)
find_package(SUNDIALS 6.4 REQUIRED CONFIG)
find_package(yaml-cpp 0.7 REQUIRED CONFIG)
find_package(CLI11 2.1 REQUIRED CONFIG)
find_package(spdlog 1.10 REQUIRED CONFIG)
find_package(nlohmann_json 3.11 REQUIRED CONFIG)
# urdfdom ships no version file.
find_package(urdfdom REQUIRED CONFIG)
find_package(urdfdom_headers REQUIRED CONFIG)
find_package(Threads REQUIRED)
if(COUNTERPOISE_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED CONFIG)
  find_package(benchmark 1.7 REQUIRED CONFIG)
endif()

# Project code is warning-free under these; dependency headers come in as SYSTEM.
set(COUNTERPOISE_WARNINGS -Wall -Wextra)

add_library(counterpoise_urdfdom INTERFACE)
target_include_directories(counterpoise_urdfdom SYSTEM INTERFACE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(counterpoise_urdfdom INTERFACE ${urdfdom_LIBRARIES})

execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE COUNTERPOISE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT COUNTERPOISE_GIT_COMMIT)
  set(COUNTERPOISE_GIT_COMMIT "unknown")
endif()

# The layout of an installed tree, which the build tree repeats, so that the framework finds its
# components, models and scripts relative to its own file in both (core/framework/install_layout.h).
set(COUNTERPOISE_COMPONENT_DIR ${CMAKE_INSTALL_LIBDIR}/counterpoise/components)
set(COUNTERPOISE_DATA_DIR ${CMAKE_INSTALL_DATADIR}/counterpoise)
# The Python package's folder (Debian's for /usr), the build tree's python/ a link to it.
set(COUNTERPOISE_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
file(RELATIVE_PATH COUNTERPOISE_COMPONENT_DIR_FROM_LIB /${CMAKE_INSTALL_LIBDIR} /${COUNTERPOISE_COMPONENT_DIR})
file(RELATIVE_PATH COUNTERPOISE_DATA_DIR_FROM_LIB /${CMAKE_INSTALL_LIBDIR} /${COUNTERPOISE_DATA_DIR})
file(RELATIVE_PATH COUNTERPOISE_PYTHON_DIR_FROM_LIB /${CMAKE_INSTALL_LIBDIR} /${COUNTERPOISE_PYTHON_DIR})
file(RELATIVE_PATH COUNTERPOISE_LIB_FROM_BIN /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
file(RELATIVE_PATH COUNTERPOISE_LIB_FROM_COMPONENTS /${COUNTERPOISE_COMPONENT_DIR} /${CMAKE_INSTALL_LIBDIR})
set(COUNTERPOISE_LIBRARY_OUTPUT_DIR ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR})
set(COUNTERPOISE_COMPONENT_OUTPUT_DIR ${PROJECT_BINARY_DIR}/${COUNTERPOISE_COMPONENT_DIR})
# The data in the build tree: links to the sources, so that an edited model is used at once.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/${COUNTERPOISE_DATA_DIR}/scripts)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/plants/models ${PROJECT_BINARY_DIR}/${COUNTERPOISE_DATA_DIR}/models SYMBOLIC)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/${COUNTERPOISE_DATA_DIR}/experiments)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/experiments/estimators
     ${PROJECT_BINARY_DIR}/${COUNTERPOISE_DATA_DIR}/experiments/estimators SYMBOLIC)
set(COUNTERPOISE_PLOT_SCRIPTS plot_run.py plot_sweep.py)
foreach(script ${COUNTERPOISE_PLOT_SCRIPTS})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/scripts/${script}
       ${PROJECT_BINARY_DIR}/${COUNTERPOISE_DATA_DIR}/scripts/${script} SYMBOLIC)
endforeach()

# counterpoise_add_plugin() and the Simbody target, as the installed package provides them.
include(cmake/counterpoise-plugin.cmake)
counterpoise_define_simbody_target()

# A library of the framework: one per folder of core/, each linking only the layers below it.
function(counterpoise_add_layer target export_name)
  add_library(${target} SHARED ${ARGN})
  add_library(counterpoise::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME ${export_name}
    LIBRARY_OUTPUT_DIRECTORY ${COUNTERPOISE_LIBRARY_OUTPUT_DIR}
    INSTALL_RPATH "$ORIGIN")
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE ${COUNTERPOISE_WARNINGS})
endfunction()

# A built-in component library: built like any plugin, put where the framework loads its
# components from.
function(counterpoise_add_builtin_component target)
  set_target_properties(${target} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${COUNTERPOISE_COMPONENT_OUTPUT_DIR}
    INSTALL_RPATH "$ORIGIN/${COUNTERPOISE_LIB_FROM_COMPONENTS}")
  target_compile_options(${target} PRIVATE ${COUNTERPOISE_WARNINGS})
  install(TARGETS ${target} LIBRARY DESTINATION ${COUNTERPOISE_COMPONENT_DIR})
endfunction()

add_subdirectory(core)
add_subdirectory(plants)
add_subdirectory(estimators)
add_subdirectory(controllers)
# The command line loads the built-ins at start-up: building it builds them.
add_dependencies(counterpoise_cli counterpoise_plants counterpoise_estimators counterpoise_controllers)

if(COUNTERPOISE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COUNTERPOISE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# After enable_testing(): both add their tests.
# The replay page of `counterpoise view` (needs npm at build time; disabled, not failed, without it).
add_subdirectory(viewer)
# Not under the sanitizers: Debian's python3 cannot load an instrumented extension module.
if(COUNTERPOISE_SANITIZE OR COUNTERPOISE_FUZZ)
  set(python_default OFF)
else()
  set(python_default ON)
endif()
option(COUNTERPOISE_BUILD_PYTHON "Build the Python package (python/)" ${python_default})
if(COUNTERPOISE_BUILD_PYTHON)
  # Its CMake files apart: the build tree's python/ is the package's folder (python/CMakeLists.txt).
  add_subdirectory(python python-build)
endif()
include(cmake/install.cmake)
