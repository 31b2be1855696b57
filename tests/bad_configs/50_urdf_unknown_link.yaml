# expect: robot.urdf: unknown_link.urdf: joint 'shoulder': unknown parent link 'torso'
robot:
  urdf: urdf/unknown_link.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
task:
  offset: [0.1, -0.1]
  duration: 0.5
