# A controller plugin built out of tree against an installed Counterpoise:
#   cmake -S controllers/examples/hold -B build-hold -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-hold        # → build-hold/hold_controller.so
cmake_minimum_required(VERSION 3.25)
project(hold_controller LANGUAGES CXX)

find_package(counterpoise CONFIG REQUIRED)
counterpoise_add_plugin(hold_controller KIND controller SOURCES hold_controller.cpp)
