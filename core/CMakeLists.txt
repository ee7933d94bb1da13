configure_file(framework/build_info.h.in ${CMAKE_BINARY_DIR}/generated/core/framework/build_info.h @ONLY)

target_sources(counterpoise PRIVATE
  framework/config.cpp
  experiment/experiment.cpp
  model/kinematics.cpp
  experiment/metrics.cpp
  model/model_description.cpp
  model/payload_math.cpp
  model/wrist_kinematics.cpp
  experiment/estimator_log.cpp
  framework/plugin_loader.cpp
  framework/random.cpp
  framework/registry.cpp
  experiment/result_folder.cpp
  model/robot_description.cpp
  experiment/runner.cpp
  sensing/sensor_faults.cpp
  sensing/sensor_screen.cpp
  sweep/sweep.cpp
  sweep/sweep_runner.cpp
  experiment/trace.cpp
  model/zmp.cpp
)
target_compile_definitions(counterpoise PRIVATE COUNTERPOISE_MODEL_DIR="${CMAKE_SOURCE_DIR}/plants/models")
# urdfdom's structure is read with the TinyXML it is built on (for document order and line numbers).
target_link_libraries(counterpoise PRIVATE tinyxml)

# Headers a plugin builds against (installed by the SDK).
set(COUNTERPOISE_PUBLIC_HEADERS
  ${CMAKE_CURRENT_SOURCE_DIR}/framework/balance_controller.h
  ${CMAKE_CURRENT_SOURCE_DIR}/framework/config.h
  ${CMAKE_CURRENT_SOURCE_DIR}/framework/errors.h
  ${CMAKE_CURRENT_SOURCE_DIR}/framework/payload_estimator.h
  ${CMAKE_CURRENT_SOURCE_DIR}/framework/plant.h
  ${CMAKE_CURRENT_SOURCE_DIR}/framework/random.h
  ${CMAKE_CURRENT_SOURCE_DIR}/framework/registry.h
  ${CMAKE_CURRENT_SOURCE_DIR}/framework/types.h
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
