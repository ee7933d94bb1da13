# An estimator plugin built out of tree against an installed Counterpoise:
#   cmake -S estimators/examples/rls -B build-rls -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-rls        # → build-rls/rls_estimator.so
cmake_minimum_required(VERSION 3.16)
project(rls_estimator LANGUAGES CXX)

find_package(counterpoise CONFIG REQUIRED)
counterpoise_add_estimator(rls_estimator rls_estimator.cpp)
