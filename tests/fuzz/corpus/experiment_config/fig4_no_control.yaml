description: >
  The paper's Fig. 4: the default model stands holding the basket in its right hand, every joint
  holding its posture (no balance control). Three 0.5 kg objects are put into the basket at t = 3,
  6 and 9 s and a 2 kg one at 12 s; they are taken out again in reverse (2 kg at 20 s, then 23,
  26, 29 s). The true CoM and the measured ZMP drift toward the load; the pelvis does not move.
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
controller:
  type: hold_posture
log:
  every: 10
