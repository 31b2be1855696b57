# expect: robot.allow_mesh_paths[0]: allowed mesh path not found:
# also: bad_configs/no_such_folder
robot:
  urdf: ../../urdf/planar7.urdf
  allow_mesh_paths: [no_such_folder]
  end_effector: hand_tip
  task_axes: [y, z]
  posture: {ankle: 84, knee: 15, hip: -5, lumbar: -5, shoulder: -110, elbow: 80, wrist: 0}
task:
  offset: [0.1, -0.1]
  duration: 0.5
