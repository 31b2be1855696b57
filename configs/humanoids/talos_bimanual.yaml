# Talos standing on both feet: both hands reach at once, each to its own target (task.effectors),
# while the head follows the right hand's moving target (task.gaze on head_2_link, whose x axis
# points forward). Two focal fields, a gaze field and the paper's
# walls in one composer.
name: talos_bimanual
description: "Talos, both soles held: both hands reach to two targets in front of the chest at once, the head following the right hand"
robot:
  example_robot_data: talos
  end_effector: gripper_right_base_link   # the load (task.load) hangs here
  locked_joints: [gripper_left_joint, gripper_right_joint]
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25}   # [deg] arms off their limits
support:
  feet: [left_sole_link, right_sole_link]
task:
  duration: 1.2
  effectors:
    - {frame: gripper_right_base_link, target: [0.45, -0.20, 1.20]}   # [m] world
    - {frame: gripper_left_base_link, target: [0.40, 0.25, 1.05]}
  gaze: {frame: head_2_link, axis: [1, 0, 0], target: gripper_right_base_link}
fields:
  focal: {stiffness: 5000.0}
