description: >
  The paper's Fig. 6: the schedule of Fig. 4 under CoM-ZMP control (eq. 5) resolved by MECoM
  (eq. 3-4), with mass augmentation (eq. 8-9): the wrist sensor's estimate of the held objects joins
  the hand as a virtual link, so the model CoM is the true CoM and the references never change.
  The true CoM and the ZMP stay within millimetres while the body leans away from the load.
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
  type: static_wrench
controller:
  type: com_zmp
  com_zmp:
    k_com: 1.0
    k_zmp: 0.3
    augmentation: true
    resolver: mecom
log:
  every: 10
