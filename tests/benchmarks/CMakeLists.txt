# Speed targets live here, never in timed unit tests. Built by default; run them by hand:
#   build/release/bin/control_tick_benchmark
function(counterpoise_benchmark name)
  add_executable(${name} ${name}.cpp)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  target_compile_options(${name} PRIVATE ${COUNTERPOISE_WARNINGS})
  target_compile_definitions(${name} PRIVATE COUNTERPOISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE counterpoise benchmark::benchmark ${ARGN})
endfunction()

counterpoise_benchmark(control_tick_benchmark yaml-cpp)
