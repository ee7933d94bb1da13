# The work-precision study of docs/integrators.md, run by `scripts/integrator-study`: the Fig. 6
# experiment (CoM-ZMP control with augmentation, objects loaded at 3, 6 and 9 s) over its first
# `duration` seconds, once per integrator and accuracy, each against a reference run of the same
# model integrated far more tightly. Errors are the largest differences from the reference over
# the logged samples (every 10 ms); wall and CPU times are those of the whole run.
experiment: ../paper/fig6_control_augmentation.yaml
duration: 10.0
reference: {integrator: cvode_bdf, accuracy: 1.0e-7}
integrators:
  linearly_implicit_bdf2: [1.0e-3, 1.0e-4, 1.0e-5]
  rosenbrock_euler: [1.0e-3, 1.0e-4, 1.0e-5]
  cvode_bdf: [1.0e-3, 1.0e-4, 1.0e-5, 1.0e-6]
  cpodes: [1.0e-3, 1.0e-4, 1.0e-5]
  rk_merson: [1.0e-3, 1.0e-4, 1.0e-5]
  rk3: [1.0e-3, 1.0e-4]
  semi_explicit_euler2: [1.0e-3, 1.0e-4]
