# expect: robot.urdf: inertia_not_pd.urdf: link 'arm': inertia is not positive definite (eigenvalues
robot:
  urdf: urdf/inertia_not_pd.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
task:
  offset: [0.1, -0.1]
  duration: 0.5
