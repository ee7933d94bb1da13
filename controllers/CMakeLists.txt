target_sources(counterpoise PRIVATE
  com_zmp.cpp
  hold_posture.cpp
)
