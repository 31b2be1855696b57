# expect: support.feet[1]: unknown frame 'right_sole_lnk' (did you mean 'right_sole_link'
robot:
  example_robot_data: talos
  end_effector: gripper_right_base_link
  locked_joints: [gripper_left_joint, gripper_right_joint, head_1_joint, head_2_joint]
support:
  feet: [left_sole_link, right_sole_lnk]
task:
  offset: [0.1, 0.0, 0.0]
  duration: 0.5
