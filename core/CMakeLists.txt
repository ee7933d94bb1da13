configure_file(build_info.h.in ${CMAKE_BINARY_DIR}/generated/core/build_info.h @ONLY)

target_sources(counterpoise PRIVATE
  config.cpp
  experiment.cpp
  kinematics.cpp
  metrics.cpp
  model_description.cpp
  payload_math.cpp
  wrist_kinematics.cpp
  estimator_log.cpp
  plugin_loader.cpp
  random.cpp
  registry.cpp
  result_folder.cpp
  robot_description.cpp
  runner.cpp
  sensor_faults.cpp
  host_sensing.cpp
  sensor_screen.cpp
  sweep.cpp
  sweep_runner.cpp
  trace.cpp
  zmp.cpp
)
target_compile_definitions(counterpoise PRIVATE COUNTERPOISE_MODEL_DIR="${CMAKE_SOURCE_DIR}/plants/models")
# urdfdom's structure is read with the TinyXML it is built on (for document order and line numbers).
target_link_libraries(counterpoise PRIVATE tinyxml)

# Headers a plugin builds against (installed by the SDK).
set(COUNTERPOISE_PUBLIC_HEADERS
  ${CMAKE_CURRENT_SOURCE_DIR}/balance_controller.h
  ${CMAKE_CURRENT_SOURCE_DIR}/config.h
  ${CMAKE_CURRENT_SOURCE_DIR}/errors.h
  ${CMAKE_CURRENT_SOURCE_DIR}/payload_estimator.h
  ${CMAKE_CURRENT_SOURCE_DIR}/plant.h
  ${CMAKE_CURRENT_SOURCE_DIR}/random.h
  ${CMAKE_CURRENT_SOURCE_DIR}/registry.h
  ${CMAKE_CURRENT_SOURCE_DIR}/spatial.h
  ${CMAKE_CURRENT_SOURCE_DIR}/types.h
  PARENT_SCOPE)

add_executable(counterpoise_cli
  cli/main.cpp
  cli/experiment_commands.cpp
  cli/estimator_commands.cpp
  cli/model_commands.cpp
  cli/plot_commands.cpp
  cli/sweep_commands.cpp)
set_target_properties(counterpoise_cli PROPERTIES OUTPUT_NAME counterpoise
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_compile_options(counterpoise_cli PRIVATE ${COUNTERPOISE_WARNINGS})
target_link_libraries(counterpoise_cli PRIVATE counterpoise CLI11::CLI11 yaml-cpp)
target_compile_definitions(counterpoise_cli PRIVATE COUNTERPOISE_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")
