description: >
  The previous approach (reference: shift) at its rate swept: the measured ZMP deviation shifts the
  CoM reference at k_shift, so the quasi-static loop settles with time constant
  (K_G - K_z)/(k_shift K_G), 1.4 s at the 0.5 1/s of the ablation study; faster rates chase the load
  harder (docs/mecom.md, docs/ablation.md). The ablation study's experiment, three masses, six rates:
  18 runs of 10 s simulated.
base: standing.yaml
time_limit: 1800
set:
  estimator.type: none
  controller.com_zmp.augmentation: false
  controller.com_zmp.reference: shift
grid:
  controller.com_zmp.k_shift: [0.25, 0.5, 1.0, 2.0, 4.0, 8.0]
  plant.simbody_humanoid.payloads[0].mass: [1.0, 3.0, 6.0]
seeds: [1]
