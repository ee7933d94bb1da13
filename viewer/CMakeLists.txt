# The replay page of `counterpoise view`: page.html, and src/replay.js with three.js bundled into one
# script by esbuild, both from the npm registry at build time. Without npm, or when the registry
# cannot be reached, the rest of the build goes on: the page is not built, `counterpoise view` says
# why, and the reason is printed here and at build time.
set(viewer_dir ${PROJECT_BINARY_DIR}/${COUNTERPOISE_DATA_DIR}/viewer)
file(MAKE_DIRECTORY ${viewer_dir})
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/page.html ${viewer_dir}/page.html SYMBOLIC)
find_program(COUNTERPOISE_NPM npm)
if(NOT COUNTERPOISE_NPM)
  set(reason "npm was not found when the build was configured (scripts/install-deps installs it)")
  message(WARNING "counterpoise view is disabled: ${reason}")
  file(WRITE ${viewer_dir}/unavailable.txt "${reason}")
  return()
endif()
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/replay.stamp
  COMMAND ${CMAKE_COMMAND} -DNPM=${COUNTERPOISE_NPM} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}
          -DWORK=${CMAKE_CURRENT_BINARY_DIR}/npm -DOUT=${viewer_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/bundle.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/replay.stamp
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/src/replay.js
          ${CMAKE_CURRENT_SOURCE_DIR}/bundle.cmake
  COMMENT "Bundling the replay page (three.js and esbuild from the npm registry)"
  VERBATIM)
add_custom_target(counterpoise_viewer ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/replay.stamp)
install(FILES page.html DESTINATION ${COUNTERPOISE_DATA_DIR}/viewer)
install(FILES ${viewer_dir}/replay.js DESTINATION ${COUNTERPOISE_DATA_DIR}/viewer OPTIONAL)
install(FILES ${viewer_dir}/unavailable.txt DESTINATION ${COUNTERPOISE_DATA_DIR}/viewer OPTIONAL)

if(COUNTERPOISE_BUILD_TESTS AND NOT COUNTERPOISE_SANITIZE)
  # A real browser, headless, with the network off (tests/test_view.py); Debian's interpreter for
  # its PIL and pytest.
  find_program(COUNTERPOISE_CHROMIUM chromium)
  if(COUNTERPOISE_CHROMIUM AND EXISTS /usr/bin/python3)
    add_test(NAME viewer_replay
      COMMAND /usr/bin/python3 -s -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(viewer_replay PROPERTIES
      ENVIRONMENT "COUNTERPOISE_BIN=$<TARGET_FILE:counterpoise_cli>;COUNTERPOISE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 600)
  else()
    message(WARNING "The replay's browser test is not added: it needs chromium (scripts/install-deps)")
  endif()
  # The build goes on without the registry (tests/without_registry.cmake).
  add_test(NAME viewer_build_without_registry
    COMMAND ${CMAKE_COMMAND} -DNPM=${COUNTERPOISE_NPM} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/without-registry -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/without_registry.cmake)
endif()
