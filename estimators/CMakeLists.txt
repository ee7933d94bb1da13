# The built-in estimators: a component library like any estimator plugin.
counterpoise_add_plugin(counterpoise_estimators KIND estimator SOURCES
  none_estimator.cpp
  static_wrench_estimator.cpp
  recursive_ls_estimator.cpp
  kalman_estimator.cpp
  ceres_inertial_estimator.cpp
  oracle_estimator.cpp)
target_link_libraries(counterpoise_estimators PRIVATE Ceres::ceres)
counterpoise_add_builtin_component(counterpoise_estimators)
