target_sources(counterpoise PRIVATE
  none_estimator.cpp
)
