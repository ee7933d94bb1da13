description: >
  The paper's Fig. 5: the schedule of Fig. 4 under CoM-ZMP control (eq. 5) resolved by MECoM
  (eq. 3-4), but without mass augmentation: the model CoM ignores the objects while the measured
  ZMP sees them, so the controller settles with the true CoM further toward the load than with no
  control at all (eq. 5 predicts the Fig. 4 shift times K_G/(K_G - K_z)). The basket arm holds its
  joints, so the payload moves with the body, as in the paper.
seed: 1
duration: 32.0
control_rate: 1000
plant:
  type: simbody_humanoid
  simbody_humanoid:
    model: mahru
    payloads:
      - {time: 3.0, name: small_1, mass: 0.5, action: load, position: [0.03, 0.03, 0]}
      - {time: 6.0, name: small_2, mass: 0.5, action: load, position: [-0.03, 0.03, 0]}
      - {time: 9.0, name: small_3, mass: 0.5, action: load, position: [0.03, -0.03, 0]}
      - {time: 12.0, name: large, mass: 2.0, action: load, position: [0, 0, 0.02]}
      - {time: 20.0, name: large, mass: 2.0, action: unload}
      - {time: 23.0, name: small_3, mass: 0.5, action: unload}
      - {time: 26.0, name: small_2, mass: 0.5, action: unload}
      - {time: 29.0, name: small_1, mass: 0.5, action: unload}
    noise:
      ft_force: {white: 0.1}
      ft_torque: {white: 0.005}
estimator:
  type: none
controller:
  type: com_zmp
  com_zmp:
    k_com: 1.0
    k_zmp: 0.3
    augmentation: false
    resolver: mecom
log:
  every: 10
