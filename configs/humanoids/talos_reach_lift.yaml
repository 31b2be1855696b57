# Talos standing on both feet: the right hand reaches forward and down to a grasp point, holds
# there, then lifts (task.sequence: each segment has its own minimum-jerk bell, the hand is at rest
# at the boundary), while the head follows the hand's moving target (task.gaze on head_2_link,
# turning the whole body, as every field does).
name: talos_reach_lift
description: "Talos, both soles held: right hand reaches a grasp point, holds 0.3 s, lifts 0.2 m; the head follows the hand"
robot:
  example_robot_data: talos
  end_effector: gripper_right_base_link
  locked_joints: [gripper_left_joint, gripper_right_joint]
  posture: {arm_left_2_joint: 25, arm_right_2_joint: -25}   # [deg] arms off their limits
support:
  feet: [left_sole_link, right_sole_link]
task:
  sequence:
    - {target: [0.45, -0.25, 0.90], duration: 1.0, hold: 0.3}   # [m] world: the grasp point
    - {offset: [0.0, 0.0, 0.20], duration: 0.8, hold: 0.2}      # [m] lift 0.2 m
  gaze: {frame: head_2_link, axis: [1, 0, 0], target: effector}
fields:
  focal: {stiffness: 5000.0}
