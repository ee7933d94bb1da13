description: >
  A planar inverted pendulum standing on a two-point compliant foot, its ankle servo holding a
  slight forward lean, pushed sideways at t = 2 s. The smallest real Simbody experiment: it
  exercises the whole control loop, the load-cell ZMP and the result folder in a few seconds.
seed: 1
duration: 5.0
control_rate: 1000
plant:
  type: pendulum
  pendulum:
    initial_angle: 0.02
    push: {start: 2.0, duration: 0.2, force: 20.0}
    load_cell_noise: {white: 0.5, quantum: 0.01}
    encoder_noise: {quantum: 0.0001}
estimator:
  type: none
controller:
  type: hold_posture
log:
  every: 10
