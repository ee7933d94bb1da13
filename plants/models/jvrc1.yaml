# JVRC-1 (CNRS-UM LIRMM, CNRS-AIST JRL; 62.4 kg, 44 revolute joints, 7-dof arms). Its URDF is
# third-party and not shipped: load the model by the URDF's path, and this description is found by
# the file's name (jvrc1.urdf -> jvrc1.yaml). Reference: docs/model.md.
urdf: ~
# base_link is a massless root welded to PELVIS_S (joint 'waist'); the pelvis carries the IMU.
pelvis_link: PELVIS_S
imu_link: PELVIS_S

# The URDF's feet are meshes only. The sole comes from the foot link's inertial, read as a solid
# box: 1.5 kg, I = diag(0.001417, 0.005617, 0.006217) gives 0.204 x 0.090 x 0.057 m centred at
# (0.03, 0, -0.07), so the sole spans x -0.072..0.132, y -0.045..0.045 at z = -0.099.
feet:
  - name: left
    link: L_ANKLE_P_S
    sole_points: [[0.132, 0.045, -0.099], [0.132, -0.045, -0.099], [-0.072, 0.045, -0.099], [-0.072, -0.045, -0.099]]
  - name: right
    link: R_ANKLE_P_S
    sole_points: [[0.132, 0.045, -0.099], [0.132, -0.045, -0.099], [-0.072, 0.045, -0.099], [-0.072, -0.045, -0.099]]

# The URDF's own F/T frames: rfsensor / lfsensor sit at the origin of the ankle pitch links and
# rhsensor / lhsensor at the origin of the last wrist links, with the links' axes.
sensors:
  - {name: ankle_left, link: L_ANKLE_P_S, position: [0, 0, 0]}
  - {name: ankle_right, link: R_ANKLE_P_S, position: [0, 0, 0]}
  - {name: wrist_left, link: L_WRIST_Y_S, position: [0, 0, 0]}
  - {name: wrist_right, link: R_WRIST_Y_S, position: [0, 0, 0]}

# JVRC-1 has no basket: a payload is held between the fingers, 0.10 m below the wrist.
payload_hand:
  sensor: wrist_right
  link: R_WRIST_Y_S
  basket: [0, 0, -0.10]

sections:
  - name: left_leg
    kind: leg
    joints: [L_HIP_P, L_HIP_R, L_HIP_Y, L_KNEE, L_ANKLE_R, L_ANKLE_P]
    end_link: L_ANKLE_P_S
  - name: right_leg
    kind: leg
    joints: [R_HIP_P, R_HIP_R, R_HIP_Y, R_KNEE, R_ANKLE_R, R_ANKLE_P]
    end_link: R_ANKLE_P_S
  - name: waist
    kind: waist
    joints: [WAIST_Y, WAIST_P, WAIST_R]
    end_link: WAIST_R_S
  - name: left_arm
    kind: arm
    joints: [L_SHOULDER_P, L_SHOULDER_R, L_SHOULDER_Y, L_ELBOW_P, L_ELBOW_Y, L_WRIST_R, L_WRIST_Y]
    end_link: L_WRIST_Y_S
    carrier: waist
  - name: right_arm
    kind: arm
    joints: [R_SHOULDER_P, R_SHOULDER_R, R_SHOULDER_Y, R_ELBOW_P, R_ELBOW_Y, R_WRIST_R, R_WRIST_Y]
    end_link: R_WRIST_Y_S
    carrier: waist
  - name: head
    kind: head
    joints: [NECK_Y, NECK_R, NECK_P]
    end_link: NECK_P_S
    carrier: waist

# Torque limits stay within the URDF's effort (100 N·m on every joint).
servos:
  - {pattern: "?_HIP_*", kp: 3000, kd: 300, torque_limit: 100}
  - {pattern: "?_KNEE", kp: 3500, kd: 300, torque_limit: 100}
  - {pattern: "?_ANKLE_*", kp: 3000, kd: 300, torque_limit: 100}
  - {pattern: "WAIST_*", kp: 2000, kd: 100, torque_limit: 100}
  - {pattern: "NECK_*", kp: 100, kd: 2, torque_limit: 20}
  - {pattern: "?_SHOULDER_*", kp: 600, kd: 6, torque_limit: 100}
  - {pattern: "?_ELBOW_*", kp: 400, kd: 4, torque_limit: 100}
  - {pattern: "?_WRIST_*", kp: 100, kd: 1, torque_limit: 50}
  # Finger joints (the URDF's mimic joints of the thumbs).
  - {pattern: "*THUMB", kp: 20, kd: 0.2, torque_limit: 10}
  - {pattern: "*INDEX", kp: 20, kd: 0.2, torque_limit: 10}
  - {pattern: "*LITTLE", kp: 20, kd: 0.2, torque_limit: 10}

# Half-sitting: bent knees, pelvis upright and soles flat (hip + knee + ankle pitch = 0), arms
# slightly abducted with the elbows flexed.
initial_posture:
  L_HIP_P: -0.38
  L_KNEE: 0.72
  L_ANKLE_P: -0.34
  R_HIP_P: -0.38
  R_KNEE: 0.72
  R_ANKLE_P: -0.34
  L_SHOULDER_R: 0.17
  L_ELBOW_P: -0.52
  R_SHOULDER_R: -0.17
  R_ELBOW_P: -0.52
