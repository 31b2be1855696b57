# expect: robot.urdf: mesh_format.urdf: link 'arm': visual mesh 'mesh_format.urdf':
# also: '.urdf' is not a mesh format (stl, obj, dae, ply)
robot:
  urdf: urdf/mesh_format.urdf
  end_effector: arm
task:
  offset: [0.1, -0.1]
  duration: 0.5
