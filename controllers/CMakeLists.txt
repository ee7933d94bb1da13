target_sources(counterpoise PRIVATE
  hold_posture.cpp
)
