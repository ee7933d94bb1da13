description: every component section present, only some selected
seed: 18446744073709551615
duration: 1.0e-3
control_rate: 100000
log: {every: 1, wrist_samples: false}
plant:
  type: simbody_humanoid
  pendulum: {initial_angle: -0.01}
  simbody_humanoid:
    model: mahru
    payloads: [{time: 0.5, name: a, mass: 0.5, action: load, duration: 0.25}, {time: 0.9, name: a, action: unload}]
estimator:
  type: ceres_inertial
  static_wrench: {filter_window: 3}
  ceres_inertial: {}
controller:
  type: com_zmp
  hold_posture: {}
