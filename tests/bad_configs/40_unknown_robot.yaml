# expect: robot.example_robot_data: unknown example-robot-data model 'tallos' (did you mean 'talos'
robot:
  example_robot_data: tallos
  end_effector: gripper_right_base_link
task:
  offset: [0.1, 0.0, 0.0]
  duration: 0.5
