# The SDK as a researcher uses it: install Counterpoise to a fresh prefix, build the example
# plugin of each kind (estimators/examples/rls, plants/examples/pole, controllers/examples/hold)
# out of tree against it with find_package, run experiments that load the built .so files with the
# installed command line, and check what they did. Then a plugin built against another plugin API
# version must be refused, naming both versions.
#
# cmake -DBUILD_DIR=<build tree> -DSOURCE_DIR=<source tree> -DWORK_DIR=<scratch> -P sdk_test.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "sdk_test.cmake: -D${var}=... is required")
  endif()
endforeach()

function(run_checked)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (exit ${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

run_checked(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
file(GLOB_RECURSE components ${prefix}/*/counterpoise/components/counterpoise_plants.so)
foreach(f bin/counterpoise include/counterpoise/core/framework/registry.h include/counterpoise/core/model/payload_math.h
          share/counterpoise/models/mahru.yaml share/counterpoise/scripts/plot_run.py)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "the install has no ${f}")
  endif()
endforeach()
if(NOT components)
  message(FATAL_ERROR "the install has no built-in component library counterpoise/components/counterpoise_plants.so")
endif()
# Only the public headers: not the command line's, not the loader's internals, not the components'.
file(GLOB_RECURSE private_headers ${prefix}/include/counterpoise/core/cli/* ${prefix}/include/*/plugin_registration.h
     ${prefix}/include/counterpoise/plants/* ${prefix}/include/counterpoise/estimators/*)
if(private_headers)
  message(FATAL_ERROR "the install has headers that are no part of the SDK: ${private_headers}")
endif()
file(GLOB_RECURSE config_file ${prefix}/*/counterpoise-config.cmake)
if(NOT config_file)
  message(FATAL_ERROR "the install has no counterpoise-config.cmake")
endif()
file(GLOB_RECURSE targets_files ${prefix}/*/counterpoiseTargets*.cmake)
foreach(f ${targets_files})
  file(READ ${f} text)
  if(text MATCHES "[Ss]im[Tt][Kk]|[Ss]imbody|[Cc]eres|[Ss][Uu][Nn][Dd][Ii][Aa][Ll][Ss]")
    message(FATAL_ERROR "the exported interface mentions a simulator library: ${f}")
  endif()
endforeach()

# Out of tree, with nothing but the install prefix: one plugin of each kind. Against a sanitized
# framework a plugin must make Eigen's heap choice as the framework did: Eigen frees with its own
# aligned allocator when __SANITIZE_ADDRESS__ is defined and with free() otherwise, so Eigen
# vectors that cross the plugin boundary (a plant's readings) need the same definition on both sides.
set(example_flags "")
if(SANITIZE)
  set(example_flags -DCMAKE_CXX_FLAGS=-D__SANITIZE_ADDRESS__=1)
endif()
foreach(example estimators/examples/rls plants/examples/pole controllers/examples/hold)
  get_filename_component(name ${example} NAME)
  run_checked(${CMAKE_COMMAND} -S ${SOURCE_DIR}/${example} -B ${WORK_DIR}/${name}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release ${example_flags})
  run_checked(${CMAKE_COMMAND} --build ${WORK_DIR}/${name})
endforeach()
set(plugin ${WORK_DIR}/rls/rls_estimator.so)
set(plant_plugin ${WORK_DIR}/pole/pole_plant.so)
set(controller_plugin ${WORK_DIR}/hold/hold_controller.so)
foreach(f ${plugin} ${plant_plugin} ${controller_plugin})
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "the example did not produce ${f}")
  endif()
endforeach()

# The estimator on a built-in plant and controller. No variable points the installed command line
# at its models or components: it finds them relative to its own libraries.
file(WRITE ${WORK_DIR}/rls.yaml "seed: 2
duration: 1.5
control_rate: 1000
plugins: [${plugin}]
plant:
  type: simbody_humanoid
  simbody_humanoid:
    payloads: [{time: 0.5005, name: object, mass: 2.0, action: load, duration: 0}]
    noise: {ft_force: {white: 0.1}, ft_torque: {white: 0.005}}
estimator:
  type: rls
controller:
  type: hold_posture
")
unset(ENV{COUNTERPOISE_MODEL_DIR})
unset(ENV{COUNTERPOISE_PLUGIN_PATH})
run_checked(${prefix}/bin/counterpoise run ${WORK_DIR}/rls.yaml --out ${WORK_DIR}/run)

file(READ ${WORK_DIR}/run/manifest.json manifest)
if(NOT manifest MATCHES "rls_estimator.so")
  message(FATAL_ERROR "the manifest does not list the plugin:\n${manifest}")
endif()
file(STRINGS ${WORK_DIR}/run/trace.csv lines)
list(GET lines 0 header)
list(GET lines -1 last)
string(REPLACE "," ";" header "${header}")
string(REPLACE "," ";" last "${last}")
list(FIND header est_mass column)
list(GET last ${column} mass)
if(mass LESS 1.96 OR mass GREATER 2.04)
  message(FATAL_ERROR "the plugin estimated ${mass} kg at the end, expected 2 kg within 2 %")
endif()
message(STATUS "rls plugin loaded from the install and estimated ${mass} kg (true 2 kg)")

# The plant and the controller plugins together: the pole, leaning 0.1 rad, is brought upright, so
# its mass centre ends above the pin (x = 0, z = com_height = 0.5 m).
file(WRITE ${WORK_DIR}/pole.yaml "duration: 1.5
control_rate: 500
plugins: [${plant_plugin}, ${controller_plugin}]
plant:
  type: pole
  pole: {initial_angle: 0.1, com_height: 0.5}
controller:
  type: hold
  hold: {target: 0.0, speed: 0.5}
")
run_checked(${prefix}/bin/counterpoise run ${WORK_DIR}/pole.yaml --out ${WORK_DIR}/pole_run)
file(READ ${WORK_DIR}/pole_run/manifest.json manifest)
if(NOT manifest MATCHES "pole_plant.so" OR NOT manifest MATCHES "hold_controller.so")
  message(FATAL_ERROR "the manifest does not list the plant and controller plugins:\n${manifest}")
endif()
file(STRINGS ${WORK_DIR}/pole_run/trace.csv lines)
list(GET lines 0 header)
list(GET lines -1 last)
string(REPLACE "," ";" header "${header}")
string(REPLACE "," ";" last "${last}")
list(FIND header true_com_x column_x)
list(FIND header true_com_z column_z)
if(column_x LESS 0 OR column_z LESS 0)
  message(FATAL_ERROR "the trace has no true_com_x / true_com_z columns of the plant plugin: ${header}")
endif()
list(GET last ${column_x} com_x)
list(GET last ${column_z} com_z)
if(com_x LESS -0.001 OR com_x GREATER 0.001 OR com_z LESS 0.499 OR com_z GREATER 0.501)
  message(FATAL_ERROR "the pole ended with its mass centre at x = ${com_x}, z = ${com_z} m, "
                      "expected x = 0 and z = 0.5 m within 1 mm")
endif()
message(STATUS "plant and controller plugins loaded from the install: mass centre at x = ${com_x}, z = ${com_z} m")

# The conformance suite, added to the plugin's own ctest by counterpoise_add_estimator_conformance.
execute_process(COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${WORK_DIR}/rls --output-on-failure
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "rls_estimator.conformance")
  message(FATAL_ERROR "the rls plugin's own conformance test failed (exit ${rc}):\n${out}\n${err}")
endif()
message(STATUS "the rls plugin's conformance test passed in its own ctest")

# The same plugin built against another API version is refused, with both versions named.
run_checked(${CMAKE_COMMAND} -S ${SOURCE_DIR}/estimators/examples/rls -B ${WORK_DIR}/rls_v999
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS=-DCOUNTERPOISE_PLUGIN_API_VERSION=999)
run_checked(${CMAKE_COMMAND} --build ${WORK_DIR}/rls_v999)
file(READ ${WORK_DIR}/rls.yaml text)
string(REPLACE "${WORK_DIR}/rls/" "${WORK_DIR}/rls_v999/" text "${text}")
file(WRITE ${WORK_DIR}/rls_v999.yaml "${text}")
execute_process(COMMAND ${prefix}/bin/counterpoise validate ${WORK_DIR}/rls_v999.yaml
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "API version 999" OR NOT err MATCHES "has API version [0-9]+")
  message(FATAL_ERROR "expected exit 2 naming both API versions, got ${rc}:\n${out}${err}")
endif()
message(STATUS "a plugin built against API version 999 was refused: ${err}")
