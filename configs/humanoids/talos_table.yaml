# Talos (example-robot-data) standing in front of a table: the right hand starts below the table
# top, beside the front edge, and goes to a point above the table. Its straight path would cut
# through the edge: the obstacle field lifts the hand over it.
name: talos_table
description: "Talos, both soles held: right hand over a table edge to a point above the table"
robot:
  example_robot_data: talos
  end_effector: gripper_right_base_link
  locked_joints: [gripper_left_joint, gripper_right_joint, head_1_joint, head_2_joint]
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25}   # [deg] arms off their limits
support:
  feet: [left_sole_link, right_sole_link]
task:
  # [m] world frame; the gripper frame is 0.15 m above its fingertips: this holds them 4 cm above
  # the table top (z = 0.76 m)
  target: [0.45, -0.40, 0.95]
  duration: 2.0
fields:
  focal: {stiffness: 5000.0}
  obstacles: {distance: 0.05, gain: 400.0}   # [m] activation distance, [N] force at contact
obstacles:
  - {name: table, shape: box, size: [0.60, 1.00, 0.04], pose: {xyz: [0.60, -0.20, 0.74]}}
