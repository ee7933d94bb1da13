# An estimator plugin built out of tree against an installed Counterpoise:
#   cmake -S estimators/examples/rls -B build-rls -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-rls        # → build-rls/rls_estimator.so
#   ctest --test-dir build-rls     # the estimator conformance suite, run on it
cmake_minimum_required(VERSION 3.25)
project(rls_estimator LANGUAGES CXX)

find_package(counterpoise CONFIG REQUIRED)
counterpoise_add_plugin(rls_estimator KIND estimator SOURCES rls_estimator.cpp)

enable_testing()
# Recursive least squares on the static relation: scored on the scenarios without arm motion.
counterpoise_add_estimator_conformance(PLUGIN rls_estimator TYPE rls STATIC)
