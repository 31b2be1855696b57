# expect: robot.urdf: duplicate_link.urdf: duplicate link name 'arm'
robot:
  urdf: urdf/duplicate_link.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
task:
  offset: [0.1, -0.1]
  duration: 0.5
