target_sources(counterpoise PRIVATE
  none_estimator.cpp
  static_wrench_estimator.cpp
  ceres_inertial_estimator.cpp
  oracle_estimator.cpp
)
