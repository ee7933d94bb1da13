# The scenarios of `counterpoise evaluate-estimators` (docs/writing-an-estimator.md): each
# simulation runs once, with no estimator in the loop and every joint holding its posture, and its
# wrist log is replayed through every estimator named; each case scores one time window of it
# against the trace's true payload.
#
# `experiment` is shared by every simulation; a simulation's own `experiment` is laid over it (maps
# merged key by key, lists and values replaced). The plant may be any plant with a wrist sensor.
experiment:
  seed: 11
  plant:
    type: simbody_humanoid
    simbody_humanoid:
      model: mahru
      # F/T noise as on the robot: sigma_f = 0.1 N, sigma_n = 0.005 N m.
      noise:
        ft_force: {white: 0.1, bias: 0}
        ft_torque: {white: 0.005, bias: 0}
  estimator:
    type: none
  controller:
    type: hold_posture
  log:
    every: 1

# Scripted motion runs at 250 Hz: every changed servo command restarts the integrator, which makes
# moving scenarios expensive at 1 kHz. Loads off the tick grid: a switch exactly at a tick makes the
# integrator restart at it.
#
# Case keys: replay_from (the estimator starts here, fresh), eval_from and eval_to (the window
# scored), change (the end of a load change's transfer, to time convergence from; -1: none) and
# full_com (score the whole CoM, or only its part perpendicular to gravity, which is all a static
# pose observes).
simulations:
  # The arm takes a while to stop swinging after the object is put in at t = 0; then each estimator
  # starts fresh and must be within tolerance after 0.1 s of data.
  - name: static_0.5kg
    experiment:
      duration: 3.0
      control_rate: 1000
      plant: {simbody_humanoid: {payloads: [{time: 0, name: object, mass: 0.5, action: load, position: [0.02, 0.01, 0], duration: 0}]}}
    cases:
      - {name: static_0.5kg, replay_from: 2.5, eval_from: 2.6, eval_to: 3.0}
  - name: static_2kg
    experiment:
      duration: 3.0
      control_rate: 1000
      plant: {simbody_humanoid: {payloads: [{time: 0, name: object, mass: 2.0, action: load, position: [0.02, 0.01, 0], duration: 0}]}}
    cases:
      - {name: static_2kg, replay_from: 2.5, eval_from: 2.6, eval_to: 3.0}
  - name: static_5kg
    experiment:
      duration: 3.0
      control_rate: 1000
      plant: {simbody_humanoid: {payloads: [{time: 0, name: object, mass: 5.0, action: load, position: [0.02, 0.01, 0], duration: 0}]}}
    cases:
      - {name: static_5kg, replay_from: 2.5, eval_from: 2.6, eval_to: 3.0}
  - name: slow_motion
    experiment:
      duration: 2.5
      control_rate: 250
      plant: {simbody_humanoid: {payloads: [{time: 0, name: object, mass: 2.0, action: load, position: [0.02, 0.01, 0], duration: 0}]}}
      controller:
        hold_posture:
          sinusoids:
            - {joint: r_shoulder_pitch, amplitude: 0.15, frequency: 0.4, start: 0.5}
            - {joint: r_elbow, amplitude: 0.15, frequency: 0.3, start: 0.5}
    cases:
      - {name: slow_motion, replay_from: 0.5, eval_from: 1.5, eval_to: 2.5}
  # The wrist turns at up to 35 rad/s²: the held body's inertia torque is then many times the
  # torque noise, and a fit without it takes that misfit for changes of load (docs/estimators.md,
  # "Conformance"). The linear fits fit it here, as ceres_inertial always does.
  - name: fast_shaking
    estimator_keys: {estimate_inertia: true}
    experiment:
      duration: 2.5
      control_rate: 250
      plant: {simbody_humanoid: {payloads: [{time: 0, name: object, mass: 2.0, action: load, position: [0.02, 0.01, 0], duration: 0}]}}
      controller:
        hold_posture:
          sinusoids:
            - {joint: r_elbow, amplitude: 0.1, frequency: 1.5, start: 0.5}
            - {joint: r_wrist_pitch, amplitude: 0.08, frequency: 2.0, start: 0.5}
            - {joint: r_wrist_yaw, amplitude: 0.08, frequency: 1.0, start: 0.5}
    cases:
      - {name: fast_shaking, replay_from: 0.4, eval_from: 1.3, eval_to: 2.5, full_com: true}
  - name: load_step
    experiment:
      duration: 2.0
      control_rate: 1000
      plant:
        simbody_humanoid:
          payloads:
            - {time: 0.6005, name: object, mass: 2.0, action: load, position: [0.02, 0.01, 0], duration: 0}
            - {time: 1.4005, name: object, mass: 2.0, action: unload, duration: 0}
    cases:
      - {name: load_step, replay_from: 0.2, eval_from: 0.8, eval_to: 1.4, change: 0.6005}
      - {name: unload, replay_from: 0.2, eval_from: 1.6, eval_to: 2.0, change: 1.4005}
  # A constant sensor bias (0.5 N, 0.02 N m) that the first 0.4 s, with nothing held, tare out.
  - name: bias_tare
    estimator_keys: {tool.tare_duration: 0.4}
    experiment:
      duration: 3.0
      control_rate: 1000
      plant:
        simbody_humanoid:
          payloads: [{time: 0.8005, name: object, mass: 2.0, action: load, position: [0.02, 0.01, 0], duration: 0}]
          noise:
            ft_force: {white: 0.1, bias: 0.5}
            ft_torque: {white: 0.005, bias: 0.02}
    cases:
      - {name: bias_tare, replay_from: 0.2, eval_from: 2.6, eval_to: 3.0}

# Recordings made from first principles (core/model/payload_math.h, MakeStaticPoseLog), shaped like
# a wrist sensor's calibration on the robot: static poses one second apart, an unknown sensor
# bias of 5–20 N and 0.2–1 N·m, noise above the configured sigma (0.1 N, 0.005 N·m) and readings
# quantised. Each estimator runs with tool.source: none and, where it has the key,
# estimate_bias: true; scored over the last pose: the mass, and the CoM on the axes observed.
# At 1 Hz a pose is one sample: the mass's std is at least σ_f/(g·√N), 0.32 % with 30 poses,
# against which a 0.5 % criterion is luck; 90 bring it to 0.18 % (docs/estimators.md). At 1 kHz
# 30 poses are plenty.
recordings:
  - name: poses_1Hz_bias
    log: {rate: 1, poses: 90, force_sigma: 0.2, torque_sigma: 0.01, force_quantum: 0.05, torque_quantum: 0.0025, seed: 1}
  - name: poses_1kHz_bias
    log: {rate: 1000, force_sigma: 0.2, torque_sigma: 0.01, force_quantum: 0.05, torque_quantum: 0.0025, seed: 2}
  # The bias drifts over the first half (0.9 N and 0.05 N·m in all), then stays.
  - name: poses_1Hz_drift
    log: {rate: 1, poses: 90, force_sigma: 0.2, torque_sigma: 0.01, force_quantum: 0.05, torque_quantum: 0.0025,
          force_drift: [0.016, -0.0093333, 0.02], torque_drift: [0.0008, -0.0004, 0.0010667], drift_until: 45, seed: 3}
  - name: poses_1kHz_drift
    log: {rate: 1000, force_sigma: 0.2, torque_sigma: 0.01, force_quantum: 0.05, torque_quantum: 0.0025,
          force_drift: [0.048, -0.028, 0.06], torque_drift: [0.0024, -0.0012, 0.0032], drift_until: 15, seed: 4}
