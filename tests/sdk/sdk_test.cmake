# The SDK as a researcher uses it: install Counterpoise to a fresh prefix, build the example
# estimator plugin (estimators/examples/rls) out of tree against it with find_package, run an
# experiment that loads the built .so with the installed command line, and check its estimate.
# Then a plugin built against another plugin API version must be refused, naming both versions.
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
foreach(f bin/counterpoise include/counterpoise/core/framework/registry.h include/counterpoise/core/model/payload_math.h)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "the install has no ${f}")
  endif()
endforeach()
file(GLOB_RECURSE config_file ${prefix}/*/counterpoise-config.cmake)
if(NOT config_file)
  message(FATAL_ERROR "the install has no counterpoise-config.cmake")
endif()
file(GLOB_RECURSE targets_files ${prefix}/*/counterpoiseTargets*.cmake)
foreach(f ${targets_files})
  file(READ ${f} text)
  if(text MATCHES "[Ss]im[Tt][Kk]|[Ss]imbody")
    message(FATAL_ERROR "the exported interface mentions Simbody: ${f}")
  endif()
endforeach()

# Out of tree, with nothing but the install prefix.
run_checked(${CMAKE_COMMAND} -S ${SOURCE_DIR}/estimators/examples/rls -B ${WORK_DIR}/rls
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run_checked(${CMAKE_COMMAND} --build ${WORK_DIR}/rls)
set(plugin ${WORK_DIR}/rls/rls_estimator.so)
if(NOT EXISTS ${plugin})
  message(FATAL_ERROR "the example did not produce ${plugin}")
endif()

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
set(ENV{COUNTERPOISE_MODEL_DIR} ${prefix}/share/counterpoise/models)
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
