# A plant plugin built out of tree against an installed Counterpoise:
#   cmake -S plants/examples/pole -B build-pole -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-pole        # → build-pole/pole_plant.so
cmake_minimum_required(VERSION 3.25)
project(pole_plant LANGUAGES CXX)

find_package(counterpoise CONFIG REQUIRED)
# KIND plant brings Simbody (and what its Debian build needs of every file that includes it).
counterpoise_add_plugin(pole_plant KIND plant SOURCES pole_plant.cpp)
