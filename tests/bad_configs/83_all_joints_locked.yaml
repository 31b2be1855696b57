# expect: robot.locked_joints: the model has no actuated joints: locking ankle, knee, hip, lumbar, shoulder, elbow, wrist leaves none
robot:
  urdf: ../../urdf/planar7.urdf
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
  locked_joints: [ankle, knee, hip, lumbar, shoulder, elbow, wrist]
task:
  offset: [0.1, -0.1]
  duration: 0.5
