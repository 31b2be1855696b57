# expect: robot: missing required section (it needs end_effector and one of urdf, example_robot_data)
support:
  com_interval: [-0.05, 0.25]
task:
  offset: [0.1, -0.1]
  duration: 0.5
