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
  # [deg] arms off their limits, both forearms held forward (elbows 90 deg) as talos_reach.yaml's
  # free arm. With the forearms hanging, the hands started at the hips 0.58 m from the midline,
  # 0.65 / 0.52 m from targets near the arms' reach: the body leaned, its CoM going 8 cm forward
  # (up to 1.3 m/s^2) from 17 mm inside its back wall, while the trunk (bent 31 deg toward the hand
  # at the hip by the gaze's relaxation) straightened, and the ZMP left the soles by 93 mm (behind
  # the heels, then past the right edge; by 375 mm without the gaze). With the forearms forward
  # the hands start in front of the hips, 0.36 / 0.28 m from the same targets.
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25, arm_left_4_joint: -90, arm_right_4_joint: -90}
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
