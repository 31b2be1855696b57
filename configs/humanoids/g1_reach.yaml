# Unitree G1 (example-robot-data, no SRDF: the neutral posture has straight knees at their limit).
# The same composer as the planar body and Talos; only names and a relaxed start posture differ.
name: g1_reach
description: "G1, both feet held: right-hand reaches forward, sideways, down, and a low one"
robot:
  example_robot_data: g1
  end_effector: right_rubber_hand
  posture:   # [deg] knees slightly bent, arms relaxed forward
    left_hip_pitch_joint: -20
    left_knee_joint: 40
    left_ankle_pitch_joint: -20
    right_hip_pitch_joint: -20
    right_knee_joint: 40
    right_ankle_pitch_joint: -20
    left_elbow_joint: 60
    right_elbow_joint: 60
    right_shoulder_pitch_joint: -20
support:
  feet: [left_ankle_roll_link, right_ankle_roll_link]   # polygon from the four contact spheres
task:
  offset: [0.25, 0.0, 0.0]
  duration: 1.0
fields:
  focal: {stiffness: 5000.0}
variants:
  - {name: forward, task: {offset: [0.25, 0.0, 0.0]}}
  - {name: sideways, task: {offset: [0.0, -0.25, 0.0]}}
  - {name: down, task: {offset: [0.05, 0.0, -0.25]}}
  - {name: low, task: {offset: [0.15, 0.0, -0.40], duration: 1.5}}   # needs knees and trunk
