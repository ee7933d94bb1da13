# The built-in controllers: a component library like any controller plugin.
counterpoise_add_plugin(counterpoise_controllers KIND controller SOURCES
  com_zmp.cpp
  dcm_stabilizer.cpp
  hold_posture.cpp
  resolvers.cpp)
counterpoise_add_builtin_component(counterpoise_controllers)
