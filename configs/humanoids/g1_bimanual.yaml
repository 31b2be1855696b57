# Unitree G1, both feet held: both hands reach at once, each to its own target (task.effectors).
# The start posture is g1_reach.yaml's; the left shoulder is brought forward like the right one.
name: g1_bimanual
description: "G1, both feet held: both hands reach up and forward to two targets at once"
robot:
  example_robot_data: g1
  end_effector: right_rubber_hand   # the load (task.load) hangs here
  posture:   # [deg] knees slightly bent, arms relaxed forward
    left_hip_pitch_joint: -20
    left_knee_joint: 40
    left_ankle_pitch_joint: -20
    right_hip_pitch_joint: -20
    right_knee_joint: 40
    right_ankle_pitch_joint: -20
    left_elbow_joint: 60
    right_elbow_joint: 60
    left_shoulder_pitch_joint: -20
    right_shoulder_pitch_joint: -20
support:
  feet: [left_ankle_roll_link, right_ankle_roll_link]
task:
  duration: 1.0
  effectors:
    - {frame: right_rubber_hand, offset: [0.10, 0.05, 0.15]}   # [m] up, forward, inward
    - {frame: left_rubber_hand, offset: [0.12, -0.05, 0.10]}
fields:
  focal: {stiffness: 5000.0}
