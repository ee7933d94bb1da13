# CVODE in a library of its own: the static SUNDIALS archives with every symbol hidden, so that
# they cannot collide with the old SUNDIALS copy that libSimTKmath exports (see cvode_solver.h).
add_library(counterpoise_cvode SHARED cvode/cvode_solver.cpp)
set_target_properties(counterpoise_cvode PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(counterpoise_cvode PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/counterpoise>)
target_compile_options(counterpoise_cvode PRIVATE ${COUNTERPOISE_WARNINGS})
target_link_libraries(counterpoise_cvode PRIVATE
  SUNDIALS::cvode_static SUNDIALS::sunlinsoldense_static SUNDIALS::sunmatrixdense_static
  SUNDIALS::nvecserial_static)
target_link_options(counterpoise_cvode PRIVATE "LINKER:--exclude-libs,ALL")

target_sources(counterpoise PRIVATE
  pendulum_plant.cpp
  humanoid/stiction_contact.cpp
  humanoid/time_stepper.cpp
  humanoid/humanoid_plant.cpp
)
