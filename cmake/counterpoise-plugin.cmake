# How a Counterpoise component library is built: the built-in plants, estimators and controllers
# use this file in the source tree, and a plugin uses the same file from the installed package
# (find_package(counterpoise) includes it).
#
#   counterpoise_add_plugin(NAME KIND plant|estimator|controller SOURCES file.cpp...)
#
# makes NAME.so, which `plugins: [path/NAME.so]` in an experiment, or a folder of
# COUNTERPOISE_PLUGIN_PATH, loads. It links counterpoise::sensing (with the robot model and the
# framework below it); a plant also gets counterpoise::simbody. COUNTERPOISE_PLUGIN is defined, so
# that the registration line also exports the plugin API version the loader checks.
#
#   counterpoise_add_estimator_conformance(PLUGIN NAME TYPE estimator_type [STATIC] [SET key=value...])
#
# adds the estimator conformance suite to the plugin's own ctest: `counterpoise
# evaluate-estimators` runs its scenarios with the plugin loaded, and the test fails unless the
# estimator meets their targets (counterpoise-conformance.cmake); STATIC, for an estimator that does
# not use the wrist's motion, leaves out the scenarios that move the arm.

# counterpoise::simbody: Simbody's headers and libraries, for a plant. Debian's Simbody is built
# without NDEBUG, and the layout of some of its inline classes (StateImpl, Array_) depends on it:
# a translation unit that includes Simbody with NDEBUG defined corrupts the heap in
# realizeTopology(). So such a unit undefines it (-UNDEBUG comes after the configuration's flags on
# the command line), and keeps Eigen's run-time checks off where the configuration meant NDEBUG to
# turn them off. The project's own checks never depend on NDEBUG (core/framework/errors.h).
function(counterpoise_define_simbody_target)
  if(TARGET counterpoise::simbody)
    return()
  endif()
  if(NOT Simbody_FOUND)
    find_package(Simbody 3.7 REQUIRED CONFIG)
  endif()
  add_library(counterpoise::simbody INTERFACE IMPORTED GLOBAL)
  # Simbody's imported targets do not carry their include directory.
  set_target_properties(counterpoise::simbody PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${Simbody_INCLUDE_DIR}"
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${Simbody_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${Simbody_LIBRARIES}"
    INTERFACE_COMPILE_OPTIONS "-UNDEBUG"
    INTERFACE_COMPILE_DEFINITIONS "$<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:EIGEN_NO_DEBUG>")
endfunction()

function(counterpoise_add_plugin name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "KIND" "SOURCES")
  if(NOT arg_KIND MATCHES "^(plant|estimator|controller)$")
    message(FATAL_ERROR "counterpoise_add_plugin(${name}): KIND must be plant, estimator or controller, "
                        "found '${arg_KIND}'")
  endif()
  if(NOT arg_SOURCES)
    message(FATAL_ERROR "counterpoise_add_plugin(${name}): no SOURCES given")
  endif()
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "counterpoise_add_plugin(${name}): unexpected arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  # SHARED, not MODULE: a test may link a component directly to reach its internals; the loader
  # then finds it already loaded and does not register it again.
  add_library(${name} SHARED ${arg_SOURCES})
  target_compile_definitions(${name} PRIVATE COUNTERPOISE_PLUGIN)
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_link_libraries(${name} PRIVATE counterpoise::sensing)
  set_target_properties(${name} PROPERTIES PREFIX "" CXX_EXTENSIONS OFF)
  if(arg_KIND STREQUAL "plant")
    counterpoise_define_simbody_target()
    target_link_libraries(${name} PRIVATE counterpoise::simbody)
    # Simbody 3.7's headers do not compile as C++20.
    set_target_properties(${name} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  endif()
endfunction()

set(_COUNTERPOISE_CMAKE_HELPERS_DIR ${CMAKE_CURRENT_LIST_DIR})
function(counterpoise_add_estimator_conformance)
  cmake_parse_arguments(PARSE_ARGV 0 arg "STATIC" "PLUGIN;TYPE" "SET")
  if(NOT TARGET "${arg_PLUGIN}" OR NOT arg_TYPE)
    message(FATAL_ERROR "counterpoise_add_estimator_conformance: PLUGIN <target> and TYPE <estimator type> are required")
  endif()
  string(REPLACE ";" "|" sets "${arg_SET}")
  add_test(NAME ${arg_PLUGIN}.conformance
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:counterpoise::cli> -DPLUGIN=$<TARGET_FILE:${arg_PLUGIN}>
            -DTYPE=${arg_TYPE} "-DSET=${sets}" -DSTATIC=${arg_STATIC} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${arg_PLUGIN}_conformance
            -P ${_COUNTERPOISE_CMAKE_HELPERS_DIR}/counterpoise-conformance.cmake)
  set_tests_properties(${arg_PLUGIN}.conformance PROPERTIES TIMEOUT 900)
endfunction()
