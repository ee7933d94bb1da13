# The Python package `counterpoise` (docs/python.md): counterpoise/*.py over the extension module
# _counterpoise, and _plugin_host, the embedded interpreter through which the command line loads a
# `.py` plugin. Both live in the package folder, <libdir>/python3/dist-packages/counterpoise in the
# installed tree and in the build tree alike; the build tree's python/ links to that folder.
#
# Debian's interpreter: numpy, pandas and pytest are its packages, and pybind11-dev is built for it.
# Another python3 first on PATH would find none of them.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development)
find_package(pybind11 2.10 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "The Python package is not built: it needs Python 3 with its headers and pybind11 "
                  "(scripts/install-deps installs them), or -DCOUNTERPOISE_BUILD_PYTHON=OFF")
  return()
endif()

set(package_dir ${PROJECT_BINARY_DIR}/${COUNTERPOISE_PYTHON_DIR}/counterpoise)
file(MAKE_DIRECTORY ${package_dir})
file(CREATE_LINK ${COUNTERPOISE_PYTHON_DIR} ${PROJECT_BINARY_DIR}/python SYMBOLIC)
# The package's Python files: links to the sources, so that an edit is used at once.
set(package_files __init__.py)
foreach(file ${package_files})
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/counterpoise/${file} ${package_dir}/${file} SYMBOLIC)
endforeach()

# From the package folder to <libdir>, in both trees.
file(RELATIVE_PATH lib_from_package /${COUNTERPOISE_PYTHON_DIR}/counterpoise /${CMAKE_INSTALL_LIBDIR})

# Not linked to libpython: the interpreter that imports it provides Python's symbols (Debian's
# python3 is linked statically, and a second libpython in its process would be a second Python).
pybind11_add_module(counterpoise_python MODULE src/bindings.cpp src/python_estimator.cpp)
set_target_properties(counterpoise_python PROPERTIES OUTPUT_NAME _counterpoise
  LIBRARY_OUTPUT_DIRECTORY ${package_dir} INSTALL_RPATH "$ORIGIN/${lib_from_package}")
target_compile_options(counterpoise_python PRIVATE ${COUNTERPOISE_WARNINGS})
target_link_libraries(counterpoise_python PRIVATE counterpoise_experiment)

# The command line's interpreter, loaded only for a `.py` plugin (core/framework/plugin_loader.cpp).
add_library(counterpoise_python_host MODULE src/plugin_host.cpp)
set_target_properties(counterpoise_python_host PROPERTIES OUTPUT_NAME _plugin_host PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY ${package_dir} INSTALL_RPATH "$ORIGIN/${lib_from_package}"
  CXX_VISIBILITY_PRESET hidden)
target_compile_options(counterpoise_python_host PRIVATE ${COUNTERPOISE_WARNINGS})
target_link_libraries(counterpoise_python_host PRIVATE pybind11::embed counterpoise_core)
add_dependencies(counterpoise_python counterpoise_python_host)
# The command line loads a `.py` plugin through both.
add_dependencies(counterpoise_cli counterpoise_python)

install(TARGETS counterpoise_python counterpoise_python_host
  LIBRARY DESTINATION ${COUNTERPOISE_PYTHON_DIR}/counterpoise)
list(TRANSFORM package_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/counterpoise/ OUTPUT_VARIABLE package_sources)
install(FILES ${package_sources} DESTINATION ${COUNTERPOISE_PYTHON_DIR}/counterpoise)

if(COUNTERPOISE_BUILD_TESTS)
  # pytest from the source folder, the package from the build tree: Debian's interpreter, with
  # nothing of the user's site-packages.
  add_test(NAME python_api
    COMMAND ${Python3_EXECUTABLE} -s -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_api PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;COUNTERPOISE_BIN=$<TARGET_FILE:counterpoise_cli>;COUNTERPOISE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 600)
endif()
