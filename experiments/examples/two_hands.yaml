description: >
  A load in each hand: Mahru holds the basket in its right hand and objects in its left, loaded and
  unloaded independently at different times. Each wrist sensor has its own estimator state and
  wrist log, and CoM-ZMP control with mass augmentation (eq. 8-9) adds each hand's estimate to the
  model CoM as a point mass on that hand, so the true CoM and the ZMP stay within millimetres.
seed: 1
duration: 25.0
control_rate: 1000
plant:
  type: simbody_humanoid
  simbody_humanoid:
    model: mahru
    hands: [wrist_right, wrist_left]
    payloads:
      - {time: 3.0, name: box, mass: 1.0, action: load, hand: wrist_right}
      - {time: 6.0, name: ball, mass: 1.0, action: load, hand: wrist_left}
      - {time: 9.0, name: large, mass: 1.5, action: load, position: [0, 0, 0.02], hand: wrist_right}
      - {time: 13.0, name: ball, mass: 1.0, action: unload, hand: wrist_left}
      - {time: 16.0, name: large, mass: 1.5, action: unload, hand: wrist_right}
      - {time: 19.0, name: cup, mass: 0.8, action: load, hand: wrist_left}
      - {time: 21.0, name: box, mass: 1.0, action: unload, hand: wrist_right}
    noise:
      ft_force: {white: 0.1}
      ft_torque: {white: 0.005}
estimator:
  type: static_wrench
controller:
  type: com_zmp
  com_zmp:
    augmentation: true
    resolver: mecom
log:
  every: 10
