# Talos (example-robot-data), both soles held: the right hand reaches across the body to the left
# hip. The moving target's straight path runs through the pelvis: without the self-collision field
# (variant `off`, which only measures) the hand passes through the body; with it (`on`) the hand
# stops at the pelvis, at a positive distance, and the run says what stopped it.
name: talos_self_collision
description: "Talos: right hand across the body to the left hip, self-collision field on and off"
robot:
  example_robot_data: talos            # its SRDF's disabled pairs are skipped
  end_effector: gripper_right_base_link
  locked_joints: [gripper_left_joint, gripper_right_joint, head_1_joint, head_2_joint]
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25}   # [deg] arms off their limits
support:
  feet: [left_sole_link, right_sole_link]
task:
  target: [0.10, 0.12, 0.88]           # [m] world: in front of the left hip joint, at the pelvis
  duration: 1.5
fields:
  focal: {stiffness: 5000.0}
  self_collision: {distance: 0.05, gain: 400.0}   # [m] activation distance, [N] force at contact
variants:
  - {name: "on"}
  - {name: "off", fields: {self_collision: {enabled: false}}}
