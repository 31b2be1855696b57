# expect: robot.urdf: massless.urdf: the links that move weigh 0 kg in all
robot:
  urdf: urdf/massless.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {shoulder: 10}
task:
  offset: [0.1, -0.1]
  duration: 0.5
