# expect: robot.urdf: fixed_only.urdf: the model has no actuated joints: every joint is fixed
robot:
  urdf: urdf/fixed_only.urdf
  end_effector: hand_tip
  task_axes: [y, z]
task:
  offset: [0.1, -0.1]
  duration: 0.5
