cmake_minimum_required(VERSION 3.25)
project(counterpoise VERSION 0.1.0 LANGUAGES CXX)

# Simbody 3.7's headers do not compile as C++20.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Debian's Simbody is built without NDEBUG, and the layout of some of its inline classes
# (StateImpl, Array_) depends on it: a translation unit that includes Simbody with NDEBUG defined
# corrupts the heap in realizeTopology(). So no NDEBUG anywhere; Eigen's own run-time checks are
# switched off separately. The project's checks never depend on NDEBUG (core/framework/errors.h).
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DEIGEN_NO_DEBUG" CACHE STRING "Release flags (no NDEBUG: see above)" FORCE)
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g -DEIGEN_NO_DEBUG" CACHE STRING "RelWithDebInfo flags (no NDEBUG)" FORCE)

option(COUNTERPOISE_BUILD_TESTS "Build the unit tests and benchmarks" ON)
option(COUNTERPOISE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (the asan preset)" OFF)
option(COUNTERPOISE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; the asan preset)" OFF)

if(COUNTERPOISE_SANITIZE)
  # Every target, the shared library and the plugins included; the Debian libraries stay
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
  # Coverage feedback from the loaders inside the library; libFuzzer's own main is linked into the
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

# Simbody's imported targets do not carry their include directory.
add_library(counterpoise_simbody INTERFACE)
target_include_directories(counterpoise_simbody SYSTEM INTERFACE ${Simbody_INCLUDE_DIR})
target_link_libraries(counterpoise_simbody INTERFACE ${Simbody_LIBRARIES})

add_library(counterpoise_urdfdom INTERFACE)
target_include_directories(counterpoise_urdfdom SYSTEM INTERFACE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(counterpoise_urdfdom INTERFACE ${urdfdom_LIBRARIES})

execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE COUNTERPOISE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT COUNTERPOISE_GIT_COMMIT)
  set(COUNTERPOISE_GIT_COMMIT "unknown")
endif()

# One shared library holds the framework and every built-in component, so that the
# one-line static registrations in each source file always run when it is loaded.
add_library(counterpoise SHARED)
add_library(counterpoise::counterpoise ALIAS counterpoise)
set_target_properties(counterpoise PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME counterpoise)
target_include_directories(counterpoise PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/counterpoise>)
target_compile_options(counterpoise PRIVATE ${COUNTERPOISE_WARNINGS})
target_link_libraries(counterpoise
  PUBLIC Eigen3::Eigen
  PRIVATE counterpoise_simbody counterpoise_urdfdom counterpoise_cvode Ceres::ceres
          yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS} Threads::Threads)

add_subdirectory(core)
add_subdirectory(plants)
add_subdirectory(estimators)
add_subdirectory(controllers)

if(COUNTERPOISE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COUNTERPOISE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
include(cmake/install.cmake)
