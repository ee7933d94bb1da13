# Mahru-like humanoid (KIST, 2004): what mahru.urdf does not say. Reference: docs/model.md.
urdf: mahru.urdf
pelvis_link: pelvis
imu_link: pelvis

# Sole 0.22 x 0.12 m, 0.08 m below the ankle, the ankle 0.02 m behind its centre.
feet:
  - name: left
    link: l_foot
    sole_points: [[0.13, 0.06, -0.08], [0.13, -0.06, -0.08], [-0.09, 0.06, -0.08], [-0.09, -0.06, -0.08]]
  - name: right
    link: r_foot
    sole_points: [[0.13, 0.06, -0.08], [0.13, -0.06, -0.08], [-0.09, 0.06, -0.08], [-0.09, -0.06, -0.08]]

# Each 6-axis sensor sits on its link's inboard joint: the ankle ones between the ankle and the foot
# (the foot is distal), the wrist ones between the wrist and the hand (hand, and on the right the
# basket, are distal). Sensor axes are the link's.
sensors:
  - {name: ankle_left, link: l_foot, position: [0, 0, 0]}
  - {name: ankle_right, link: r_foot, position: [0, 0, 0]}
  - {name: wrist_left, link: l_hand, position: [0, 0, 0]}
  - {name: wrist_right, link: r_hand, position: [0, 0, 0]}

# The hands that can hold a payload, the right one first (the default hand of a payload event).
# The basket hangs from the right hand, outboard (-y); a payload rests 3 cm below its centre. The
# left hand holds a payload in its grip, at the tip of the hand (the hand is 0.12 m long).
payload_hands:
  - {sensor: wrist_right, link: basket, basket: [0, 0, -0.03]}
  - {sensor: wrist_left, link: l_hand, basket: [0, 0, -0.12]}

sections:
  - name: left_leg
    kind: leg
    joints: [l_hip_yaw, l_hip_roll, l_hip_pitch, l_knee, l_ankle_pitch, l_ankle_roll]
    end_link: l_foot
  - name: right_leg
    kind: leg
    joints: [r_hip_yaw, r_hip_roll, r_hip_pitch, r_knee, r_ankle_pitch, r_ankle_roll]
    end_link: r_foot
  - name: waist
    kind: waist
    joints: [waist_yaw]
    end_link: torso
  - name: left_arm
    kind: arm
    joints: [l_shoulder_pitch, l_shoulder_roll, l_shoulder_yaw, l_elbow, l_wrist_yaw, l_wrist_pitch]
    end_link: l_hand
    carrier: waist
  - name: right_arm
    kind: arm
    joints: [r_shoulder_pitch, r_shoulder_roll, r_shoulder_yaw, r_elbow, r_wrist_yaw, r_wrist_pitch]
    end_link: r_hand
    carrier: waist
  - name: head
    kind: head
    joints: [neck_yaw, neck_pitch]
    end_link: head
    carrier: waist

# Stiff, well-damped position servos on the legs (they carry the body; damping about a tenth of the
# stiffness in seconds keeps the standing sway from ringing), softer ones above; torque limits are the
# URDF's effort limits. The first matching pattern wins.
servos:
  - {pattern: "*_hip_yaw", kp: 2000, kd: 200, torque_limit: 120}
  - {pattern: "*_hip_roll", kp: 3000, kd: 300, torque_limit: 180}
  - {pattern: "*_hip_pitch", kp: 3000, kd: 300, torque_limit: 200}
  - {pattern: "*_knee", kp: 3500, kd: 300, torque_limit: 200}
  - {pattern: "*_ankle_pitch", kp: 3000, kd: 300, torque_limit: 160}
  - {pattern: "*_ankle_roll", kp: 2500, kd: 250, torque_limit: 120}
  - {pattern: "waist_yaw", kp: 1500, kd: 100, torque_limit: 150}
  - {pattern: "neck_*", kp: 100, kd: 2, torque_limit: 10}
  - {pattern: "*_shoulder_yaw", kp: 300, kd: 5, torque_limit: 50}
  - {pattern: "*_shoulder_*", kp: 500, kd: 8, torque_limit: 80}
  - {pattern: "*_elbow", kp: 300, kd: 5, torque_limit: 50}
  - {pattern: "*_wrist_*", kp: 100, kd: 2, torque_limit: 15}

# Bent knees with the pelvis upright and the soles flat (hip + knee + ankle pitch = 0); the right
# arm slightly abducted to hold the basket clear of the leg, the elbows a little flexed.
initial_posture:
  l_hip_pitch: -0.3
  l_knee: 0.6
  l_ankle_pitch: -0.3
  r_hip_pitch: -0.3
  r_knee: 0.6
  r_ankle_pitch: -0.3
  l_shoulder_pitch: 0.1
  l_shoulder_roll: 0.1
  l_elbow: -0.4
  r_shoulder_pitch: 0.05
  r_shoulder_roll: -0.07
  r_elbow: -0.2
