# libFuzzer targets (COUNTERPOISE_FUZZ, clang): one per loader that reads files a user hands in.
# scripts/fuzz runs each for a bounded time from its seed corpus in corpus/<target>/; an input that
# ever failed is kept in regressions/<target>/ and replayed by tests/unit/fuzz_regression_test.cpp.
foreach(target experiment_config urdf csv_log)
  add_executable(${target}_fuzzer ${target}_fuzzer.cpp fuzz_harness.cpp)
  target_compile_options(${target}_fuzzer PRIVATE ${COUNTERPOISE_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target}_fuzzer PRIVATE counterpoise::experiment)
  set_target_properties(${target}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  if(COUNTERPOISE_BUILD_TESTS)
    # Every seed and every kept failure once, with the sanitizers (-runs=0: no new inputs).
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    endif()
    add_test(NAME fuzz_${target}_corpus COMMAND ${target}_fuzzer -runs=0 ${inputs})
    set_tests_properties(fuzz_${target}_corpus PROPERTIES TIMEOUT 300)
  endif()
endforeach()
