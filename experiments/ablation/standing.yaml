description: >
  The ablation study's experiment: the default model stands holding the basket in its right hand,
  under CoM-ZMP control with mass augmentation; one object is put in at t = 3 s (0.5 s transfer)
  and taken out at t = 7 s, so the last 2 s of the hold (5-7 s) give the plateau shifts and the
  last 2 s of the run the return. Sensor noise as in the paper's experiments. The sweeps in this
  folder vary the estimator, the resolver, the controller, the mass and the arm's motion.
seed: 1
duration: 10.0
control_rate: 1000
plant:
  type: simbody_humanoid
  simbody_humanoid:
    model: mahru
    payloads:
      - {time: 3.0, name: object, mass: 2.0, action: load, position: [0, 0, 0.02]}
      - {time: 7.0, name: object, action: unload}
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
